//! Which of a user's inputs set the field an error names: one table for
//! the CLI's flags and Python's keywords, so that both name the input as
//! the user typed it ("(set by --duration)", "(set by `duration`)").

use crate::RunOverrides;

/// An input of a run that a user gives by name: a CLI flag or a Python
/// keyword, each front end spelling it its own way. Not
/// `#[non_exhaustive]` on purpose: a new input must not build until every
/// front end spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunInput {
    /// The payload, kg.
    Payload,
    /// When the payload arrives, s.
    PayloadAt,
    /// The duration, s.
    Duration,
    /// The control period, s.
    Dt,
    /// Plant steps per control period.
    Substeps,
    /// The time the controller takes over from PD, s.
    SwitchAt,
    /// The trajectory.
    Trajectory,
    /// The sensor noise, rad.
    Noise,
    /// The torque limit, N·m.
    TorqueLimit,
    /// The torque slew-rate limit, N·m/s.
    Slew,
    /// The encoder's counts per revolution.
    EncoderCounts,
    /// The computation delay, control periods.
    Delay,
    /// Drive-loop ticks per control period.
    DriveTicks,
}

/// What an error's field depends on, in groups: the first group with an
/// input the user gave names the inputs (of that group) that set it.
fn groups(field: &str) -> &'static [&'static [RunInput]] {
    use RunInput::*;
    match field {
        "payload_kg" | "payload event kg" => &[&[Payload]],
        "payload event at_s" => &[&[PayloadAt]],
        "duration_s" => &[&[Duration]],
        "dt_s" => &[&[Dt]],
        "substeps" => &[&[Substeps]],
        // Both counts are duration / dt (× substeps × drive ticks).
        "control steps" | "plant steps" => &[&[Duration, Dt], &[Substeps]],
        "switch_at_s" => &[&[SwitchAt]],
        "pick-place cycle_s" => &[&[Trajectory, Dt]],
        "noise q_std_rad" | "noise qd_std_rad_s" => &[&[Noise]],
        "actuator torque_limit_nm" => &[&[TorqueLimit]],
        "actuator slew_nm_per_s" => &[&[Slew]],
        "actuator encoder_counts" => &[&[EncoderCounts]],
        "actuator delay_periods" => &[&[Delay]],
        "drive ticks" => &[&[DriveTicks]],
        _ => &[],
    }
}

/// The inputs among those the user gave (`given`) that set `field`, the
/// field of an [`Error::InvalidParam`](delta_dyn::Error::InvalidParam):
/// empty where the user gave none of them (the value came from the base
/// description).
///
/// ```
/// use delta_run::{RunInput, set_by};
/// let given = |i| i == RunInput::Dt;
/// assert_eq!(set_by("dt_s", given), [RunInput::Dt]);
/// assert_eq!(set_by("control steps", given), [RunInput::Dt]);
/// assert!(set_by("duration_s", given).is_empty());
/// ```
pub fn set_by(field: &str, given: impl Fn(RunInput) -> bool) -> Vec<RunInput> {
    groups(field)
        .iter()
        .map(|g| g.iter().copied().filter(|&i| given(i)).collect::<Vec<_>>())
        .find(|g| !g.is_empty())
        .unwrap_or_default()
}

impl RunOverrides {
    /// Whether the user gave `input` (it is set in these overrides).
    pub fn gives(&self, input: RunInput) -> bool {
        use RunInput::*;
        match input {
            Payload => self.payload_kg.is_some(),
            PayloadAt => self.payload_at_s.is_some(),
            Duration => self.duration_s.is_some(),
            Dt => self.dt_s.is_some(),
            Substeps => self.substeps.is_some(),
            SwitchAt => self.switch_at_s.is_some(),
            Trajectory => self.trajectory.is_some(),
            Noise => self.noise_q_std_rad.is_some(),
            TorqueLimit => self.actuator.torque_limit_nm.is_some(),
            Slew => self.actuator.slew_nm_per_s.is_some(),
            EncoderCounts => self.actuator.encoder_counts.is_some(),
            Delay => self.actuator.delay_periods.is_some(),
            DriveTicks => self.drive.ticks.is_some(),
        }
    }
}
