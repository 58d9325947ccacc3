//! The retrofit loop in a 1 kHz timer interrupt: SysTick fires every
//! millisecond; its handler reads the three joints, runs the existing
//! drive's PD, adds SLIT2FNN's torque (learning from the drive's command,
//! frozen while the drive saturated) and commands the actuators; between
//! interrupts the main thread moves the emulated plants and prints the
//! record. It prints what the host's test checks: the instructions of
//! each interrupt (SysTick under `-icount`), the stack the interrupt uses
//! (painting) and the overruns.
#![no_std]
#![no_main]

use core::cell::RefCell;
use cortex_m::interrupt::{self, Mutex};
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::hprintln;
use firmware_qemu::{Error, IsrTiming, calibrate, exit_with, paint, ticks_between};
use fw_workload::{RETROFIT_STEPS, RetrofitLine, RetrofitLoop, RetrofitRecord, SAMPLE_EVERY};
use panic_halt as _;

/// QEMU mps2-an386's core clock (SysTick's source), Hz.
const CORE_HZ: u32 = 25_000_000;
/// SysTick ticks per control period (1 kHz).
const PERIOD_TICKS: u32 = CORE_HZ / 1000;

/// What the interrupt and the main thread share.
struct Shared {
    l: RetrofitLoop,
    /// An interrupt ran and the main thread has not moved the plants yet.
    pending: bool,
    /// Interrupts that found the last step not yet consumed (the main
    /// thread late by a whole period).
    overruns: u32,
    /// The interrupts' steps and start latencies, in ticks.
    timing: IsrTiming,
    error: Option<it2fnn::Error>,
}

static SHARED: Mutex<RefCell<Option<Shared>>> = Mutex::new(RefCell::new(None));

#[exception]
fn SysTick() {
    let t0 = SYST::get_current();
    interrupt::free(|cs| {
        let mut s = SHARED.borrow(cs).borrow_mut();
        let Some(s) = s.as_mut() else { return };
        if s.l.k >= RETROFIT_STEPS || s.error.is_some() {
            return;
        }
        if s.pending {
            s.overruns += 1;
            return;
        }
        match s.l.interrupt() {
            Ok(()) => s.pending = true,
            Err(e) => s.error = Some(e),
        }
        s.timing.record(t0, SYST::get_current(), PERIOD_TICKS);
    });
}

#[entry]
fn main() -> ! {
    exit_with(body())
}

// Long on purpose: the interrupt's body as the firmware runs it, read
// top to bottom (measure, drive, learn, command, record).
fn body() -> Result<(), Error> {
    let mut cp = cortex_m::Peripherals::take().ok_or(Error::Peripherals)?;
    let syst: &mut SYST = &mut cp.SYST;

    hprintln!(
        "fwrec retrofit v1 steps={} period_ticks={}",
        RETROFIT_STEPS,
        PERIOD_TICKS
    );
    // Calibration, free-running, before the interrupt is on.
    calibrate(syst);
    // The same steps called from thread mode: the handler's own cost is
    // the difference.
    let mut l = RetrofitLoop::new()?;
    let mut thread_ticks = 0u64;
    while l.k < RETROFIT_STEPS {
        let t0 = SYST::get_current();
        l.interrupt()?;
        let t1 = SYST::get_current();
        thread_ticks += u64::from(ticks_between(t0, t1));
        l.advance();
    }
    hprintln!("thread_ticks_sum {}", thread_ticks);
    syst.disable_counter();

    interrupt::free(|cs| {
        SHARED.borrow(cs).replace(Some(Shared {
            l: RetrofitLoop::new()?,
            pending: false,
            overruns: 0,
            timing: IsrTiming::default(),
            error: None,
        }));
        Ok::<(), Error>(())
    })?;

    // The 1 kHz interrupt.
    syst.set_reload(PERIOD_TICKS - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();

    let mut rec = RetrofitRecord::default();
    let mut isr_stack = 0usize;
    loop {
        // The window below the main thread's stack pointer is painted with
        // the interrupt held off; the interrupt's frames are then the only
        // writes below it until the main thread wakes.
        let top = cortex_m::register::msp::read() as usize;
        let bottom = interrupt::free(|_| paint());
        let (ready, done) = loop {
            let state = interrupt::free(|cs| {
                let s = SHARED.borrow(cs).borrow();
                s.as_ref()
                    .map(|s| (s.pending, s.l.k >= RETROFIT_STEPS, s.error.is_some()))
            });
            match state {
                Some((true, done, _)) => break (true, done),
                Some((_, _, true)) | None => break (false, true),
                _ => cortex_m::asm::wfi(),
            }
        };
        isr_stack = isr_stack.max(bottom.used_below(top));
        if !ready {
            break;
        }
        // Move the world one period and take the record's lines out of
        // the critical section to print them.
        let mut sample = None;
        interrupt::free(|cs| {
            if let Some(s) = SHARED.borrow(cs).borrow_mut().as_mut() {
                rec.add(&s.l, |line| sample = Some(line));
                s.l.advance();
                s.pending = false;
            }
        });
        if let Some(line) = sample {
            hprintln!("{}", line);
        }
        if done {
            break;
        }
    }
    syst.disable_interrupt();
    syst.disable_counter();

    let shared = interrupt::free(|cs| SHARED.borrow(cs).replace(None));
    let s = shared.ok_or(Error::Peripherals)?;
    if let Some(e) = s.error {
        return Err(Error::Controller(e));
    }
    let mut lines: [Option<RetrofitLine>; 4] = [None; 4];
    let mut i = 0;
    rec.finish(&s.l, |line| {
        lines[i] = Some(line);
        i += 1;
    });
    for line in lines.iter().flatten() {
        hprintln!("{}", line);
    }
    hprintln!(
        "isr_ticks_sum {} isr_ticks_max {} interrupts {} latency_ticks_max {} overruns {}",
        s.timing.ticks_sum,
        s.timing.ticks_max,
        s.l.k,
        s.timing.latency_max,
        s.overruns
    );
    hprintln!("isr_stack_bytes {}", isr_stack);
    hprintln!("sample_every {}", SAMPLE_EVERY);
    hprintln!("end");
    Ok(())
}
