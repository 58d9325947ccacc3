//! Runs the `fw-workload` record on an emulated Cortex-M4F and prints it
//! over semihosting, with the measurements of the controller: its size in
//! memory, instructions per step (from SysTick under `-icount`, calibrated
//! on a loop of known length) and the stack one step uses (by painting).
#![no_std]
#![no_main]

use core::arch::asm;
use cortex_m::peripheral::{SYST, syst::SystClkSource};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use fw_workload::{JOINTS, Joint, STEPS, Workload, run, step_joints};
use panic_halt as _;

const RELOAD: u32 = 0x00ff_ffff;

/// SysTick counts down, modulo 2^24.
fn ticks_between(t0: u32, t1: u32) -> u32 {
    t0.wrapping_sub(t1) & RELOAD
}

/// Runs `n` iterations of a two-instruction loop (`subs`, `bne`).
#[inline(never)]
fn known_loop(n: u32) {
    // SAFETY: a register-only countdown loop; no memory is touched.
    unsafe {
        asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}

const PAINT: u32 = 0x5afe_c0de;
const WINDOW_WORDS: usize = 4096; // 16 KiB below the stack pointer

/// Fills the 16 KiB below the current stack pointer with a pattern and
/// returns the address just below the painted window.
#[inline(never)]
fn paint() -> *mut u32 {
    let sp = cortex_m::register::msp::read() as *mut u32;
    // SAFETY: the window lies below this leaf function's stack pointer and
    // far above the statics (4 MiB of RAM), in memory no live object uses:
    // every frame is above `sp`, and no interrupt is enabled that could push
    // one below it.
    unsafe {
        let bottom = sp.sub(WINDOW_WORDS);
        for k in 0..WINDOW_WORDS {
            bottom.add(k).write_volatile(PAINT);
        }
        bottom
    }
}

/// The lowest overwritten word of the painted window, as bytes below `top`.
fn used_below(bottom: *mut u32, top: usize) -> usize {
    for k in 0..WINDOW_WORDS {
        // SAFETY: reads back the window `paint` wrote.
        let w = unsafe { bottom.add(k).read_volatile() };
        if w != PAINT {
            return top - (bottom as usize + 4 * k);
        }
    }
    0
}

#[entry]
fn main() -> ! {
    let code = match body() {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(e) => {
            hprintln!("error {}", e);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    // Reached only without a debugger or QEMU to end the run.
    loop {
        cortex_m::asm::wfi();
    }
}

fn body() -> Result<(), it2fnn_error::Error> {
    let mut cp = cortex_m::Peripherals::take().ok_or(it2fnn_error::Error::Peripherals)?;
    let syst: &mut SYST = &mut cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_counter();
    let now = || SYST::get_current();

    hprintln!("fwrec v1 steps={} joints={}", STEPS, JOINTS);
    hprintln!("size_of_joint {}", core::mem::size_of::<Joint>());

    // Calibration: ticks per instruction of the known loop (2 per iteration,
    // plus a few for the call).
    let n = 1_000_000u32;
    let t0 = now();
    known_loop(n);
    let t1 = now();
    hprintln!(
        "calib_ticks {} calib_instructions {}",
        ticks_between(t0, t1),
        2 * n
    );

    // The record, timing every step of the three joints.
    let ticks = run(|line| hprintln!("{}", line), now, ticks_between)?;
    hprintln!(
        "step_ticks {} joint_steps {}",
        ticks,
        u64::from(STEPS) * JOINTS as u64
    );

    // Stack use of one step of the three joints, over a whole run.
    let mut w = Workload::new()?;
    let mut worst = 0usize;
    while w.k < STEPS {
        let x = w.errors();
        let top = cortex_m::register::msp::read() as usize;
        let bottom = paint();
        let out = step_joints(&mut w.joints, &x)?;
        worst = worst.max(used_below(bottom, top));
        w.advance(&out);
    }
    hprintln!("stack_bytes {}", worst);
    hprintln!("end");
    Ok(())
}

mod it2fnn_error {
    /// What can stop the firmware.
    #[derive(Debug)]
    pub enum Error {
        Controller(it2fnn::Error),
        Peripherals,
    }
    impl From<it2fnn::Error> for Error {
        fn from(e: it2fnn::Error) -> Self {
            Error::Controller(e)
        }
    }
    impl core::fmt::Display for Error {
        fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            match self {
                Error::Controller(e) => write!(f, "{e}"),
                Error::Peripherals => write!(f, "core peripherals already taken"),
            }
        }
    }
}
