//! `retrofit`: the retrofit study (an existing drive, alone and with
//! SLIT2FNN beside it, on ideal and real actuators).

use crate::fail::{Fail, Given, INTERRUPTED};
use clap::Args;
use delta_dyn::sim::Cancel;
use delta_run::retrofit::{RetrofitStudy, retrofit_markdown};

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
    /// Print the rows as JSON instead
    #[arg(long)]
    json: bool,
}

/// A help text with the study's default.
fn with_default(help: &str, default: impl std::fmt::Display) -> String {
    format!("{help} [default: {default}]")
}

/// Which flag sets which of the study's checked fields.
const FLAGS: [(&str, &str); 3] = [
    ("actuator encoder_counts", "--encoder-counts"),
    ("actuator delay_periods", "--delay"),
    ("limit_fraction", "--limit-fraction"),
];

pub fn retrofit(a: RetrofitArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let d = RetrofitStudy::default();
    let study = RetrofitStudy {
        encoder_counts: a.encoder_counts.unwrap_or(d.encoder_counts),
        delay_periods: a.delay.unwrap_or(d.delay_periods),
        limit_fraction: a.limit_fraction.unwrap_or(d.limit_fraction),
    };
    let given = Given {
        options: None,
        own: &FLAGS,
    };
    study.validate().map_err(|e| Fail::input(e, &given))?;
    let Some(rows) = study.run(cancel).map_err(Fail::run)? else {
        errln!("interrupted");
        return Ok(INTERRUPTED);
    };
    if a.json {
        super::print_json(&rows)?;
    } else {
        out!("{}", retrofit_markdown(&rows));
    }
    Ok(0)
}
