//! `delta-cli`: run, compare and sweep SLIT2FNN control scenarios of a Delta
//! robot, write MCAP logs for Foxglove and plots. It only parses options
//! into a run description and prints results: every run goes through
//! `delta_run`.
// A binary exports nothing: `pub` marks what sibling modules use.
#![allow(unreachable_pub)]

// Printing that cannot panic: a closed stdout or stderr (`delta-cli ... |
// head`) loses the text, not the run's files (`println!` would panic).
// Messages and tables go to standard output, or to standard error when
// standard output carries a file the user asked for (`--out /dev/stdout`).
// A closed stream is ignored (`delta-cli … | head`).
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if crate::stdout_is_output() {
            let _ = writeln!(std::io::stderr(), $($t)*);
        } else {
            let _ = writeln!(std::io::stdout(), $($t)*);
        }
    }};
}
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if crate::stdout_is_output() {
            let _ = write!(std::io::stderr(), $($t)*);
        } else {
            let _ = write!(std::io::stdout(), $($t)*);
            let _ = std::io::stdout().flush();
        }
    }};
}
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

mod args;
mod cmd;
mod table;
mod units;

use args::{ScenarioArgs, TuningArgs};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use delta_dyn::Error;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, Preset, RunSpec};
use delta_run::Axis;
use std::path::PathBuf;

