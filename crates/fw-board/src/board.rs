//! What a board gives the control loop, in the shape of `embedded-hal`'s
//! traits: each fallible with its own error type, the timer
//! non-blocking (`nb`). A port implements these three for its hardware
//! (`examples/firmware-stm32f4` does, for an STM32F407 through
//! `stm32f4xx-hal`); the loop ([`crate::ControlLoop`]) needs nothing else.

use pil_link::message::JOINTS;

/// The joints' incremental encoders.
pub trait Encoders {
    /// What reading them can fail with.
    type Error: core::fmt::Debug;

    /// Each joint's count now, extended to 32 bits (a 16-bit hardware
    /// counter is extended by the implementation, which reads it at least
    /// once per half a wrap). Counts grow with the joint's angle.
    fn counts(&mut self) -> Result<[i32; JOINTS], Self::Error>;
}

/// The joints' torque outputs: a drive's current command, a PWM duty and
/// a direction pin, as the hardware takes it.
pub trait TorqueOutputs {
    /// What writing them can fail with.
    type Error: core::fmt::Debug;

    /// Commands each joint's torque, N·m (already within the loop's limit).
    fn set_torques(&mut self, tau: &[f32; JOINTS]) -> Result<(), Self::Error>;
}

/// The periodic timer of the control period, as `embedded-hal` 0.2's
/// `CountDown` with a periodic start (what `stm32f4xx-hal`'s counters
/// are).
pub trait PeriodicTimer {
    /// What waiting can fail with.
    type Error: core::fmt::Debug;

    /// `Ok` once per period, when it has elapsed; `WouldBlock` before.
    fn wait(&mut self) -> nb::Result<(), Self::Error>;
}

/// Where each period's setpoints come from (a motion controller, a
/// trajectory in flash): joint angle and rate, rad and rad/s.
pub trait Setpoints {
    /// The setpoints of period `k` (from 0).
    fn setpoints(&mut self, k: u32) -> [(f32, f32); JOINTS];
}
