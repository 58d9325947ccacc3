//! The timing margin of a control interrupt on a real board, from the
//! instructions QEMU counts: QEMU is not cycle-accurate, so the cycles are
//! bounded with a stated cycles-per-instruction bound and a stated clock.

/// The board the margin is stated for: an STM32F407's Cortex-M4F at its
/// 168 MHz core clock, Hz.
pub const TARGET_CPU_HZ: f64 = 168e6;
/// Cycles per instruction, at most: most of the controller's instructions
/// (FPU arithmetic, ALU) take one cycle, loads and stores one or two,
/// `VDIV`/`VSQRT` 14, taken branches 2–4; with zero-wait-state code memory
/// (the STM32F4's flash through its ART cache) 2 bounds the mix.
pub const CPI_BOUND: f64 = 2.0;
/// Cycles of exception entry: 12, and up to 17 more for lazy stacking of
/// the FPU context.
pub const ENTRY_CYCLES: f64 = 29.0;
/// The share of the control period the interrupt may take: the rest is the
/// main loop's (communication, supervision) and headroom.
pub const BUDGET: f64 = 0.5;

/// The worst-case cycles of an interrupt of `instructions` instructions.
pub fn worst_cycles(instructions: f64) -> f64 {
    instructions * CPI_BOUND + ENTRY_CYCLES
}

/// The share of a control period of `period_s` seconds that an interrupt
/// of `instructions` instructions takes at worst on the target board.
pub fn period_share(instructions: f64, period_s: f64) -> f64 {
    worst_cycles(instructions) / (TARGET_CPU_HZ * period_s)
}

/// Checks that the interrupt fits [`BUDGET`] of its period on the target
/// board; returns its share, or the share that does not fit.
pub fn check_margin(instructions: f64, period_s: f64) -> Result<f64, f64> {
    let share = period_share(instructions, period_s);
    if share <= BUDGET {
        Ok(share)
    } else {
        Err(share)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_margin_is_the_stated_arithmetic() {
        // 1,000 instructions: 2,029 cycles of 168,000 in a millisecond.
        assert_eq!(worst_cycles(1000.0), 2029.0);
        assert_eq!(check_margin(1000.0, 1e-3), Ok(2029.0 / 168_000.0));
        // The budget's edge: half the period's cycles.
        let edge = (0.5 * 168_000.0 - 29.0) / 2.0;
        assert!(check_margin(edge, 1e-3).is_ok());
        assert!(check_margin(edge + 1.0, 1e-3).is_err());
    }
}
