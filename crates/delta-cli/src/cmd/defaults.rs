//! `defaults`: the default robot, controller settings and a run
//! description, as TOML to edit.

use crate::Fail;
use delta_dyn::{ControllerConfig, DeltaParams, Preset, RunSpec};
use delta_log::AtomicFile;
use std::path::Path;

pub fn defaults(
    robot: Option<&Path>,
    ctl: Option<&Path>,
    spec_file: Option<&Path>,
    preset: Option<Preset>,
) -> Result<i32, Fail> {
    let input = |e| Fail::input(e, None);
    let spec = preset.map_or_else(RunSpec::default, RunSpec::preset);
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
    let paths: Vec<&Path> = files.iter().filter_map(|f| f.1).collect();
    for (i, a) in paths.iter().enumerate() {
        if paths[i + 1..].contains(a) {
            return Err(Fail::input(
                delta_dyn::Error::Io {
                    path: a.display().to_string(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::InvalidInput,
                        "asked for as two different files",
                    ),
                },
                None,
            ));
        }
    }
    let any_file = !paths.is_empty();
    for (name, path, text) in files {
        match path {
            Some(p) => AtomicFile::write(p, text.as_bytes()).map_err(input)?,
            None if !any_file => println!("# ---- {name} ----\n{text}"),
            None => {}
        }
    }
    Ok(0)
}
