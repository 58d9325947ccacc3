//! `retrofit`: the retrofit study (an existing drive, alone and with
//! SLIT2FNN beside it, on ideal and real actuators), and with `--out` its
//! runs' logs and table.

use crate::fail::{Fail, Given, INTERRUPTED};
use clap::Args;
use delta_dyn::sim::Cancel;
use delta_run::retrofit::{RetrofitStudy, retrofit_markdown};
use std::path::PathBuf;

/// `retrofit`'s arguments: the study's real actuators.
#[derive(Args, Debug)]
pub struct RetrofitArgs {
    /// Encoder counts per revolution of the encoder case
    #[arg(long, help = with_default("Encoder counts per revolution of the encoder case", RetrofitStudy::default().encoder_counts))]
    encoder_counts: Option<u32>,
    /// Delay of the delay case, control periods
    #[arg(long, value_name = "PERIODS", help = with_default("Delay of the delay case, control periods", RetrofitStudy::default().delay_periods))]
    delay: Option<u32>,
    /// Torque limit as a fraction of the drive's peak torque on the ideal actuator, (0, 1]
    #[arg(long, value_parser = delta_run::units::number, help = with_default("Torque limit as a fraction of the drive's peak torque on the ideal actuator, (0, 1]", RetrofitStudy::default().limit_fraction))]
    limit_fraction: Option<f64>,
    /// The long-saturation case's torque limit, the same way, (0, 1]
    #[arg(long, value_parser = delta_run::units::number, help = with_default("The long-saturation case's torque limit, the same way, (0, 1]", RetrofitStudy::default().long_limit_fraction))]
    long_limit_fraction: Option<f64>,
    /// The slew case's slew limit, N·m/s
    #[arg(long, value_name = "RATE", value_parser = delta_run::units::torque_rate, help = with_default("The slew case's slew limit, N·m/s", RetrofitStudy::default().slew_nm_per_s))]
    slew: Option<f64>,
    /// Write every run's MCAP log (zstd) and the table (retrofit.md, retrofit.json) into this folder (created if missing)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The logs' rate with --out, Hz [default: every control step]
    #[arg(long, value_name = "HZ", requires = "out", value_parser = delta_run::units::number)]
    log_rate: Option<f64>,
    /// Print the rows as JSON instead
    #[arg(long)]
    json: bool,
}

/// A help text with the study's default.
fn with_default(help: &str, default: impl std::fmt::Display) -> String {
    format!("{help} [default: {default}]")
}

/// Which flag sets which of the study's checked fields.
const FLAGS: [(&str, &str); 6] = [
    ("actuator encoder_counts", "--encoder-counts"),
    ("actuator delay_periods", "--delay"),
    ("actuator slew_nm_per_s", "--slew"),
    ("limit_fraction", "--limit-fraction"),
    ("long_limit_fraction", "--long-limit-fraction"),
    ("log_rate_hz", "--log-rate"),
];

pub fn retrofit(a: RetrofitArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let d = RetrofitStudy::default();
    let study = RetrofitStudy {
        encoder_counts: a.encoder_counts.unwrap_or(d.encoder_counts),
        delay_periods: a.delay.unwrap_or(d.delay_periods),
        limit_fraction: a.limit_fraction.unwrap_or(d.limit_fraction),
        long_limit_fraction: a.long_limit_fraction.unwrap_or(d.long_limit_fraction),
        slew_nm_per_s: a.slew.unwrap_or(d.slew_nm_per_s),
        log_rate_hz: a.log_rate,
    };
    let given = Given {
        options: None,
        own: &FLAGS,
    };
    study.validate().map_err(|e| Fail::input(e, &given))?;
    let out = a.out.as_deref();
    // A folder that cannot be made, or a log that cannot be written, is
    // bad input, found before any run.
    if let Some(d) = out {
        study.check_outputs(d).map_err(Fail::bad)?;
    }
    let Some(rows) = study
        .run(out, &super::source(), cancel)
        .map_err(Fail::run)?
    else {
        errln!("interrupted: the logs of the runs done so far are in the output folder");
        return Ok(INTERRUPTED);
    };
    if a.json {
        super::print_json(&rows)?;
    } else {
        out!("{}", retrofit_markdown(&rows));
    }
    if let Some(d) = out {
        errln!("logs and table: {}", d.display());
    }
    Ok(0)
}
