//! Files that appear at their requested path only when complete: written
//! under a temporary name in the same folder, then renamed.

use delta_dyn::Error;
use std::path::{Path, PathBuf};

/// A file being written at a temporary path beside its final one.
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    path: PathBuf,
    done: bool,
}

fn io(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source,
    }
}

impl AtomicFile {
    /// Creates `.STEM.partial-PID.EXT` beside `path` (the extension kept
    /// last, so that tools choosing a format by it still can); the folder
    /// must exist.
    pub fn create(path: &Path) -> Result<Self, Error> {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(io(
                path,
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("folder {} does not exist", dir.display()),
                ),
            ));
        }
        let stem = path
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let ext = path
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let tmp = dir.join(format!(".{stem}.partial-{}{ext}", std::process::id()));
        std::fs::File::create(&tmp).map_err(|e| io(&tmp, e))?;
        Ok(Self {
            tmp,
            path: path.to_path_buf(),
            done: false,
        })
    }

    /// The temporary file's path (for writers that open it themselves).
    pub fn tmp_path(&self) -> &Path {
        &self.tmp
    }

    /// A write handle on the temporary file.
    pub fn handle(&self) -> std::io::Result<std::fs::File> {
        std::fs::OpenOptions::new()
            .write(true)
            .truncate(true)
            .open(&self.tmp)
    }

    /// Writes `bytes` to the temporary file (replacing what it held).
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), Error> {
        std::fs::write(&self.tmp, bytes).map_err(|e| io(&self.tmp, e))
    }

    /// Writes `bytes` and commits in one go.
    pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Error> {
        let mut f = Self::create(path)?;
        f.write_all(bytes)?;
        f.commit()
    }

    /// Renames the temporary file over the requested path.
    pub fn commit(&mut self) -> Result<(), Error> {
        std::fs::rename(&self.tmp, &self.path).map_err(|e| io(&self.path, e))?;
        self.done = true;
        Ok(())
    }

    /// Removes the temporary file.
    pub fn discard(mut self) {
        let _ = std::fs::remove_file(&self.tmp);
        self.done = true;
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
