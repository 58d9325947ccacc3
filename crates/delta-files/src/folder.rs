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
    std::fs::create_dir_all(d).map_err(|source| {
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
    })
}
