//! What the firmware programs share: SysTick timing calibrated in
//! instructions, stack painting, the board's UART, and the error that
//! stops a program.
#![no_std]

pub mod uart;

use core::arch::asm;

/// SysTick's largest reload (it counts down, modulo 2²⁴).
pub const RELOAD: u32 = 0x00ff_ffff;

/// SysTick ticks from `t0` to `t1` (it counts down, modulo 2²⁴).
pub fn ticks_between(t0: u32, t1: u32) -> u32 {
    t0.wrapping_sub(t1) & RELOAD
}

/// SysTick ticks from `t0` to `t1` while it counts down from `period − 1`
/// to 0 and reloads (at most one reload between them).
pub fn period_ticks_between(t0: u32, t1: u32, period: u32) -> u32 {
    if t1 <= t0 { t0 - t1 } else { t0 + period - t1 }
}

/// Ticks since the periodic deadline, read at `t` in its interrupt:
/// SysTick reads 0 at the deadline itself (it reloads on the next tick),
/// then counts down from `period − 1`.
pub fn ticks_since_deadline(t: u32, period: u32) -> u32 {
    (period - t) % period
}

/// What the control interrupts' SysTick readings add up to: the ticks from
/// each handler's entry to the end of its step, summed and the largest,
/// and the largest start latency.
#[derive(Debug, Clone, Copy, Default)]
pub struct IsrTiming {
    /// Ticks of the steps, summed.
    pub ticks_sum: u64,
    /// The longest step, ticks.
    pub ticks_max: u32,
    /// The longest time from the deadline to the handler's first read,
    /// ticks.
    pub latency_max: u32,
}

impl IsrTiming {
    /// Adds one interrupt that read SysTick at `t0` on entry and at `t1`
    /// after its step, SysTick reloading every `period` ticks.
    pub fn record(&mut self, t0: u32, t1: u32, period: u32) {
        let ticks = period_ticks_between(t0, t1, period);
        self.ticks_sum += u64::from(ticks);
        self.ticks_max = self.ticks_max.max(ticks);
        self.latency_max = self.latency_max.max(ticks_since_deadline(t0, period));
    }
}

/// Runs `n` iterations of a two-instruction loop (`subs`, `bne`): the
/// calibration of ticks against instructions.
#[inline(never)]
pub fn known_loop(n: u32) {
    // SAFETY: a register-only countdown loop; no memory is touched.
    unsafe {
        asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}

const PAINT: u32 = 0x5afe_c0de;
/// Words painted below the stack pointer (16 KiB).
pub const WINDOW_WORDS: usize = 4096;

/// A painted stack window (only [`paint`] makes one).
#[derive(Debug, Clone, Copy)]
pub struct Painted {
    bottom: *mut u32,
}

/// Fills the 16 KiB below the current stack pointer with a pattern and
/// returns the window. Call it with interrupts masked, or when none can
/// fire before it returns.
#[inline(never)]
pub fn paint() -> Painted {
    let sp = cortex_m::register::msp::read() as *mut u32;
    // SAFETY: the window lies below this leaf function's stack pointer and
    // far above the statics (4 MiB of RAM), in memory no live object uses:
    // every frame is above `sp`, and no interrupt runs while it is painted.
    unsafe {
        let bottom = sp.sub(WINDOW_WORDS);
        for k in 0..WINDOW_WORDS {
            bottom.add(k).write_volatile(PAINT);
        }
        Painted { bottom }
    }
}

impl Painted {
    /// The lowest overwritten word of the window, as bytes below `top`.
    pub fn used_below(&self, top: usize) -> usize {
        for k in 0..WINDOW_WORDS {
            // SAFETY: reads back the window `paint` wrote, which stays
            // mapped RAM below the stack.
            let w = unsafe { self.bottom.add(k).read_volatile() };
            if w != PAINT {
                return top - (self.bottom as usize + 4 * k);
            }
        }
        0
    }
}

/// Ends the program under QEMU (semihosting): success, or the error
/// printed and failure.
pub fn exit_with(result: Result<(), Error>) -> ! {
    let code = match result {
        Ok(()) => cortex_m_semihosting::debug::EXIT_SUCCESS,
        Err(e) => {
            cortex_m_semihosting::hprintln!("error {}", e);
            cortex_m_semihosting::debug::EXIT_FAILURE
        }
    };
    cortex_m_semihosting::debug::exit(code);
    // Reached only without a debugger or QEMU to end the run.
    loop {
        cortex_m::asm::wfi();
    }
}

/// Starts SysTick free-running from the core clock at its largest reload
/// and prints the calibration line (`calib_ticks T calib_instructions N`):
/// the ticks of a loop of known length, from which the host turns ticks
/// into instructions. Returns the two numbers.
pub fn calibrate(syst: &mut cortex_m::peripheral::SYST) -> (u32, u32) {
    use cortex_m::peripheral::{SYST, syst::SystClkSource};
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_counter();
    // 2 instructions per iteration, plus a few for the call.
    let n = 1_000_000u32;
    let t0 = SYST::get_current();
    known_loop(n);
    let t1 = SYST::get_current();
    let ticks = ticks_between(t0, t1);
    cortex_m_semihosting::hprintln!("calib_ticks {} calib_instructions {}", ticks, 2 * n);
    (ticks, 2 * n)
}

/// What can stop the firmware.
#[derive(Debug)]
pub enum Error {
    /// The controller refused a step.
    Controller(it2fnn::Error),
    /// The core peripherals were already taken.
    Peripherals,
    /// The link to the host refused a frame (the fault was sent to it).
    Link(pil_link::LinkError),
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
            Error::Link(e) => write!(f, "link: {e}"),
        }
    }
}
