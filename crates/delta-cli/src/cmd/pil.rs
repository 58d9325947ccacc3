//! `pil`: processor-in-the-loop runs of the paper's scenarios, the joint
//! controllers on the emulated Cortex-M4F, checked bit for bit against
//! the host.

use crate::fail::{Fail, INTERRUPTED};
use clap::Args;
use delta_dyn::Error;
use delta_dyn::sim::{Cancel, Preset, RunSpec};
use delta_run::pil::{
    DEFAULT_FIRMWARE, DEFAULT_TIMEOUT_S, PilOptions, PilRow, WireFault, pil_markdown, run_pil,
};
use std::path::PathBuf;
use std::time::Duration;

/// `pil`'s arguments.
#[derive(Args, Debug)]
pub struct PilArgs {
    /// The scenarios, of sim1, sim2, sim3
    #[arg(default_values_t = ["sim1".to_string(), "sim3".to_string()])]
    scenarios: Vec<String>,
    /// The firmware's `pil` program (built by `cargo build --release --bin pil` in examples/firmware-qemu)
    #[arg(long, value_name = "ELF", default_value = DEFAULT_FIRMWARE)]
    firmware: PathBuf,
    /// How long the board may take to answer a frame, s
    #[arg(long, value_name = "TIME", value_parser = delta_run::units::time, default_value_t = DEFAULT_TIMEOUT_S)]
    timeout: f64,
    /// Flip a bit of measurement frame N on the wire (the board must detect it)
    #[arg(long, value_name = "N", conflicts_with = "drop_frame", value_parser = clap::value_parser!(u32).range(1..))]
    corrupt_frame: Option<u32>,
    /// Lose measurement frame N on the wire (the board must detect it)
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    drop_frame: Option<u32>,
    /// Print the rows as JSON instead
    #[arg(long)]
    json: bool,
}

pub fn pil(a: PilArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let presets = a
        .scenarios
        .iter()
        .map(|s| s.parse::<Preset>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(Fail::bad)?;
    if !(a.timeout > 0.0 && a.timeout <= 3600.0) {
        return Err(Fail::bad(Error::InvalidParam {
            field: "--timeout",
            value: a.timeout,
            allowed: "(0, 3600] s",
        }));
    }
    let options = PilOptions {
        firmware: a.firmware,
        timeout: Duration::from_secs_f64(a.timeout),
        fault: match (a.corrupt_frame, a.drop_frame) {
            (Some(frame), _) => Some(WireFault::Corrupt { frame }),
            (_, Some(frame)) => Some(WireFault::Drop { frame }),
            _ => None,
        },
        ..PilOptions::default()
    };
    let mut rows = Vec::new();
    for p in presets {
        match run_pil(RunSpec::preset(p), &options, cancel) {
            Ok(r) => rows.push(PilRow::of(&r)),
            Err(Error::Interrupted { .. }) => {
                errln!("interrupted");
                return Ok(INTERRUPTED);
            }
            Err(e) => return Err(Fail::run(e)),
        }
    }
    if a.json {
        super::print_json(&rows)?;
    } else {
        out!("{}", pil_markdown(&rows));
    }
    if let Some(r) = rows.iter().find(|r| !r.identical) {
        errln!(
            "{}: the board's run differs from the host's from step {}",
            r.scenario,
            r.first_difference_step.unwrap_or_default()
        );
        return Ok(1);
    }
    Ok(0)
}
