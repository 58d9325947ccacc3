//! `defaults`: the default robot, controller settings and a run
//! description, as TOML to edit.

use crate::fail::Fail;
use clap::Args;
use delta_dyn::control::ControllerConfig;
use delta_dyn::model::DeltaParams;
use delta_dyn::sim::{Preset, RunSpec};
use delta_files::AtomicFile;
use std::path::PathBuf;

/// `defaults`' arguments.
#[derive(Args, Debug)]
pub struct DefaultsArgs {
    /// Write the robot TOML here
    #[arg(long, value_name = "FILE")]
    robot_file: Option<PathBuf>,
    /// Write the controller settings TOML here
    #[arg(long, value_name = "FILE")]
    controller_file: Option<PathBuf>,
    /// Write a run description (TOML, for `run --spec`) here
    #[arg(long, value_name = "FILE")]
    spec_file: Option<PathBuf>,
    /// The run description of this preset instead of the default one
    #[arg(long, value_parser = crate::options::preset())]
    preset: Option<Preset>,
}

pub fn defaults(a: DefaultsArgs) -> Result<i32, Fail> {
    let input = Fail::bad;
    let (robot, ctl, spec_file) = (
        a.robot_file.as_deref(),
        a.controller_file.as_deref(),
        a.spec_file.as_deref(),
    );
    let spec = a.preset.map_or_else(RunSpec::default, RunSpec::preset);
    let files = [
        (
            "robot.toml",
            robot,
            format!(
                "# Delta robot parameters (SI units); see delta-dyn's DeltaParams.\n{}",
                DeltaParams::default().to_toml()
            ),
        ),
        (
            "controller.toml",
            ctl,
            format!(
                "# Every controller's settings; see delta-dyn's ControllerConfig and it2fnn's Config.\n{}",
                ControllerConfig::default().to_toml()
            ),
        ),
        (
            "run.toml",
            spec_file,
            format!(
                "# A run description for `delta-cli run --spec`; see delta-dyn's RunSpec.\n{}",
                spec.to_toml().map_err(input)?
            ),
        ),
    ];
    delta_files::check_distinct_outputs(&[
        ("--robot-file", files[0].1),
        ("--controller-file", files[1].1),
        ("--spec-file", files[2].1),
    ])
    .map_err(input)?;
    let any_file = files.iter().any(|f| f.1.is_some());
    // Every file opened before any is written: one that cannot be is an
    // error before the others change.
    let mut open = Vec::new();
    for (name, path, text) in &files {
        match path {
            Some(p) => open.push((AtomicFile::create(p).map_err(input)?, text)),
            None if !any_file => outln!("# ---- {name} ----\n{text}"),
            None => {}
        }
    }
    // Opened, they are the user's to write: a failure now (a full disk)
    // is the system's, exit 1.
    for (mut f, text) in open {
        f.write_all(text.as_bytes()).map_err(Fail::run)?;
        f.commit().map_err(Fail::run)?;
    }
    Ok(0)
}