/// Simulate SLIT2FNN (and other) trajectory control of a Delta parallel
/// robot, after Lu, Zhao and Liu, Neurocomputing 2018.
///
/// Exit codes: 0 done, 1 the run failed, 2 bad input, 130 interrupted.
#[derive(Parser, Debug)]
#[command(name = "delta-cli", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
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
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        #[command(flatten)]
        tuning: TuningArgs,
        /// The controller
        #[arg(long, value_enum)]
        controller: Option<ControllerKind>,
        /// Write an MCAP log (opens in Foxglove; stores the run description)
        #[arg(long, value_name = "FILE.mcap")]
        out: Option<PathBuf>,
        /// Logging rate of the MCAP channels (Hz); the simulation still runs at full rate
        #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
        log_rate: Option<f64>,
        /// Compression of the MCAP log: none (fastest, largest), lz4, zstd (smallest)
        #[arg(long, value_parser = str::parse::<delta_run::LogCompression>, default_value = "none")]
        log_compression: delta_run::LogCompression,
        /// Write the summary as JSON
        #[arg(long, value_name = "FILE.json")]
        summary: Option<PathBuf>,
        /// Write PNG figures into this folder (created if missing)
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Print the run description (TOML) instead of running it
        #[arg(long)]
        print_spec: bool,
    },
    /// Run several controllers on the same scenario and print one table.
    ///
    /// Examples:
    ///   delta-cli compare                                        (all six on sim 3)
    ///   delta-cli compare --preset sim1 --controllers pd,computed-torque,slit2fnn --json cmp.json
    #[command(verbatim_doc_comment)]
    Compare {
        #[command(flatten)]
        scenario: ScenarioArgs,
        #[command(flatten)]
        tuning: TuningArgs,
        /// Comma-separated controllers
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = ControllerKind::ALL)]
        controllers: Vec<ControllerKind>,
        /// Write the reports as JSON
        #[arg(long, value_name = "FILE.json")]
        json: Option<PathBuf>,
        /// Write the table as CSV
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<PathBuf>,
    },
    /// Run a grid or a seeded Monte Carlo over uncertainties and gains, in
    /// parallel, one CSV or JSON-lines row per run.
    ///
    /// Each of --payloads, --friction-scale, --mass-scale, --noise-std, --beta,
    /// --kp, --kd takes a comma list (grid) or, with --monte-carlo N, a range
    /// LO..HI sampled uniformly; a quantity not given keeps the scenario's value.
    ///
    /// Examples:
    ///   delta-cli sweep --controllers pd,slit2fnn --payloads 0,2,5 --out grid.csv
    ///   delta-cli sweep --monte-carlo 200 --payloads 0..5 --friction-scale 0.5..2 --out mc.jsonl
    ///   delta-cli sweep --preset sim1 --monte-carlo 1000 --payloads 0..5 --emit-specs runs.jsonl
    #[command(verbatim_doc_comment)]
    Sweep {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Comma-separated controllers [default: the scenario's]
        #[arg(long, value_enum, value_delimiter = ',')]
        controllers: Vec<ControllerKind>,
        /// Payload values (kg)
        #[arg(long)]
        payloads: Option<Axis>,
        /// Friction scale of the plant
        #[arg(long)]
        friction_scale: Option<Axis>,
        /// Mass scale of the plant (model-based controllers keep the nominal model)
        #[arg(long)]
        mass_scale: Option<Axis>,
        /// Sensor noise standard deviation on q (rad; 10x on q̇)
        #[arg(long)]
        noise_std: Option<Axis>,
        /// Learning rate β of the networks
        #[arg(long)]
        beta: Option<Axis>,
        /// K_P of every controller with a PD part
        #[arg(long, allow_hyphen_values = true)]
        kp: Option<Axis>,
        /// K_D of every controller with a PD part
        #[arg(long, allow_hyphen_values = true)]
        kd: Option<Axis>,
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
    },
    /// Reproduce the paper's Tables 1 and 2: sims 1-3 with PD and SLIT2FNN,
    /// beside the paper's numbers.
    ///
    /// Examples:
    ///   delta-cli reproduce
    ///   delta-cli reproduce --out repro/ --json > tables.json
    ///   delta-cli reproduce --robot docs/reproduction/robot-paper-orientation.toml
    #[command(verbatim_doc_comment)]
    Reproduce {
        /// Write each run's MCAP log and figures into this folder (created if missing)
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print the tables as JSON instead
        #[arg(long)]
        json: bool,
        /// Robot parameters (TOML); e.g. docs/reproduction/robot-paper-orientation.toml
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
    },
    /// The retrofit study: sims 1-3 and pick-and-place with an existing PD
    /// drive, alone and with SLIT2FNN beside it, on an ideal actuator, a
    /// 2^14-count encoder, one period of delay, a torque limit that binds,
    /// all three, and a 4x faster drive loop (docs/RETROFIT.md).
    ///
    /// Examples:
    ///   delta-cli retrofit
    ///   delta-cli retrofit --encoder-counts 4096 --delay 2 --limit-fraction 0.8
    ///   delta-cli retrofit --json > retrofit.json
    #[command(verbatim_doc_comment)]
    Retrofit {
        /// Encoder counts per revolution of the encoder case
        #[arg(long)]
        encoder_counts: Option<u32>,
        /// Delay of the delay case, control periods
        #[arg(long, value_name = "PERIODS")]
        delay: Option<u32>,
        /// Torque limit as a fraction of the drive's peak torque on the ideal actuator, (0, 1]
        #[arg(long, value_parser = units::number)]
        limit_fraction: Option<f64>,
        /// Print the rows as JSON instead
        #[arg(long)]
        json: bool,
    },
    /// Print the default robot and controller settings and a run description
    /// as TOML, or write them to files.
    ///
    /// Examples:
    ///   delta-cli defaults --robot-file robot.toml --controller-file ctl.toml
    ///   delta-cli defaults --preset sim3 --spec-file run.toml
    #[command(verbatim_doc_comment)]
    Defaults {
        /// Write the robot TOML here
        #[arg(long, value_name = "FILE")]
        robot_file: Option<PathBuf>,
        /// Write the controller settings TOML here
        #[arg(long, value_name = "FILE")]
        controller_file: Option<PathBuf>,
        /// Write a run description (TOML, for `run --spec`) here
        #[arg(long, value_name = "FILE")]
        spec_file: Option<PathBuf>,
        /// The run description of this preset instead of the default one
        #[arg(long, value_enum)]
        preset: Option<Preset>,
    },
    /// Write the robot as a MuJoCo model (MJCF): arms on hinges, the
    /// platform on slides, the forearms as tendons held at their length by
    /// equality constraints, motors on the shoulders (see docs/MUJOCO.md).
    ///
    /// Examples:
    ///   delta-cli export --mjcf robot.xml
    ///   delta-cli export --mjcf robot.xml --robot robot.toml --payload 2kg
    #[command(verbatim_doc_comment)]
    Export {
        /// Write the MJCF model here
        #[arg(long, value_name = "FILE")]
        mjcf: PathBuf,
        /// Robot parameters (TOML, see `delta-cli defaults`)
        #[arg(long, value_name = "FILE")]
        robot: Option<PathBuf>,
        /// Payload on the platform (kg or g), a body of that mass
        #[arg(long, value_parser = units::mass, allow_hyphen_values = true, default_value = "0kg")]
        payload: f64,
    },
    /// Describe an MCAP log: channels, message counts, time range, metrics
    /// recomputed from the logged data.
    ///
    /// Example:
    ///   delta-cli inspect run.mcap
    #[command(verbatim_doc_comment)]
    Inspect {
        /// The MCAP file
        file: PathBuf,
        /// Print the result as JSON
        #[arg(long)]
        json: bool,
    },
}

