//! The command line: its subcommands, each with the arguments of its own
//! file in `cmd/`.

use crate::cmd::{compare, defaults, export, inspect, pil, reproduce, retrofit, run, sweep};
use clap::{Parser, Subcommand};

/// Simulate SLIT2FNN (and other) trajectory control of a Delta parallel
/// robot, after Lu, Zhao and Liu, Neurocomputing 2018.
///
/// Exit codes: 0 done, 1 the run failed, 2 bad input, 130 interrupted.
#[derive(Parser, Debug)]
#[command(name = "delta-cli", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one scenario and print its metrics.
    ///
    /// Examples:
    ///   delta-cli run --preset sim3                                (the paper's sim 3)
    ///   delta-cli run --trajectory helix --payload 2kg --payload-at 4s   (the same)
    ///   delta-cli run --preset sim1 --controller pd --out pd.mcap --summary pd.json --plots figs/
    ///   delta-cli run --preset sim3 --beta 4 --print-spec > run.toml
    ///   delta-cli run --spec run.toml
    ///   delta-cli run --spec-from pd.mcap                          (replays the logged run)
    #[command(verbatim_doc_comment)]
    Run(run::RunArgs),
    /// Run several controllers on the same scenario and print one table.
    ///
    /// Examples:
    ///   delta-cli compare                                        (all six on sim 3)
    ///   delta-cli compare --preset sim1 --controllers pd,computed-torque,slit2fnn --json cmp.json
    #[command(verbatim_doc_comment)]
    Compare(compare::CompareArgs),
    /// Run a grid or a seeded Monte Carlo over uncertainties and gains, in
    /// parallel, one CSV or JSON-lines row per run.
    ///
    /// Each sweep axis takes a comma list (grid) or, with --monte-carlo N,
    /// a range LO..HI sampled uniformly; a quantity not given keeps the
    /// scenario's value.
    ///
    /// Examples:
    ///   delta-cli sweep --controllers pd,slit2fnn --payloads 0,2,5 --out grid.csv
    ///   delta-cli sweep --monte-carlo 200 --payloads 0..5 --friction-scale 0.5..2 --out mc.jsonl
    ///   delta-cli sweep --preset sim1 --monte-carlo 1000 --payloads 0..5 --emit-specs runs.jsonl
    #[command(verbatim_doc_comment)]
    Sweep(sweep::SweepArgs),
    /// Reproduce the paper's Tables 1 and 2: sims 1-3 with PD and SLIT2FNN,
    /// beside the paper's numbers.
    ///
    /// Examples:
    ///   delta-cli reproduce
    ///   delta-cli reproduce --out repro/ --json > tables.json
    ///   delta-cli reproduce --robot docs/reproduction/robot-paper-orientation.toml
    #[command(verbatim_doc_comment)]
    Reproduce(reproduce::ReproduceArgs),
    /// The retrofit study: sims 1-3 and pick-and-place with an existing
    /// drive (PD, PID, PID with anti-windup, and that PID with the network
    /// learning from its P and D parts), alone and with SLIT2FNN beside
    /// it, on an ideal actuator, a 2^14-count encoder, one period of delay,
    /// a slew limit, torque limits that bind (reported or not, and a lower
    /// one held long), all together, and a 4x faster drive loop
    /// (docs/RETROFIT.md).
    ///
    /// Examples:
    ///   delta-cli retrofit
    ///   delta-cli retrofit --encoder-counts 4096 --delay 2 --limit-fraction 0.8
    ///   delta-cli retrofit --out retrofit/     (every run's MCAP log and the table)
    ///   delta-cli retrofit --json > retrofit.json
    #[command(verbatim_doc_comment)]
    Retrofit(retrofit::RetrofitArgs),
    /// Processor-in-the-loop: the joint controllers on an emulated
    /// Cortex-M4F (QEMU), in its 1 kHz interrupt, the robot here, one
    /// checksummed frame each way a period over its UART; each run is
    /// checked bit for bit against the same controller code on the host
    /// (docs/FIRMWARE.md). Build the firmware first: `cargo build --release
    /// --bin pil` in examples/firmware-qemu (./scripts/pil does both).
    ///
    /// Examples:
    ///   delta-cli pil
    ///   delta-cli pil sim1 sim2 sim3 --json
    ///   delta-cli pil sim1 --corrupt-frame 500
    #[command(verbatim_doc_comment)]
    Pil(pil::PilArgs),
    /// Print the default robot and controller settings and a run description
    /// as TOML, or write them to files.
    ///
    /// Examples:
    ///   delta-cli defaults --robot-file robot.toml --controller-file ctl.toml
    ///   delta-cli defaults --preset sim3 --spec-file run.toml
    #[command(verbatim_doc_comment)]
    Defaults(defaults::DefaultsArgs),
    /// Write the robot as a MuJoCo model (MJCF): arms on hinges, the
    /// platform on slides, the forearms as tendons held at their length by
    /// equality constraints, motors on the shoulders (see docs/MUJOCO.md).
    ///
    /// Examples:
    ///   delta-cli export --mjcf robot.xml
    ///   delta-cli export --mjcf robot.xml --robot robot.toml --payload 2kg
    #[command(verbatim_doc_comment)]
    Export(export::ExportArgs),
    /// Describe an MCAP log: channels, message counts, time range, metrics
    /// recomputed from the logged data.
    ///
    /// Example:
    ///   delta-cli inspect run.mcap
    #[command(verbatim_doc_comment)]
    Inspect(inspect::InspectArgs),
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    /// Every command's help, short and long, depth first.
    fn helps(cmd: &mut clap::Command, path: &str, out: &mut Vec<(String, String)>) {
        out.push((path.to_string(), cmd.render_help().to_string()));
        out.push((path.to_string(), cmd.render_long_help().to_string()));
        for sub in cmd.get_subcommands_mut() {
            let p = format!("{path} {}", sub.get_name());
            helps(sub, &p, out);
        }
    }

    /// No `--help` shows rustdoc's link markup (``[`Drive`]``,
    /// `](crate::...)`): the help texts come from doc comments, whose
    /// links read as noise in a terminal.
    #[test]
    fn no_help_shows_rustdoc_markup() {
        let mut all = Vec::new();
        helps(&mut Cli::command(), "delta-cli", &mut all);
        assert!(all.len() > 16, "every subcommand's help is read");
        for (path, text) in &all {
            for (k, _) in text.match_indices("[`") {
                let rest = &text[k..];
                let end = rest.find('\n').unwrap_or(rest.len());
                assert!(
                    !rest[..end].contains("`]"),
                    "`{path} --help` shows rustdoc markup: {}",
                    &rest[..end]
                );
            }
            assert!(
                !text.contains("](crate::"),
                "`{path} --help`: a rustdoc link"
            );
            assert!(
                !text.contains("](super::"),
                "`{path} --help`: a rustdoc link"
            );
        }
    }

    /// `--drive` offers the drive controllers only: not the learning
    /// controllers, nor `none`, which run beside a drive, not as one.
    #[test]
    fn drive_offers_only_drive_controllers() {
        let cmd = Cli::command();
        let mut seen = 0;
        for sub in cmd.get_subcommands() {
            let Some(arg) = sub.get_arguments().find(|a| a.get_id() == "drive") else {
                continue;
            };
            seen += 1;
            let values: Vec<String> = arg
                .get_possible_values()
                .iter()
                .map(|v| v.get_name().to_string())
                .collect();
            assert!(
                values.len() >= 2,
                "{} --drive lists its values",
                sub.get_name()
            );
            for not in ["slit2fnn", "t1fnn", "none"] {
                assert!(
                    !values.iter().any(|v| v == not),
                    "{} --drive offers {not}: {values:?}",
                    sub.get_name()
                );
            }
        }
        assert!(seen >= 1, "a subcommand takes --drive");
    }
}
