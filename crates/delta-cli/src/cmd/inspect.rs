//! `inspect`: what an MCAP log holds, and its metrics recomputed.

use crate::fail::Fail;
use crate::table;
use clap::Args;
use std::path::PathBuf;

/// `inspect`'s arguments.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// The MCAP file
    file: PathBuf,
    /// Print the result as JSON
    #[arg(long)]
    json: bool,
}

pub fn inspect(a: InspectArgs) -> Result<i32, Fail> {
    let out = delta_log::inspect(&a.file).map_err(Fail::bad)?;
    if a.json {
        super::print_json(&out)?;
    } else {
        table::print_inspection(&a.file.display().to_string(), &out);
    }
    Ok(0)
}
