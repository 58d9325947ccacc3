//! `reproduce`: the paper's Tables 1 and 2 beside ours.

use crate::fail::{Fail, INTERRUPTED};
use crate::table;
use clap::Args;
use delta_dyn::model::DeltaParams;
use delta_dyn::sim::Cancel;
use std::path::PathBuf;

/// `reproduce`'s arguments.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Write each run's MCAP log and figures into this folder (created if missing)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the tables as JSON instead
    #[arg(long)]
    json: bool,
    /// Robot parameters (TOML); e.g. docs/reproduction/robot-paper-orientation.toml
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
}

pub fn reproduce(a: ReproduceArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let params = match &a.robot {
        Some(p) => DeltaParams::from_toml_file(p).map_err(Fail::bad)?,
        None => DeltaParams::default(),
    };
    let out = a.out.as_deref();
    let inputs: Vec<_> = a
        .robot
        .iter()
        .map(|p| ("--robot".to_string(), p.clone()))
        .collect();
    // A folder that cannot be made, or an output that cannot be written,
    // is bad input, found before any run.
    if let Some(d) = out {
        delta_run::reproduce::check_outputs(d, &inputs).map_err(Fail::bad)?;
    }
    let Some(tables) =
        delta_run::reproduce::reproduce(&params, out, &inputs, &super::source(), cancel)
            .map_err(Fail::run)?
    else {
        errln!("interrupted: the runs done so far are in the output folder");
        return Ok(INTERRUPTED);
    };
    if a.json {
        super::print_json(&tables)?;
        return Ok(0);
    }
    table::print_reproduction(&tables);
    if let Some(d) = out {
        outln!("\nlogs and figures: {}", d.display());
    }
    Ok(0)
}
