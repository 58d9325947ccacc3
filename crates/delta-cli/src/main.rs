//! `delta-cli`: run, compare and sweep SLIT2FNN control scenarios of a Delta
//! robot, write MCAP logs for Foxglove and plots. A thin layer over the
//! `delta-dyn` and `it2fnn` crates.
// A binary exports nothing: `pub` marks what sibling modules use.
#![allow(unreachable_pub)]

mod commands;
mod plots;
mod units;

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Simulate SLIT2FNN (and other) trajectory control of a Delta parallel
/// robot, after Lu, Zhao and Liu, Neurocomputing 2018.
#[derive(Parser, Debug)]
#[command(name = "delta-cli", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The scenario options shared by `run`, `compare` and `sweep`. Defaults are
/// the paper's sim 3: the helix with a 2 kg payload added at 4 s, 8 s at
/// 1 kHz.
#[derive(Args, Debug, Clone)]
struct ScenarioArgs {
    /// circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    #[arg(long, default_value = "helix")]
    trajectory: String,
    /// Payload added to the platform (kg or g), e.g. 2kg, 500g
    #[arg(long, default_value = "2kg", value_parser = units::mass, allow_hyphen_values = true)]
    payload: f64,
    /// When the payload is added (s or ms); 0s = from the start
    #[arg(long, default_value = "4s", value_parser = units::time, allow_hyphen_values = true)]
    payload_at: f64,
    /// Simulated duration (s or ms)
    #[arg(long, default_value = "8s", value_parser = units::time, allow_hyphen_values = true)]
    duration: f64,
    /// Control period (s, ms or us)
    #[arg(long, default_value = "1ms", value_parser = units::time, allow_hyphen_values = true)]
    dt: f64,
    /// Plant integration steps (RK4) per control period
    #[arg(long, default_value_t = 1)]
    substeps: u32,
    /// Run PD alone until this time, then the controller (sim 2: 8s)
    #[arg(long, value_parser = units::time, allow_hyphen_values = true)]
    switch_at: Option<f64>,
    /// Robot parameters (TOML, see `delta-cli defaults`)
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Controller settings (TOML, see `delta-cli defaults`)
    #[arg(long)]
    controller_config: Option<PathBuf>,
    /// Sensor noise on q (rad) and q̇ (10× that, rad/s), e.g. --noise 1e-4
    #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
    noise: Option<f64>,
    /// Seed of the sensor noise
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one scenario and print its metrics.
    ///
    /// Examples:
    ///   delta-cli run --trajectory helix --payload 2kg        (the paper's sim 3)
    ///   delta-cli run --trajectory circle --payload 0kg        (sim 1)
    ///   delta-cli run --trajectory circle --payload 0kg --duration 16s --switch-at 8s   (sim 2)
    ///   delta-cli run --controller pd --out pd.mcap --summary pd.json --plots figs/
    #[command(verbatim_doc_comment)]
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// slit2fnn | t1fnn | pd | pid | pd-gravity | computed-torque
        #[arg(long, default_value = "slit2fnn")]
        controller: String,
        /// Write an MCAP log (opens in Foxglove)
        #[arg(long)]
        out: Option<PathBuf>,
        /// Logging rate of the MCAP channels (Hz); the simulation still runs at full rate
        #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
        log_rate: Option<f64>,
        /// Write the summary as JSON
        #[arg(long)]
        summary: Option<PathBuf>,
        /// Write PNG figures into this (existing) folder
        #[arg(long)]
        plots: Option<PathBuf>,
    },
    /// Run several controllers on the same scenario and print one table.
    ///
    /// Example:
    ///   delta-cli compare --controllers pd,computed-torque,slit2fnn --json cmp.json
    #[command(verbatim_doc_comment)]
    Compare {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Comma-separated controllers (default: all six)
        #[arg(
            long,
            default_value = "pd,pid,pd-gravity,computed-torque,t1fnn,slit2fnn"
        )]
        controllers: String,
        /// Write the table as JSON
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write the table as CSV
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Run a grid or a seeded Monte Carlo over uncertainties and gains, in
    /// parallel, one CSV or JSON-lines row per run.
    ///
    /// Each of --payloads, --friction-scale, --mass-scale, --noise-std, --beta,
    /// --kp, --kd takes a comma list (grid) or, with --monte-carlo N, a range
    /// LO..HI sampled uniformly.
    ///
    /// Examples:
    ///   delta-cli sweep --controllers pd,slit2fnn --payloads 0,2,5 --out grid.csv
    ///   delta-cli sweep --monte-carlo 200 --payloads 0..5 --friction-scale 0.5..2 --out mc.jsonl
    #[command(verbatim_doc_comment)]
    Sweep {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Comma-separated controllers
        #[arg(long, default_value = "slit2fnn")]
        controllers: String,
        /// Payload values (kg)
        #[arg(long)]
        payloads: Option<String>,
        /// Friction scale of the plant
        #[arg(long)]
        friction_scale: Option<String>,
        /// Mass scale of the plant (model-based controllers keep the nominal model)
        #[arg(long)]
        mass_scale: Option<String>,
        /// Sensor noise standard deviation on q (rad; 10× on q̇)
        #[arg(long)]
        noise_std: Option<String>,
        /// Learning rate β of the networks
        #[arg(long)]
        beta: Option<String>,
        /// K_P of PD and of the networks' PD
        #[arg(long, allow_hyphen_values = true)]
        kp: Option<String>,
        /// K_D of PD and of the networks' PD
        #[arg(long, allow_hyphen_values = true)]
        kd: Option<String>,
        /// Number of Monte Carlo runs per controller (ranges LO..HI)
        #[arg(long)]
        monte_carlo: Option<usize>,
        /// Rows file: .csv, or .json / .jsonl for JSON lines
        #[arg(long)]
        out: PathBuf,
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
        /// Write each run's MCAP log and figures into this (existing) folder
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the tables as JSON instead
        #[arg(long)]
        json: bool,
        /// Robot parameters (TOML); e.g. docs/reproduction/robot-paper-orientation.toml
        #[arg(long)]
        robot: Option<PathBuf>,
    },
    /// Print the default robot and controller configuration as TOML.
    ///
    /// Example:
    ///   delta-cli defaults --robot-file robot.toml --controller-file ctl.toml
    #[command(verbatim_doc_comment)]
    Defaults {
        /// Write the robot TOML here instead of printing it
        #[arg(long)]
        robot_file: Option<PathBuf>,
        /// Write the controller TOML here instead of printing it
        #[arg(long)]
        controller_file: Option<PathBuf>,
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

fn main() {
    let cli = Cli::parse();
    let code = match commands::dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    };
    std::process::exit(code);
}
