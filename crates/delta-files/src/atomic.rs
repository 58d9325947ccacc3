//! Files that appear at their requested path only when complete: written
//! under a temporary name in the same folder, then renamed — for regular
//! files. What is not a regular file keeps what it is: a symbolic link
//! stays a link (its target is written, atomically), a FIFO, a device or a
//! socket is written in place (never replaced by a file), a folder is an
//! error. A replaced regular file keeps its permissions (and owner, where
//! the process may set it).

use delta_dyn::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file being written: at a temporary path beside its final one (a
/// regular file), or in place (a FIFO, a device).
#[derive(Debug)]
pub struct AtomicFile {
    target: Target,
    /// The path the user gave (for messages).
    path: PathBuf,
    done: bool,
}

#[derive(Debug)]
enum Target {
    /// Written at `tmp`, renamed over `dest` (the path, or a symbolic
    /// link's final target) on commit.
    Atomic { tmp: PathBuf, dest: PathBuf },
    /// Written in place: not a regular file (closed on commit, so that a
    /// FIFO's reader sees its end).
    Direct {
        file: Option<std::fs::File>,
        dest: PathBuf,
    },
    /// For a writer that seeks, on a target that cannot (a FIFO, a
    /// device): written at `tmp` in the system's temporary folder, copied
    /// into `out` on commit.
    Staged {
        tmp: PathBuf,
        out: Option<std::fs::File>,
    },
}

fn io(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source,
    }
}

fn committed() -> std::io::Error {
    std::io::Error::other("already committed")
}

pub(crate) fn io_msg(path: &Path, kind: std::io::ErrorKind, message: String) -> Error {
    io(path, std::io::Error::new(kind, message))
}

/// An error of the temporary file `tmp` that stands for `path`, named by
/// `path` as the user gave it (a name they never typed would not say which
/// output failed), the temporary file in the message.
fn io_tmp(path: &Path, tmp: &Path, e: std::io::Error) -> Error {
    io_msg(
        path,
        e.kind(),
        format!("{e} (writing its temporary file {})", tmp.display()),
    )
}

/// Staged files made by this process so far (their names).
static STAGED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Symbolic links followed at most (the kernel's own limit is 40).
const MAX_LINKS: usize = 40;

/// The path a write to `path` lands on: `path` itself, or the end of its
/// chain of symbolic links (which need not exist yet).
pub(crate) fn resolve(path: &Path) -> Result<PathBuf, Error> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p).map_err(|e| io(path, e))?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io_msg(
        path,
        std::io::ErrorKind::InvalidInput,
        format!("more than {MAX_LINKS} symbolic links to follow"),
    ))
}

impl AtomicFile {
    /// Opens `path` for writing: a regular file (or none yet) is written
    /// at `.STEM.partial-PID.EXT` beside it (the extension kept last, so
    /// that tools choosing a format by it still can) and renamed over it on
    /// [`commit`](Self::commit); a symbolic link's target is written so; a
    /// FIFO or a device is opened in place (a FIFO waits for its reader, as
    /// a shell redirection does). The folder must exist; a folder at
    /// `path` is an error.
    pub fn create(path: &Path) -> Result<Self, Error> {
        Self::open(path, false)
    }

    /// As [`create`](Self::create), for writers that seek (MCAP): a FIFO
    /// or a device is written at a temporary file first and copied into it
    /// on [`commit`](Self::commit).
    pub fn create_seekable(path: &Path) -> Result<Self, Error> {
        Self::open(path, true)
    }

    // Long on purpose: what an output is (a regular file, a link to one,

    // a FIFO or device, a folder, nothing yet) decides how it is opened, in

