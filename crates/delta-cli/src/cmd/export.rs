//! `export`: the robot as a MuJoCo model (`Delta::to_mjcf`).

use crate::fail::{Fail, Given};
use clap::Args;
use delta_dyn::Error;
use delta_dyn::model::{Delta, DeltaParams};
use delta_files::AtomicFile;
use std::path::PathBuf;

/// `export`'s arguments.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Write the MJCF model here
    #[arg(long, value_name = "FILE")]
    mjcf: PathBuf,
    /// Robot parameters (TOML, see `delta-cli defaults`)
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
    /// Payload on the platform (kg or g), a body of that mass
    #[arg(long, value_parser = delta_run::units::mass, allow_hyphen_values = true, default_value = "0kg")]
    payload: f64,
}

pub fn export(a: ExportArgs) -> Result<i32, Fail> {
    let given = Given {
        options: None,
        own: &[("payload_kg", "--payload")],
    };
    let input = |e: Error| Fail::input(e, &given);
    let robot: Vec<_> = a.robot.iter().map(|p| ("--robot", p.as_path())).collect();
    delta_files::check_outputs(&[("--mjcf", Some(&a.mjcf))], &robot).map_err(input)?;
    let params = a
        .robot
        .as_ref()
        .map(DeltaParams::from_toml_file)
        .transpose()
        .map_err(input)?
        .unwrap_or_default();
    let xml = Delta::new(params)
        .and_then(|d| d.to_mjcf(a.payload))
        .map_err(input)?;
    let mut f = AtomicFile::create(&a.mjcf).map_err(input)?;
    // A failure to write what opened (a full disk) is the system's: exit 1.
    f.write_all(xml.as_bytes()).map_err(Fail::run)?;
    f.commit().map_err(Fail::run)?;
    Ok(0)
}
