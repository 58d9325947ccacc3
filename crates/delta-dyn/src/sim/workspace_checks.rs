//! One workspace check for a batch of runs on the same trajectory.

use crate::error::Error;
use crate::sim::spec::RunSpec;
use crate::sim::valid::ValidRun;
use std::sync::{Mutex, PoisonError};

/// Most distinct workspaces a [`WorkspaceChecks`] keeps: each holds up to
/// [`MAX_KEPT_REFERENCES`](crate::sim::valid::MAX_KEPT_REFERENCES) joint references
/// (15 MB), and a sweep has one.
const KEPT_WORKSPACES: usize = 4;

/// The workspace checks of a batch of runs, shared between them: a run
/// whose trajectory, robot kinematics, control period and duration are
/// those of a run already validated here takes that run's workspace check
/// and joint references instead of walking the trajectory again (the walk
/// would find the same, bit for bit; see
/// [`DeltaParams::same_kinematics`](crate::model::params::DeltaParams::same_kinematics)).
/// A sweep's runs differ in payloads, masses, friction, noise and gains,
/// so its thousand runs walk the trajectory once, where the walk is a fifth
/// of a sim-1 run's work. Every other check still runs for every run.
/// Shared by reference across threads.
///
/// ```
/// use delta_dyn::sim::{Preset, RunSpec, WorkspaceChecks};
///
/// let checks = WorkspaceChecks::new();
/// let light = checks.validate(RunSpec::preset(Preset::Sim1))?;
/// let heavy = checks.validate(RunSpec { payload_kg: 2.0, ..RunSpec::preset(Preset::Sim1) })?;
/// assert_eq!(heavy.spec().payload_kg, 2.0);
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Default)]
pub struct WorkspaceChecks {
    known: Mutex<Vec<ValidRun>>,
}

impl WorkspaceChecks {
    /// No run checked yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`RunSpec::validate`] of `spec`, its workspace walk taken from a run
    /// validated here before where they share it.
    pub fn validate(&self, spec: RunSpec) -> Result<ValidRun, Error> {
        // Cloned out of the lock (a spec and two `Arc`s), so that the
        // checks run unlocked.
        let known = self
            .known
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .iter()
            .find(|k| k.same_workspace(&spec))
            .cloned();
        if let Some(k) = known {
            return ValidRun::with_workspace_of(spec, &k);
        }
        let run = spec.validate()?;
        let mut known = self.known.lock().unwrap_or_else(PoisonError::into_inner);
        if known.len() < KEPT_WORKSPACES && !known.iter().any(|k| k.same_workspace(run.spec())) {
            known.push(run.clone());
        }
        Ok(run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::spec::ControllerKind;
    use crate::reference::spec::TrajectorySpec;
    use crate::sim::cancel::Cancel;
    use crate::sim::report::Report;
    use crate::sim::sink::NullSink;
    use crate::sim::spec::Preset;

    fn report(run: &ValidRun) -> Report {
        run.run(&mut NullSink, &Cancel::new()).expect("runs")
    }

    /// The figures of a report, without its timings.
    fn figures(r: &Report) -> String {
        let mut v = serde_json::to_value(r).expect("serializes");
        let o = v.as_object_mut().expect("an object");
        assert!(o.remove("wall_time_s").is_some() && o.remove("real_time_factor").is_some());
        v.to_string()
    }

    #[test]
    fn runs_differing_in_masses_friction_payload_and_gains_share_one_walk_and_run_as_alone() {
        let checks = WorkspaceChecks::new();
        let base = RunSpec::preset(Preset::Sim1);
        let first = checks.validate(base.clone()).expect("valid");
        let mut pd = base.clone();
        pd.controller = ControllerKind::Pd.default_spec();
        let variants = [
            RunSpec {
                payload_kg: 3.5,
                ..base.clone()
            },
            RunSpec {
                robot: base.robot.with_mass_scale(1.3).with_friction_scale(0.5),
                ..base.clone()
            },
            RunSpec {
                robot: crate::model::params::DeltaParams {
                    gravity_m_s2: 9.7,
                    ..base.robot.clone()
                },
                ..base.clone()
            },
            pd,
        ];
        for spec in variants {
            let shared = checks.validate(spec.clone()).expect("valid");
            assert!(shared.shares_references_with(&first), "{spec:?}");
            let alone = spec.validate().expect("valid");
            assert!(!alone.shares_references_with(&first));
            assert_eq!(figures(&report(&shared)), figures(&report(&alone)));
        }
    }

    #[test]
    fn a_run_of_other_kinematics_trajectory_period_or_duration_walks_its_own() {
        let checks = WorkspaceChecks::new();
        let base = RunSpec::preset(Preset::Sim1);
        let first = checks.validate(base.clone()).expect("valid");
        // Joint limits the circle leaves at 0.272 s: refused as alone,
        // though a run of the same trajectory passed before.
        let mut narrow = base.clone();
        narrow.robot.joint_max_rad = 0.5;
        let alone = narrow.clone().validate().expect_err("leaves the limits");
        let shared = checks.validate(narrow).expect_err("leaves the limits");
        assert!(
            matches!(shared, Error::LeavesWorkspace { .. }),
            "{shared:?}"
        );
        assert_eq!(shared.to_string(), alone.to_string());
        let mut longer_forearms = base.clone();
        longer_forearms.robot.forearm_length_m = 0.71;
        let others = [
            longer_forearms,
            RunSpec {
                trajectory: TrajectorySpec::Helix {},
                ..base.clone()
            },
            RunSpec {
                dt_s: 5e-4,
                ..base.clone()
            },
            RunSpec {
                duration_s: 4.0,
                ..base.clone()
            },
        ];
        for spec in others {
            let run = checks.validate(spec.clone()).expect("valid");
            assert!(!run.shares_references_with(&first), "{spec:?}");
            assert_eq!(
                figures(&report(&run)),
                figures(&report(&spec.validate().expect("valid")))
            );
        }
    }
}
