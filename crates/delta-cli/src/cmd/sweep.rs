//! `sweep`: a grid or seeded Monte Carlo of runs in parallel, one row per
//! run written as soon as it finishes; a failed run is a row with its error.

use crate::fail::{Fail, Given, INTERRUPTED};
use crate::options::{OptionArgs, SweepScope, controller_kind};
use clap::Args;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::Cancel;
use delta_run::sweep::{SweepOut, SweepPlan, run_plan_to};
use std::io::IsTerminal;
use std::path::PathBuf;

/// `sweep`'s arguments: the scenario's options, the axes, and the sweep's
/// own.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    options: OptionArgs<SweepScope>,
    /// Comma-separated controllers [default: the scenario's]
    #[arg(long, value_delimiter = ',', value_parser = controller_kind())]
    controllers: Vec<ControllerKind>,
    /// Number of Monte Carlo runs per controller (ranges LO..HI)
    #[arg(long)]
    monte_carlo: Option<usize>,
    /// Rows file: .csv, or .json / .jsonl for JSON lines
    #[arg(long, required_unless_present = "emit_specs")]
    out: Option<PathBuf>,
    /// Write the expanded runs (index, controller, swept values, run
    /// description) as JSON lines instead of running them, for another engine
    /// (e.g. `python -m slit2fnn.sweep --specs FILE`)
    #[arg(long, value_name = "FILE.jsonl")]
    emit_specs: Option<PathBuf>,
}

/// The sweep's own flags, by the fields their errors name.
const MONTE_CARLO: [(&str, &str); 2] = [
    ("monte_carlo", "--monte-carlo"),
    ("runs (points x controllers)", "--monte-carlo"),
];

/// Runs the sweep; returns the exit code: 0 when some run succeeded (the
/// failed ones' rows say why), 1 when every run failed.
pub fn sweep(a: SweepArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let given = Given {
        options: Some(&a.options.over),
        own: if a.monte_carlo.is_some() {
            &MONTE_CARLO
        } else {
            &[]
        },
    };
    let input = |e| Fail::input(e, &given);
    let applied = a
        .options
        .over
        .apply()
        .and_then(|x| x.one_controller())
        .and_then(|x| x.runnable_trajectory())
        .map_err(input)?;
    let controllers = if a.controllers.is_empty() {
        // The description's own controller: it must be one the CLI can
        // build (not a Python run's `external`).
        vec![
            applied
                .clone()
                .built_in()
                .map_err(input)?
                .spec
                .controller
                .kind(),
        ]
    } else {
        a.controllers
    };
    let plan = SweepPlan {
        controllers,
        base: applied.spec,
        config: applied.config,
        axes: a.options.axes,
        monte_carlo: a.monte_carlo,
    };
    delta_files::check_outputs(
        &[
            ("--out", a.out.as_deref()),
            ("--emit-specs", a.emit_specs.as_deref()),
        ],
        &a.options.over.input_files(),
    )
    .map_err(input)?;
    if let Some(p) = &a.emit_specs {
        plan.check_emit(p).map_err(input)?;
        let Some(n) = plan.write_runs(p, cancel).map_err(Fail::run)? else {
            errln!("interrupted: nothing written to {}", p.display());
            return Ok(INTERRUPTED);
        };
        outln!("sweep: {n} run descriptions written to {}", p.display());
        return Ok(0);
    }
    let Some(out) = a.out.as_deref() else {
        return Ok(2); // clap requires --out without --emit-specs
    };
    // Before the runs: a rows file named for no format they can be in, or
    // one another sweep is writing, is bad input.
    let mut sweep_out = SweepOut::open(out).map_err(input)?;
    // The plan's size and axes are checked here; its runs are made as
    // the sweep goes (a Monte Carlo of millions is not held).
    let n = plan.len().map_err(input)?;
    plan.check_axes().map_err(input)?;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(n as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let s = run_plan_to(&plan, &mut sweep_out, cancel, &|done| {
        bar.set_position(done as u64)
    })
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
            n,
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
