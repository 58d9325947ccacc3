//! Processor-in-the-loop: the joint controllers run in a 1 kHz SysTick
//! interrupt and close the loop with the host's robot over UART0, one
//! checksummed frame each way a period (`pil-link`). The host sends the
//! controllers' configuration, then each period's measurement; the
//! interrupt steps the three controllers on it; the main thread sends the
//! torques back. At the host's end of the run it sends each joint's learned state and what
//! it measured: instructions per interrupt (SysTick under `-icount`), the
//! interrupt's worst start latency and its stack.
//!
//! The core clock is held while the host computes: SysTick runs only
//! from a measurement's arrival to the interrupt that uses it and back to
//! the main thread, so every interrupt comes exactly one period of board
//! time after the last and sees a plant that answered in no time. A frame
//! that fails its checksum or arrives out of sequence stops the run with
//! a fault sent to the host: it is never used.
#![no_std]
#![no_main]

use core::cell::RefCell;
use cortex_m::interrupt::{self, Mutex};
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use firmware_qemu::uart::Uart;
use firmware_qemu::{Error, IsrTiming, calibrate, exit_with, paint};
use panic_halt as _;
use pil_link::LinkError;
use pil_link::device::{Action, Controllers, Session};
use pil_link::message::{
    Fault, JOINTS, KIND_FAULT, KIND_JOINT, KIND_READY, KIND_STATS, KIND_TORQUE, Measure, Ready,
    Stats, Torque, Writer,
};
use pil_link::wire::{Decoder, MAX_FRAME, encode};

/// QEMU mps2-an386's core clock (SysTick's source), Hz.
const CORE_HZ: u32 = 25_000_000;
/// SysTick ticks per control period (1 kHz).
const PERIOD_TICKS: u32 = CORE_HZ / 1000;

/// What the interrupt and the main thread share.
struct Shared {
    ctl: Controllers,
    /// The measurement the next interrupt steps on.
    pending: Option<Measure>,
    /// What the last interrupt computed, for the main thread to send.
    result: Option<Result<Torque, it2fnn::Error>>,
    interrupts: u32,
    timing: IsrTiming,
}

static SHARED: Mutex<RefCell<Option<Shared>>> = Mutex::new(RefCell::new(None));

#[exception]
fn SysTick() {
    let t0 = SYST::get_current();
    interrupt::free(|cs| {
        let mut s = SHARED.borrow(cs).borrow_mut();
        let Some(s) = s.as_mut() else { return };
        let Some(m) = s.pending.take() else { return };
        s.result = Some(s.ctl.step(&m));
        s.interrupts += 1;
        s.timing.record(t0, SYST::get_current(), PERIOD_TICKS);
    });
}

/// Sends one message.
fn send(uart: &mut Uart, kind: u8, seq: u32, payload: &Writer) -> Result<(), Error> {
    let mut buf = [0u8; MAX_FRAME];
    let n = encode(kind, seq, payload.as_slice(), &mut buf).map_err(Error::Link)?;
    uart.write(&buf[..n]);
    Ok(())
}

/// The fault of a frame the controllers refused.
fn refused(seq: u32) -> Fault {
    Fault {
        expected_seq: seq,
        error: LinkError::Refused { seq },
    }
}

/// Sends the fault and returns it as the program's error.
fn stop(uart: &mut Uart, fault: Fault) -> Error {
    // The fault is the last frame; if even it cannot be encoded, the
    // error below still ends the run.
    let _ = send(uart, KIND_FAULT, fault.expected_seq, &fault.encode());
    Error::Link(fault.error)
}

#[entry]
fn main() -> ! {
    exit_with(body())
}

fn body() -> Result<(), Error> {
    let mut cp = cortex_m::Peripherals::take().ok_or(Error::Peripherals)?;
    let syst: &mut SYST = &mut cp.SYST;
    let (calib_ticks, calib_instructions) = calibrate(syst);
    syst.disable_counter();

    let mut uart = Uart::take();
    let mut rx = Decoder::new();
    let mut session = Session::new();
    let mut isr_stack = 0usize;
    loop {
        // The next frame, byte by byte (the clock is held).
        let action = loop {
            if let Some(r) = uart.read().and_then(|b| rx.push(b)) {
                break session.on_frame(r);
            }
        };
        let seq = session.expected().wrapping_sub(1);
        match action {
            Action::Stop(fault) => return Err(stop(&mut uart, fault)),
            Action::Start(hello) => {
                let ctl = Controllers::new(&hello).map_err(|_| stop(&mut uart, refused(seq)))?;
                interrupt::free(|cs| {
                    SHARED.borrow(cs).replace(Some(Shared {
                        ctl,
                        pending: None,
                        result: None,
                        interrupts: 0,
                        timing: IsrTiming::default(),
                    }))
                });
                // The 1 kHz interrupt, its counter held until a
                // measurement arrives.
                syst.set_reload(PERIOD_TICKS - 1);
                syst.clear_current();
                syst.enable_interrupt();
                let ready = Ready {
                    core_hz: CORE_HZ,
                    period_ticks: PERIOD_TICKS,
                };
                send(&mut uart, KIND_READY, seq, &ready.encode())?;
            }
            Action::Step(m) => {
                // Run the clock until the interrupt has stepped on it. The
                // window below the main thread's stack is painted first:
                // the interrupt's frames are the only writes below it.
                let top = cortex_m::register::msp::read() as usize;
                let painted = interrupt::free(|cs| {
                    if let Some(s) = SHARED.borrow(cs).borrow_mut().as_mut() {
                        s.pending = Some(m);
                    }
                    paint()
                });
                syst.enable_counter();
                let result = loop {
                    // Checked and slept on with interrupts masked: the
                    // interrupt cannot fall between the check and the
                    // sleep (a pending one still wakes the core, and runs
                    // once the mask is lifted).
                    let r = interrupt::free(|cs| {
                        let r = SHARED
                            .borrow(cs)
                            .borrow_mut()
                            .as_mut()
                            .and_then(|s| s.result.take());
                        if r.is_none() {
                            cortex_m::asm::wfi();
                        }
                        r
                    });
                    if let Some(r) = r {
                        break r;
                    }
                };
                syst.disable_counter();
                isr_stack = isr_stack.max(painted.used_below(top));
                let torque = result.map_err(|_| stop(&mut uart, refused(seq)))?;
                send(&mut uart, KIND_TORQUE, seq, &torque.encode())?;
            }
            Action::Finish => break,
        }
    }
    syst.disable_interrupt();

    // The end: each joint's learned state, then the measurements.
    let s = interrupt::free(|cs| SHARED.borrow(cs).replace(None)).ok_or(Error::Peripherals)?;
    let mut seq = session.expected();
    for j in 0..JOINTS {
        send(&mut uart, KIND_JOINT, seq, &s.ctl.joint_state(j).encode())?;
        seq += 1;
    }
    let stats = Stats {
        interrupts: s.interrupts,
        isr_ticks_sum: s.timing.ticks_sum,
        isr_ticks_max: s.timing.ticks_max,
        latency_ticks_max: s.timing.latency_max,
        calib_ticks,
        calib_instructions,
        stack_bytes: isr_stack as u32,
        rx_bytes: uart.rx_bytes,
        tx_bytes: uart.tx_bytes,
    };
    send(&mut uart, KIND_STATS, seq, &stats.encode())?;
    Ok(())
}
