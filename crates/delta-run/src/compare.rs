//! Several controllers on the same scenario, one report each.

use crate::{Outcome, Outputs, controller_for, run};
use delta_dyn::{Cancel, ControllerConfig, ControllerKind, Error, Report, RunSpec, Tuning};

/// The reports of a comparison, in the order asked, and the tuning gains
/// that did not apply to some controllers.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One report per controller.
    pub reports: Vec<Report>,
    /// Per controller, the gains of the tuning it does not have.
    pub unused_tuning: Vec<(ControllerKind, Vec<&'static str>)>,
}

/// Runs `base` with each controller of `kinds` (their settings from
/// `config`, or the base's own for its kind, see [`controller_for`]),
/// `tuning` applied where it applies. `None` when cancelled.
pub fn compare(
    base: &RunSpec,
    kinds: &[ControllerKind],
    config: Option<&ControllerConfig>,
    tuning: &Tuning,
    cancel: &Cancel,
) -> Result<Option<Comparison>, Error> {
    let mut out = Comparison {
        reports: Vec::new(),
        unused_tuning: Vec::new(),
    };
    for &k in kinds {
        let mut spec = base.clone();
        spec.controller = controller_for(k, &base.controller, config);
        let unused = spec.controller.tune(tuning);
        if !unused.is_empty() {
            out.unused_tuning.push((k, unused));
        }
        match run(spec, &Outputs::default(), cancel)? {
            Outcome::Completed { report, .. } => out.reports.push(*report),
            Outcome::Interrupted { .. } => return Ok(None),
        }
    }
    Ok(Some(out))
}
