//! `retrofit`: the retrofit study (an existing drive, alone and with
//! SLIT2FNN beside it, on ideal and real actuators).

use crate::{Fail, INTERRUPTED};
use delta_dyn::sim::Cancel;
use delta_run::{RetrofitStudy, retrofit_markdown};

pub fn retrofit(
    encoder_counts: Option<u32>,
    delay: Option<u32>,
    limit_fraction: Option<f64>,
    json: bool,
    cancel: &Cancel,
) -> Result<i32, Fail> {
    let d = RetrofitStudy::default();
    let study = RetrofitStudy {
        encoder_counts: encoder_counts.unwrap_or(d.encoder_counts),
        delay_periods: delay.unwrap_or(d.delay_periods),
        limit_fraction: limit_fraction.unwrap_or(d.limit_fraction),
    };
    let flags = [
        ("actuator encoder_counts", "--encoder-counts"),
        ("actuator delay_periods", "--delay"),
        ("limit_fraction", "--limit-fraction"),
    ];
    study.validate().map_err(|e| Fail::input(e, &flags))?;
    let Some(rows) = study.run(cancel).map_err(Fail::run)? else {
        errln!("interrupted");
        return Ok(INTERRUPTED);
    };
    if json {
        super::print_json(&rows)?;
    } else {
        out!("{}", retrofit_markdown(&rows));
    }
    Ok(0)
}
