//! `export`: the robot as a MuJoCo model (`Delta::to_mjcf`).

use crate::Fail;
use delta_dyn::Error;
use delta_dyn::model::{Delta, DeltaParams};
use delta_files::AtomicFile;
use std::path::Path;

pub fn export(mjcf: &Path, robot: Option<&Path>, payload_kg: f64) -> Result<i32, Fail> {
    let input = |e: Error| Fail::input(e, &[("payload_kg", "--payload")]);
    let params = robot
        .map(DeltaParams::from_toml_file)
        .transpose()
        .map_err(input)?
        .unwrap_or_default();
    let xml = Delta::new(params)
        .and_then(|d| d.to_mjcf(payload_kg))
        .map_err(input)?;
    let mut f = AtomicFile::create(mjcf).map_err(input)?;
    f.write_all(xml.as_bytes()).map_err(input)?;
    f.commit().map_err(input)?;
    Ok(0)
}
