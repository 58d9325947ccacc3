//! Where a write lands, and outputs that must not land on one another.

use crate::atomic::{io_msg, resolve};
use delta_dyn::Error;
use std::path::{Path, PathBuf};

/// Where a write to `path` lands, as an absolute path: symbolic links
/// followed, `.` and `..` resolved where the folders exist. Two outputs
/// with the same landing path would overwrite each other.
pub fn landing_path(path: &Path) -> PathBuf {
    let end = resolve(path).unwrap_or_else(|_| path.to_path_buf());
    if let Ok(p) = std::fs::canonicalize(&end) {
        return p;
    }
    // Not there yet: its folder's canonical path and its name.
    match (end.parent(), end.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            std::fs::canonicalize(dir)
                .map(|d| d.join(name))
                .unwrap_or_else(|_| std::path::absolute(&end).unwrap_or(end.clone()))
        }
        _ => std::path::absolute(&end).unwrap_or(end),
    }
}

/// An error if two of the `outputs` (each the option that names it and
/// its path, if given) land on the same file, naming both options.
pub fn check_distinct_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<(), Error> {
    let given: Vec<(&str, &Path, PathBuf)> = outputs
        .iter()
        .filter_map(|(what, p)| p.map(|p| (*what, p, landing_path(p))))
        .collect();
    for (i, (a, pa, la)) in given.iter().enumerate() {
        for (b, _, lb) in &given[i + 1..] {
            if la == lb {
                return Err(io_msg(
                    pa,
                    std::io::ErrorKind::InvalidInput,
                    format!(
                        "asked for as two different outputs ({a} and {b}), which would overwrite each other"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// As [`check_distinct_outputs`], and an error if one of the `outputs`
/// lands on one of the `inputs` (each the option that names it and its
/// path): a run would overwrite a file it reads, the summary over the run
/// file it came from or a model over its robot file. Both options named.
pub fn check_outputs<S: AsRef<str>, P: AsRef<Path>>(
    outputs: &[(&str, Option<&Path>)],
    inputs: &[(S, P)],
) -> Result<(), Error> {
    check_distinct_outputs(outputs)?;
    let read: Vec<(&str, PathBuf)> = inputs
        .iter()
        .map(|(what, p)| (what.as_ref(), landing_path(p.as_ref())))
        .collect();
    for (what, p) in outputs.iter().filter_map(|(w, p)| p.map(|p| (*w, p))) {
        let lands = landing_path(p);
        if let Some((input, _)) = read.iter().find(|(_, l)| *l == lands) {
            return Err(io_msg(
                p,
                std::io::ErrorKind::InvalidInput,
                format!(
                    "is read by this run ({input}) and would be overwritten as an output ({what}): give the output another name"
                ),
            ));
        }
    }
    Ok(())
}
