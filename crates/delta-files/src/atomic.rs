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
}

#[derive(Debug)]
enum Target {
    /// Written through `file` at `tmp`, renamed over `dest` (the path, or
    /// a symbolic link's final target) on commit; `tmp` is removed when
    /// dropped uncommitted.
    Atomic {
        file: std::fs::File,
        tmp: tempfile::TempPath,
        dest: PathBuf,
    },
    /// Written in place: not a regular file (closed on commit, so that a
    /// FIFO's reader sees its end).
    Direct {
        file: Option<std::fs::File>,
        dest: PathBuf,
    },
    /// For a writer that seeks, on a target that cannot (a FIFO, a
    /// device): written to a file without a name (nothing can be planted
    /// at it or open it), copied into `out` on commit.
    Staged {
        file: std::fs::File,
        out: Option<std::fs::File>,
    },
    /// Committed: nothing more to write.
    Done,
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

/// The temporary files of this process not yet renamed or removed, for
/// [`remove_partial_files`].
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes every temporary file of this process's outputs still being
/// written: for a process about to exit without unwinding (a second
/// Ctrl-C), which would otherwise leave them behind. The outputs' own
/// paths are untouched.
pub fn remove_partial_files() {
    for p in live().drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

/// Symbolic links followed at most (the kernel's own limit is 40).
const MAX_LINKS: usize = 40;

/// The longest file name most file systems take (Linux's `NAME_MAX`).
const NAME_MAX: usize = 255;

/// Random characters in a temporary name: 62¹² names, so that no one can
/// plant a link at the name before it is made (it is made exclusively
/// anyway, `O_CREAT | O_EXCL`, which never follows a link).
const RANDOM_CHARS: usize = 12;

/// A temporary name's parts for `dest`: `.STEM.partial-` and `.EXT`
/// around the random characters (the extension kept last, so that tools
/// choosing a format by it still can), the stem shortened so that the
/// whole name fits in [`NAME_MAX`] bytes whatever the output's own
/// length.
fn tmp_name_parts(dest: &Path) -> (String, String) {
    let stem = dest
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = dest
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .filter(|e| e.len() <= 16)
        .unwrap_or_default();
    let fixed = ".".len() + ".partial-".len() + RANDOM_CHARS + ext.len();
    let mut keep = stem.len().min(NAME_MAX - fixed);
    while !stem.is_char_boundary(keep) {
        keep -= 1;
    }
    (format!(".{}.partial-", &stem[..keep]), ext)
}

/// Creates `dest`'s temporary file in `dir`: exclusively, under an
/// unpredictable name, with the mode a new file gets (`0o666` less the
/// umask).
fn create_tmp(dir: &Path, dest: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let (prefix, suffix) = tmp_name_parts(dest);
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(&suffix).rand_bytes(RANDOM_CHARS);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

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
    /// at a temporary file beside it, `.STEM.partial-RANDOM.EXT`, created
    /// exclusively (a link planted there is never followed), and renamed
    /// over it on [`commit`](Self::commit); a symbolic link's target is
    /// written so; a FIFO or a device is opened in place (a FIFO waits for
    /// its reader, as a shell redirection does). The folder must exist; a
    /// folder at `path` is an error.
    pub fn create(path: &Path) -> Result<Self, Error> {
        Self::open(path, false)
    }

    /// As [`create`](Self::create), for writers that seek (MCAP): a FIFO
    /// or a device is written to a file without a name first (in the
    /// system's temporary folder, where nothing can open or replace it)
    /// and copied into it on [`commit`](Self::commit).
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
                    let staged = tempfile::tempfile().map_err(|e| {
                        io_msg(
                            path,
                            e.kind(),
                            format!("{e} (staging it in {})", std::env::temp_dir().display()),
                        )
                    })?;
                    Target::Staged {
                        file: staged,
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
        let (file, tmp) = create_tmp(dir, &dest)
            .map_err(|e| {
                io_msg(
                    path,
                    e.kind(),
                    format!("{e} (creating its temporary file in {})", dir.display()),
                )
            })?
            .into_parts();
        if let Some(m) = existing {
            // The replaced file's permissions and owner carry over.
            file.set_permissions(m.permissions())
                .map_err(|e| io_tmp(path, &tmp, e))?;
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                // Only a privileged process may give a file away; the
                // others keep their own (as any editor does).
                let _ = std::os::unix::fs::fchown(&file, Some(m.uid()), Some(m.gid()));
            }
        }
        live().push(tmp.to_path_buf());
        Ok(Self {
            target: Target::Atomic { file, tmp, dest },
            path: path.to_path_buf(),
        })
    }

    /// The path of what is written, for writers that open it themselves
    /// (the temporary file, or the target itself when it is written in
    /// place); `None` for a staged file, which has no name.
    pub fn tmp_path(&self) -> Option<&Path> {
        match &self.target {
            Target::Atomic { tmp, .. } => Some(tmp),
            Target::Direct { dest, .. } => Some(dest),
            Target::Staged { .. } | Target::Done => None,
        }
    }

    /// A write handle on what is written (the file's own, shared: writes
    /// through any handle go to the one file). Its error names the path
    /// the user gave, as every error of this file does.
    pub fn handle(&self) -> Result<std::fs::File, Error> {
        match &self.target {
            Target::Atomic { file, tmp, .. } => {
                file.try_clone().map_err(|e| io_tmp(&self.path, tmp, e))
            }
            Target::Staged { file, .. } => file.try_clone().map_err(|e| io(&self.path, e)),
            Target::Direct { file, .. } => match file {
                Some(f) => f.try_clone().map_err(|e| io(&self.path, e)),
                None => Err(io(&self.path, committed())),
            },
            Target::Done => Err(io(&self.path, committed())),
        }
    }

    /// Writes `bytes` (replacing what the temporary file held).
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), Error> {
        fn replace(mut f: &std::fs::File, bytes: &[u8]) -> std::io::Result<()> {
            use std::io::Seek;
            f.set_len(0)?;
            f.seek(std::io::SeekFrom::Start(0))?;
            f.write_all(bytes)
        }
        match &mut self.target {
            Target::Atomic { file, tmp, .. } => {
                replace(file, bytes).map_err(|e| io_tmp(&self.path, tmp, e))
            }
            Target::Staged { file, .. } => replace(file, bytes).map_err(|e| io(&self.path, e)),
            Target::Direct { file, .. } => match file {
                Some(f) => f.write_all(bytes).map_err(|e| io(&self.path, e)),
                None => Err(io(&self.path, committed())),
            },
            Target::Done => Err(io(&self.path, committed())),
        }
    }

