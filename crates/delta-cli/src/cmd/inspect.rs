//! `inspect`: what an MCAP log holds, and its metrics recomputed.

use crate::{Fail, table};
use std::path::Path;

pub fn inspect(file: &Path, json: bool) -> Result<i32, Fail> {
    let out = delta_log::inspect(file).map_err(|e| Fail::input(e, &()))?;
    if json {
        super::print_json(&out)?;
    } else {
        table::print_inspection(&file.display().to_string(), &out);
    }
    Ok(0)
}
