//! `sweep`: a grid or seeded Monte Carlo of runs in parallel, one row per
//! run written as soon as it finishes; a failed run is a row with its error.

use crate::args::ScenarioArgs;
use crate::{Fail, INTERRUPTED};
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::Cancel;
use delta_run::{SweepAxes, SweepPlan};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Where a sweep goes: rows of runs, or the expanded runs themselves.
#[derive(Debug)]
pub struct Target {
    pub out: Option<PathBuf>,
    pub emit_specs: Option<PathBuf>,
}

/// The flags of the sweep's own inputs: its axes (`delta_run::SweepValues`'
/// fields) and its size.
struct SweepFlags {
    monte_carlo: bool,
}

impl crate::Flags for SweepFlags {
    fn flag_for(&self, field: &str) -> Option<String> {
        let counted = field == "monte_carlo" || field == "runs (points x controllers)";
        (counted && self.monte_carlo).then(|| "--monte-carlo".into())
    }
    fn axis_flag(&self, axis: &str) -> Option<&'static str> {
        Some(match axis {
            "payload_kg" => "--payloads",
            "friction_scale" => "--friction-scale",
            "mass_scale" => "--mass-scale",
            "noise_std_rad" => "--noise-std",
            "beta" => "--beta",
            "kp" => "--kp",
            "kd" => "--kd",
            _ => return None,
        })
    }
}

/// Runs the sweep; returns the exit code: 0 when some run succeeded (the
/// failed ones' rows say why), 1 when every run failed.
pub fn sweep(
    a: &ScenarioArgs,
    controllers: &[ControllerKind],
    axes: SweepAxes,
    monte_carlo: Option<usize>,
    target: Target,
    cancel: &Cancel,
) -> Result<i32, Fail> {
    let flags = (
        a,
        SweepFlags {
            monte_carlo: monte_carlo.is_some(),
        },
    );
    let input = |e| Fail::input(e, &flags);
    let over = a.overrides(Default::default()).map_err(input)?;
    let base = over.spec().map_err(input)?;
    let controllers = if controllers.is_empty() {
        // The description's own controller: it must be one the CLI can
        // build (not a Python run's `external`).
        vec![over.spec_to_run().map_err(input)?.controller.kind()]
    } else {
        controllers.to_vec()
    };
    let plan = SweepPlan {
        controllers,
        base,
        config: over.controller_config,
        axes,
        monte_carlo,
    };
    if let Some(p) = &target.emit_specs {
        let n = plan.write_runs(p).map_err(input)?;
        outln!("sweep: {n} run descriptions written to {}", p.display());
        return Ok(0);
    }
    let Some(out) = target.out.as_deref() else {
        return Ok(2); // clap requires --out without --emit-specs
    };
    // Before the runs: a rows file named for no format they can be in is
    // bad input.
    delta_run::RowFormat::for_path(out).map_err(input)?;
    let runs = plan.expand().map_err(input)?;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(runs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let s = delta_run::run_sweep(&runs, out, cancel, &|done| bar.set_position(done as u64))
        .map_err(Fail::run)?;
    bar.finish_and_clear();
    outln!(
        "sweep: {} runs ({} failed) written to {}",
        s.done,
        s.failed,
        out.display()
    );
    if s.interrupted {
        errln!(
            "interrupted: {} of {} runs done; their rows are in {}",
            s.done,
            runs.len(),
            out.display()
        );
        return Ok(INTERRUPTED);
    }
    Ok(if s.done > 0 && s.failed == s.done {
        1
    } else {
        0
    })
}
