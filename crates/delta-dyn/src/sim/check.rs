//! The checks of a run description's own fields: every range, the step
//! counts, the events, and the sections' own checks. [`ValidRun`] runs
//! them first; [`RunSpec::check_parameters`] alone (a sweep checks its
//! axes with them before any run).
//!
//! [`ValidRun`]: crate::sim::ValidRun
//! [`RunSpec::check_parameters`]: crate::sim::RunSpec::check_parameters

use crate::error::{Error, check};
use crate::model::dynamics::check_payload;
use crate::sim::spec::{Event, RunSpec};

/// Most control steps of a run (`duration_s / dt_s`).
pub const MAX_STEPS: f64 = 1e8;
/// Most plant integration steps of a run (control steps × substeps ×
/// drive ticks): about half an hour of computing on one core.
pub const MAX_PLANT_STEPS: f64 = 1e9;
/// Most plant integration steps per control period.
pub const MAX_SUBSTEPS: u32 = 1000;

/// Every check of a run description, in one place.
// Long on purpose: one check a field of the description, in its order;
// the one place they are all made.
pub(crate) fn check_spec(s: &RunSpec) -> Result<(), Error> {
    check("duration_s", s.duration_s, s.duration_s > 0.0, "(0, inf) s")?;
    check(
        "dt_s",
        s.dt_s,
        s.dt_s > 0.0 && s.dt_s <= s.duration_s,
        "(0, duration_s] s",
    )?;
    // The controllers' own bound on a step, checked here with the others
    // (their own check would refuse it at the first control step, after
    // the run had started, naming no option).
    check(
        "dt_s",
        s.dt_s,
        s.dt_s <= it2fnn::MAX_DT_S,
        "(0, 1] s: the controllers' longest step",
    )?;
    check(
        "substeps",
        f64::from(s.substeps),
        (1..=MAX_SUBSTEPS).contains(&s.substeps),
        "1 to 1000",
    )?;
    // Bounded work: a run that could not end in hours is refused before
    // it starts (and no step count overflows).
    let steps = s.duration_s / s.dt_s;
    check(
        "control steps",
        steps,
        steps <= MAX_STEPS,
        "at most 1e8 control steps (duration_s / dt_s: 27.8 h at 1 kHz)",
    )?;
    let ticks = s.drive.as_ref().map_or(1, |d| d.ticks.max(1));
    let plant = steps * f64::from(s.substeps) * f64::from(ticks);
    check(
        "plant steps",
        plant,
        plant <= MAX_PLANT_STEPS,
        "at most 1e9 plant steps (duration_s / dt_s × substeps × drive ticks)",
    )?;
    check_payload("payload_kg", s.payload_kg)?;
    // A reference has to be sampled: a pick-and-place cycle of fewer than
    // ten control periods aliases into a motion that is not the one asked
    // for (a 1 ns cycle read every 1 ms is a robot standing still).
    if let crate::reference::spec::TrajectorySpec::PickPlace(p) = &s.trajectory {
        check(
            "pick-place cycle_s",
            p.cycle_s,
            p.cycle_s >= 10.0 * s.dt_s,
            "[10 dt_s, inf) s: at least ten control periods a cycle",
        )?;
    }
    if let Some(t) = s.switch_at_s {
        check("switch_at_s", t, t >= 0.0, "[0, inf) s")?;
    }
    for e in &s.events {
        match *e {
            Event::Payload { at_s, kg } => {
                check("payload event at_s", at_s, at_s >= 0.0, "[0, inf) s")?;
                check_payload("payload event kg", kg)?;
            }
            Event::Disturbance {
                from_s,
                to_s,
                torque_nm,
            } => {
                check("disturbance from_s", from_s, from_s >= 0.0, "[0, inf) s")?;
                check("disturbance to_s", to_s, to_s >= from_s, "[from_s, inf) s")?;
                for t in torque_nm {
                    check("disturbance torque_nm", t, true, "finite values")?;
                }
            }
        }
    }
    if let Some(n) = &s.noise {
        check(
            "noise q_std_rad",
            n.q_std_rad,
            n.q_std_rad >= 0.0,
            "[0, inf) rad",
        )?;
        check(
            "noise qd_std_rad_s",
            n.qd_std_rad_s,
            n.qd_std_rad_s >= 0.0,
            "[0, inf) rad/s",
        )?;
    }
    if let Some(a) = &s.actuator {
        a.validate()?;
    }
    if let Some(d) = &s.drive {
        d.validate()?;
    }
    s.controller.validate()
}

impl RunSpec {
    /// The checks of [`validate`](Self::validate) that do not walk the
    /// reference: every parameter's range, the step counts and the robot's
    /// parameters. Microseconds, where `validate` walks every step: a sweep
    /// checks the values of its axes with it before running any.
    ///
    /// ```
    /// use delta_dyn::sim::RunSpec;
    ///
    /// let spec = RunSpec { payload_kg: -1.0, ..RunSpec::default() };
    /// let e = spec.check_parameters().unwrap_err();
    /// assert!(e.to_string().contains("`payload_kg` = -1"), "{e}");
    /// assert!(RunSpec::default().check_parameters().is_ok());
    /// ```
    pub fn check_parameters(&self) -> Result<(), Error> {
        crate::sim::check::check_spec(self)?;
        crate::model::kinematics::Delta::new(self.robot.clone()).map(drop)
    }
}
