//! Several controllers on the same scenario, one report each.

use crate::options::{self, Value};
use crate::outputs::{Outcome, Outputs, run_checked};
use crate::overrides::RunOverrides;
use delta_dyn::Error;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, Report, RunSpec, WorkspaceChecks};

/// The runs of a comparison: one scenario with each of several controllers.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One description per controller, in the order asked.
    pub specs: Vec<RunSpec>,
    /// Per controller, the gains of the tuning it does not have.
    pub unused_tuning: Vec<(ControllerKind, Vec<&'static str>)>,
}

impl Comparison {
    /// The runs of `over` with each controller of `kinds`: each is `over`
    /// with the controller option set to it (its settings from the given
    /// settings, or the base's own for its kind), its gains applied where
    /// it has them, through the one application of options.
    pub fn new(over: &RunOverrides, kinds: &[ControllerKind]) -> Result<Self, Error> {
        let controller = options::get("controller").ok_or_else(|| Error::UnknownName {
            what: "option",
            name: "controller".into(),
            allowed: "the names of delta_run::options::OPTIONS",
        })?;
        let mut out = Self {
            specs: Vec::new(),
            unused_tuning: Vec::new(),
        };
        for &k in kinds {
            let mut one = over.clone();
            one.set(controller, Value::ControllerKind(k));
            let a = one.apply()?;
            if !a.unused_gains.is_empty() {
                out.unused_tuning.push((k, a.unused_gains));
            }
            out.specs.push(a.spec);
        }
        Ok(out)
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
