//! Output folders: made with their parents, a file in their way named.

use delta_dyn::Error;
use std::path::Path;

/// Creates an output folder (the plots', a reproduction's)
/// with its parents if it does not exist: the one place outputs' folders
/// are made. A caller that tells bad input from a failed run calls it
/// before the run. A file at `d`, or at one of its parents, is an error
/// that names it (the system's own "File exists" and "Not a directory"
/// would not say which).
pub fn create_output_folder(d: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(d).map_err(|source| folder_error(d, source))
}

/// An error if `d` cannot be an output folder: it, or a parent of it, is
/// a file. Nothing is made (see [`create_output_folder`]).
pub fn check_folder_output(d: &Path) -> Result<(), Error> {
    match d.ancestors().find(|a| std::fs::metadata(a).is_ok()) {
        Some(a) if !std::fs::metadata(a).is_ok_and(|m| m.is_dir()) => Err(folder_error(
            d,
            std::io::Error::from(std::io::ErrorKind::NotADirectory),
        )),
        _ => Ok(()),
    }
}

/// An error if the file output `p` would fail when opened: it is a
/// folder. (A missing folder is found by the open, which makes nothing
/// until the run.)
pub fn check_file_output(p: &Path) -> Result<(), Error> {
    if std::fs::metadata(p).is_ok_and(|m| m.is_dir()) {
        return Err(Error::Io {
            path: p.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a folder; give a file name",
            ),
        });
    }
    Ok(())
}

/// The error of output folder `d`, naming the file in its way (the
/// system's own "File exists" and "Not a directory" would not say which).
fn folder_error(d: &Path, source: std::io::Error) -> Error {
    let file = d
        .ancestors()
        .find(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir()));
    let source = match file {
        Some(f) if f == d => std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            "is a file, not a folder: give a folder's name (made if it does not exist)",
        ),
        Some(f) => std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{} is a file, not a folder", f.display()),
        ),
        None => source,
    };
    Error::Io {
        path: d.display().to_string(),
        source,
    }
}