/// A command that did not succeed: the exit code and the one line to print.
#[derive(Debug)]
pub struct Fail {
    /// 1 (the run failed) or 2 (bad input).
    pub code: i32,
    /// The message.
    pub message: String,
}

/// Which of a command's flags set what an error names, for messages in the
/// user's words ("(set by --payload)").
pub trait Flags {
    /// The flag (or flags, "--duration and --dt") that set a
    /// description's `field`, if the user gave it.
    fn flag_for(&self, field: &str) -> Option<String>;
    /// The flag that gave a sweep's `axis`.
    fn axis_flag(&self, _axis: &str) -> Option<&'static str> {
        None
    }
    /// What to change when a field the user did not give is out of range
    /// because of one they did.
    fn hint_for(&self, _field: &str) -> Option<&'static str> {
        None
    }
}

/// No flag sets anything (the inputs are files).
impl Flags for () {
    fn flag_for(&self, _: &str) -> Option<String> {
        None
    }
}

/// A command's own table, field → flag (a field it sets only from a flag
/// the user gave).
impl<const N: usize> Flags for [(&'static str, &'static str); N] {
    fn flag_for(&self, field: &str) -> Option<String> {
        self.iter()
            .find(|(f, _)| *f == field)
            .map(|&(_, flag)| flag.into())
    }
}

/// The first of two that knows.
impl<A: Flags, B: Flags> Flags for (&A, B) {
    fn flag_for(&self, field: &str) -> Option<String> {
        self.0.flag_for(field).or_else(|| self.1.flag_for(field))
    }
    fn axis_flag(&self, axis: &str) -> Option<&'static str> {
        self.0.axis_flag(axis).or_else(|| self.1.axis_flag(axis))
    }
    fn hint_for(&self, field: &str) -> Option<&'static str> {
        self.0.hint_for(field).or_else(|| self.1.hint_for(field))
    }
}

impl Fail {
    /// Bad input (exit code 2), the message naming the user's flag where
    /// one set the rejected field or sweep axis.
    pub fn input(e: Error, flags: &impl Flags) -> Self {
        let mut message = e.to_string();
        let named = match &e {
            Error::InvalidParam { field, .. } => flags
                .flag_for(field)
                .map(|f| format!(" (set by {f})"))
                .or_else(|| flags.hint_for(field).map(|h| format!(" ({h})"))),
            Error::InAxis { axis, .. } => flags.axis_flag(axis).map(|f| format!(" (set by {f})")),
            Error::RangeWithoutDraws { axis, .. } => flags
                .axis_flag(axis)
                .map(|f| format!(" (set by {f}; add --monte-carlo N or give a comma list)")),
            _ => None,
        };
        message.push_str(&named.unwrap_or_default());
        Self { code: 2, message }
    }

    /// A run that failed (exit code 1).
    pub fn run(e: Error) -> Self {
        Self {
            code: 1,
            message: e.to_string(),
        }
    }
}

/// The exit code of an interrupted command.
pub const INTERRUPTED: i32 = 130;

