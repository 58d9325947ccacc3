//! `run`: one run with its outputs.

use crate::args::{ScenarioArgs, TuningArgs};
use crate::{Fail, INTERRUPTED, table};
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::Cancel;
use delta_run::{Job, Outcome, Outputs};
use std::path::PathBuf;

/// The files `run` may write.
#[derive(Debug)]
pub struct RunOutputs {
    pub out: Option<PathBuf>,
    pub log_rate: Option<f64>,
    pub log_compression: delta_run::LogCompression,
    pub summary: Option<PathBuf>,
    pub plots: Option<PathBuf>,
}

pub fn run(
    a: &ScenarioArgs,
    tuning: &TuningArgs,
    controller: Option<ControllerKind>,
    o: RunOutputs,
    print_spec: bool,
    cancel: &Cancel,
) -> Result<i32, Fail> {
    let flags = (a, [("log_rate_hz", "--log-rate")]);
    let input = |e| Fail::input(e, &flags);
    let mut over = a.overrides(tuning.tuning()).map_err(input)?;
    over.controller = controller;
    let spec = over.spec_to_run().map_err(input)?;
    if print_spec {
        out!("{}", spec.to_toml().map_err(input)?);
        return Ok(0);
    }
    let outputs = Outputs {
        mcap: o.out,
        log_rate_hz: o.log_rate,
        log_compression: o.log_compression,
        summary: o.summary,
        plots: o.plots,
        source: super::source(),
        metadata: [(
            "command_line".to_string(),
            std::env::args_os()
                .map(|s| s.to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join(" "),
        )]
        .into(),
    };
    // Every check and every output opened before the run starts.
    let job = Job::new(spec.validate().map_err(input)?, &outputs).map_err(input)?;
    match job.run(cancel, None).map_err(Fail::run)? {
        Outcome::Interrupted { at_s, log } => {
            match log {
                Some(p) => errln!(
                    "interrupted at t = {at_s:.3} s: wrote a valid log of the first {at_s:.3} s to {}",
                    p.display()
                ),
                None => errln!("interrupted at t = {at_s:.3} s"),
            }
            Ok(INTERRUPTED)
        }
        Outcome::Completed {
            report, written, ..
        } => {
            if let Some(p) = &written.mcap {
                outln!(
                    "log: {} (open it in Foxglove: File > Open local file)",
                    p.display()
                );
            }
            if let Some(p) = &written.summary {
                outln!("summary: {}", p.display());
            }
            if let Some(dir) = &outputs.plots {
                outln!("plots: {} files in {}", written.plots.len(), dir.display());
            }
            table::print_report(&report);
            Ok(0)
        }
    }
}
