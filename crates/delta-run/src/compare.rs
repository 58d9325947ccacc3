//! Several controllers on the same scenario, one report each.

use crate::{Outcome, Outputs, controller_for, run_checked};
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, Tuning};
use delta_dyn::sim::{Cancel, Report, RunSpec, WorkspaceChecks};

/// The runs of a comparison: `base` with each controller of `kinds`.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One description per controller, in the order asked.
    pub specs: Vec<RunSpec>,
    /// Per controller, the gains of the tuning it does not have.
    pub unused_tuning: Vec<(ControllerKind, Vec<&'static str>)>,
}

impl Comparison {
    /// `base` with each controller of `kinds` (their settings from
    /// `config`, or the base's own for its kind, see [`controller_for`]),
    /// `tuning` applied where it applies.
    pub fn new(
        base: &RunSpec,
        kinds: &[ControllerKind],
        config: Option<&ControllerConfig>,
        tuning: &Tuning,
    ) -> Self {
        let mut out = Self {
            specs: Vec::new(),
            unused_tuning: Vec::new(),
        };
        for &k in kinds {
            let mut spec = base.clone();
            spec.controller = controller_for(k, &base.controller, config);
            let unused = spec.controller.tune(tuning);
            if !unused.is_empty() {
                out.unused_tuning.push((k, unused));
            }
            out.specs.push(spec);
        }
        out
    }

    /// Checks every run before any starts (the errors are the input's).
    /// The controllers share one workspace walk.
    pub fn validate(&self) -> Result<(), Error> {
        let checks = WorkspaceChecks::new();
        self.specs
            .iter()
            .try_for_each(|s| checks.validate(s.clone()).map(drop))
    }

    /// Runs them through the one run function, in order; `None` when
    /// cancelled.
    pub fn run(&self, cancel: &Cancel) -> Result<Option<Vec<Report>>, Error> {
        let checks = WorkspaceChecks::new();
        let mut reports = Vec::new();
        for s in &self.specs {
            match run_checked(s.clone(), &Outputs::default(), cancel, &checks)? {
                Outcome::Completed { report, .. } => reports.push(*report),
                Outcome::Interrupted { .. } => return Ok(None),
            }
        }
        Ok(Some(reports))
    }
}