/// Adds `[default: …]` to the help of the scenario options, from the one
/// place defaults live ([`RunSpec::default`] and it2fnn's `Config`).
fn with_defaults(cmd: clap::Command) -> clap::Command {
    let spec = RunSpec::default();
    let net = it2fnn::Config::<f64>::default();
    let defaults = [
        ("trajectory", spec.trajectory.name().to_string()),
        ("payload", format!("{}kg", spec.payload_kg)),
        ("payload_at", "0s".to_string()),
        ("duration", format!("{}s", spec.duration_s)),
        ("dt", format!("{}ms", spec.dt_s * 1e3)),
        ("substeps", spec.substeps.to_string()),
        ("seed", spec.seed.to_string()),
        ("controller", spec.controller.kind().name().to_string()),
        ("kp", net.kp.to_string()),
        ("kd", net.kd.to_string()),
        ("beta", net.beta.to_string()),
    ];
    let study = delta_run::RetrofitStudy::default();
    let retrofit = [
        ("encoder_counts", study.encoder_counts.to_string()),
        ("delay", study.delay_periods.to_string()),
        ("limit_fraction", study.limit_fraction.to_string()),
    ];
    let mut cmd = cmd.mut_subcommand("retrofit", |mut s| {
        for (id, value) in &retrofit {
            s = s.mut_arg(*id, |a| {
                let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
                a.help(format!("{help} [default: {value}]"))
            });
        }
        s
    });
    for sub in ["run", "compare", "sweep"] {
        cmd = cmd.mut_subcommand(sub, |mut s| {
            for (id, value) in &defaults {
                // A sweep's gains are axes: not given, they keep the run's.
                let axis = sub == "sweep" && ["kp", "kd", "beta"].contains(id);
                if !axis && s.get_arguments().any(|a| a.get_id() == id) {
                    s = s.mut_arg(*id, |a| {
                        let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
                        a.help(format!("{help} [default: {value}]"))
                    });
                }
            }
            s
        });
    }
    cmd
}

/// Set when an argument names the file standard output writes to.
static STDOUT_IS_OUTPUT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether standard output carries one of the command's files.
pub fn stdout_is_output() -> bool {
    STDOUT_IS_OUTPUT.load(std::sync::atomic::Ordering::Relaxed)
}

/// Whether `path` is the file (pipe, device, regular file) standard output
/// writes to: `/dev/stdout`, `/proc/self/fd/1`, or the file it is
/// redirected to.
fn names_stdout(path: &std::ffi::OsStr) -> bool {
    use std::os::fd::AsFd;
    use std::os::unix::fs::MetadataExt;
    let Ok(target) = std::fs::metadata(path) else {
        return false;
    };
    let Ok(fd) = std::io::stdout().as_fd().try_clone_to_owned() else {
        return false;
    };
    let Ok(out) = std::fs::File::from(fd).metadata() else {
        return false;
    };
    target.dev() == out.dev() && target.ino() == out.ino()
}

fn main() {
    // An output on standard output (`--out /dev/stdout | …`): the messages
    // and tables move to standard error so that they do not corrupt it.
    let names = std::env::args_os().skip(1).any(|a| {
        let bytes = std::os::unix::ffi::OsStrExt::as_bytes(a.as_os_str());
        let value = match bytes.iter().position(|&b| b == b'=') {
            Some(i) if bytes.starts_with(b"--") => &bytes[i + 1..],
            _ => bytes,
        };
        !value.is_empty()
            && !value.starts_with(b"-")
            && names_stdout(std::os::unix::ffi::OsStrExt::from_bytes(value))
    });
    STDOUT_IS_OUTPUT.store(names, std::sync::atomic::Ordering::Relaxed);
    let matches = with_defaults(Cli::command()).get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    // Ctrl-C (and SIGTERM, SIGHUP) stop the run at its next control step,
    // which then finishes what it writes; a second one exits at once.
    let cancel = Cancel::new();
    let handler = cancel.clone();
    let _ = ctrlc::set_handler(move || {
        if handler.is_cancelled() {
            std::process::exit(INTERRUPTED);
        }
        handler.cancel();
    });
    let code = match cmd::dispatch(cli.command, &cancel) {
        Ok(code) => code,
        Err(f) => {
            errln!("error: {}", f.message);
            f.code
        }
    };
    std::process::exit(code);
}
