//! `run`: one run with its outputs.

use crate::fail::{Fail, Given, INTERRUPTED};
use crate::options::{OptionArgs, RunScope};
use crate::table;
use clap::Args;
use delta_dyn::sim::Cancel;
use delta_run::outputs::{Job, Outcome, Outputs};

/// `run`'s arguments.
#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    options: OptionArgs<RunScope>,
    /// Print the run description (TOML) instead of running it
    #[arg(long)]
    print_spec: bool,
}

pub fn run(a: RunArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let over = &a.options.over;
    let given = Given {
        options: Some(over),
        own: &[],
    };
    let input = |e| Fail::input(e, &given);
    let applied = over
        .apply()
        .and_then(|a| a.one_controller())
        .and_then(|a| a.built_in())
        .map_err(input)?;
    let spec = applied.spec;
    if a.print_spec {
        out!("{}", spec.to_toml().map_err(input)?);
        return Ok(0);
    }
    let outputs = Outputs {
        source: super::source(),
        metadata: [(
            "command_line".to_string(),
            std::env::args_os()
                .map(|s| s.to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join(" "),
        )]
        .into(),
        ..applied.outputs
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
