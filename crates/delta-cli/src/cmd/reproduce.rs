//! `reproduce`: the paper's Tables 1 and 2 beside ours.

use crate::{Fail, INTERRUPTED, table};
use delta_dyn::model::DeltaParams;
use delta_dyn::sim::Cancel;
use std::path::Path;

pub fn reproduce(
    out: Option<&Path>,
    json: bool,
    robot: Option<&Path>,
    cancel: &Cancel,
) -> Result<i32, Fail> {
    let params = match robot {
        Some(p) => DeltaParams::from_toml_file(p).map_err(|e| Fail::input(e, &()))?,
        None => DeltaParams::default(),
    };
    // A folder that cannot be made is bad input, found before any run.
    if let Some(d) = out {
        delta_files::create_output_folder(d).map_err(|e| Fail::input(e, &()))?;
    }
    let Some(tables) =
        delta_run::reproduce(&params, out, &super::source(), cancel).map_err(Fail::run)?
    else {
        errln!("interrupted: the runs done so far are in the output folder");
        return Ok(INTERRUPTED);
    };
    if json {
        super::print_json(&tables)?;
        return Ok(0);
    }
    table::print_reproduction(&tables);
    if let Some(d) = out {
        outln!("\nlogs and figures: {}", d.display());
    }
    Ok(0)
}