    // one match that a reader checks case by case.
    fn open(path: &Path, seekable: bool) -> Result<Self, Error> {
        // What the path is, links followed by the kernel (which also
        // follows /proc's links such as /dev/stdout → pipe:[…]).
        let existing = match std::fs::metadata(path) {
            Ok(m) => Some(m),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(io(path, e)),
        };
        // A regular file is replaced where it really is (a link stays a
        // link); a new one is created at the end of a dangling link.
        let dest = match &existing {
            Some(m) if m.is_file() => std::fs::canonicalize(path).map_err(|e| io(path, e))?,
            Some(_) => path.to_path_buf(),
            None => resolve(path)?,
        };
        match &existing {
            Some(m) if m.is_dir() => {
                return Err(io_msg(
                    path,
                    std::io::ErrorKind::IsADirectory,
                    "is a folder; give a file name".into(),
                ));
            }
            Some(m) if !m.is_file() => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&dest)
                    .map_err(|e| io(path, e))?;
                let target = if seekable {
                    let tmp = std::env::temp_dir().join(format!(
                        "delta-log-{}-{}.partial",
                        std::process::id(),
                        STAGED.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
                    ));
                    std::fs::File::create(&tmp).map_err(|e| io_tmp(path, &tmp, e))?;
                    Target::Staged {
                        tmp,
                        out: Some(file),
                    }
                } else {
                    Target::Direct {
                        file: Some(file),
                        dest,
                    }
                };
                return Ok(Self {
                    target,
                    path: path.to_path_buf(),
                    done: false,
                });
            }
            _ => {}
        }
        let dir = dest
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(io_msg(
                path,
                std::io::ErrorKind::NotFound,
                format!("folder {} does not exist", dir.display()),
            ));
        }
        let stem = dest
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let ext = dest
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let tmp = dir.join(format!(".{stem}.partial-{}{ext}", std::process::id()));
        std::fs::File::create(&tmp).map_err(|e| io_tmp(path, &tmp, e))?;
        let f = Self {
            target: Target::Atomic {
                tmp: tmp.clone(),
                dest,
            },
            path: path.to_path_buf(),
            done: false,
        };
        if let Some(m) = existing {
            // The replaced file's permissions and owner carry over.
            std::fs::set_permissions(&tmp, m.permissions()).map_err(|e| io_tmp(path, &tmp, e))?;
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                // Only a privileged process may give a file away; the
                // others keep their own (as any editor does).
                let _ = std::os::unix::fs::chown(&tmp, Some(m.uid()), Some(m.gid()));
            }
        }
        Ok(f)
    }

    /// The path writers open themselves (the temporary file, or the
    /// target itself when it is written in place).
    pub fn tmp_path(&self) -> &Path {
        match &self.target {
            Target::Atomic { tmp, .. } | Target::Staged { tmp, .. } => tmp,
            Target::Direct { dest, .. } => dest,
        }
    }

    /// A write handle on what is written. Its error names the path the
    /// user gave, as every error of this file does.
    pub fn handle(&self) -> Result<std::fs::File, Error> {
        match &self.target {
            Target::Atomic { tmp, .. } | Target::Staged { tmp, .. } => std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(tmp)
                .map_err(|e| io_tmp(&self.path, tmp, e)),
            Target::Direct { file, .. } => match file {
                Some(f) => f.try_clone().map_err(|e| io(&self.path, e)),
                None => Err(io(&self.path, committed())),
            },
        }
    }

    /// Writes `bytes` (replacing what the temporary file held).
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), Error> {
        match &mut self.target {
            Target::Atomic { tmp, .. } | Target::Staged { tmp, .. } => {
                std::fs::write(&*tmp, bytes).map_err(|e| io_tmp(&self.path, tmp, e))
            }
            Target::Direct { file, .. } => match file {
                Some(f) => f.write_all(bytes).map_err(|e| io(&self.path, e)),
                None => Err(io(&self.path, committed())),
            },
        }
    }

    /// Writes `bytes` and commits in one go.
    pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Error> {
        let mut f = Self::create(path)?;
        f.write_all(bytes)?;
        f.commit()
    }

    /// Puts the file in place: the temporary file renamed over the
    /// target (a file written in place is flushed).
    pub fn commit(&mut self) -> Result<(), Error> {
        match &mut self.target {
            Target::Atomic { tmp, dest } => {
                std::fs::rename(&*tmp, &*dest).map_err(|e| io(&self.path, e))?
            }
            Target::Direct { file, .. } => {
                if let Some(mut f) = file.take() {
                    f.flush().map_err(|e| io(&self.path, e))?;
                }
            }
            Target::Staged { tmp, out } => {
                let copied = match out.take() {
                    Some(mut out) => std::fs::File::open(&*tmp)
                        .and_then(|mut f| std::io::copy(&mut f, &mut out))
                        .and_then(|_| out.flush()),
                    None => Err(committed()),
                };
                let _ = std::fs::remove_file(&*tmp);
                copied.map_err(|e| io(&self.path, e))?;
            }
        }
        self.done = true;
        Ok(())
    }

    /// Removes the temporary file (nothing is removed of a target written
    /// in place).
    pub fn discard(mut self) {
        self.remove_tmp();
        self.done = true;
    }

    fn remove_tmp(&self) {
        if let Target::Atomic { tmp, .. } | Target::Staged { tmp, .. } = &self.target {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.done {
            self.remove_tmp();
        }
    }
}