    /// Writes `bytes` and commits in one go.
    pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Error> {
        let mut f = Self::create(path)?;
        f.write_all(bytes)?;
        f.commit()
    }

    /// Puts the file in place: the temporary file flushed and renamed over
    /// the target (a file written in place is flushed). A write that fails
    /// here (a full disk) leaves the target as it was.
    pub fn commit(&mut self) -> Result<(), Error> {
        match std::mem::replace(&mut self.target, Target::Done) {
            Target::Atomic {
                mut file,
                tmp,
                dest,
            } => {
                // A failure drops `tmp`, which removes the temporary file.
                // Flushed, not synced to disk: an `fsync` of a 10 MB log
                // takes 16-26 ms here, two to three times a run; the rename
                // is atomic whatever happens to the process.
                forget_live(&tmp);
                file.flush().map_err(|e| io_tmp(&self.path, &tmp, e))?;
                let shown = tmp.to_path_buf();
                tmp.persist(&dest)
                    .map_err(|e| io_tmp(&self.path, &shown, e.error))?;
            }
            Target::Direct { file, .. } => {
                if let Some(mut f) = file {
                    f.flush().map_err(|e| io(&self.path, e))?;
                }
            }
            Target::Staged { mut file, out } => {
                use std::io::Seek;
                let copied = match out {
                    Some(mut out) => file
                        .seek(std::io::SeekFrom::Start(0))
                        .and_then(|_| std::io::copy(&mut file, &mut out))
                        .and_then(|_| out.flush()),
                    None => Err(committed()),
                };
                copied.map_err(|e| io(&self.path, e))?;
            }
            Target::Done => return Err(io(&self.path, committed())),
        }
        Ok(())
    }

    /// Removes the temporary file (nothing is removed of a target written
    /// in place).
    pub fn discard(self) {
        // Dropping the temporary path removes it; a staged file has no
        // name and goes with its last handle.
        drop(self);
    }
}

/// `tmp` is no longer this process's to remove.
fn forget_live(tmp: &Path) {
    live().retain(|p| p != tmp);
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Target::Atomic { tmp, .. } = &self.target {
            // Its `TempPath` removes the file itself.
            forget_live(tmp);
        }
    }
}
