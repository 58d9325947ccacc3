//! One writer per output: an advisory lock (`flock`) on the output's
//! record file, held for as long as the output is written, so that a
//! second sweep onto the same rows file is refused with a message naming
//! the first instead of mixing its rows in. The Python package's sweeps
//! take the same lock on the same file (`fcntl.flock`), so the two front
//! ends also exclude each other.

use crate::atomic::io_msg;
use delta_dyn::Error;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The record file beside a sweep's rows file `out`: `OUT.sweep.json`,
/// which says which program, process and version write or wrote it.
pub fn record_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".sweep.json");
    PathBuf::from(s)
}

/// A held lock on an output's record file; released when dropped.
#[derive(Debug)]
pub struct OutputLock {
    file: std::fs::File,
    path: PathBuf,
}

impl OutputLock {
    /// Takes the lock on `out`'s record file ([`record_path`]), made if
    /// there is none (never through a symbolic link), without waiting: a
    /// lock held by another process is an error naming `out` and, from
    /// its record, that process.
    pub fn take(out: &Path) -> Result<Self, Error> {
        let path = record_path(out);
        let mut o = std::fs::OpenOptions::new();
        o.read(true).write(true).create(true).truncate(false);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC);
        }
        let mut file = o.open(&path).map_err(|e| {
            io_msg(
                out,
                e.kind(),
                format!("{e} (opening its sweep record {})", path.display()),
            )
        })?;
        if !file.metadata().is_ok_and(|m| m.is_file()) {
            return Err(io_msg(
                out,
                std::io::ErrorKind::InvalidInput,
                format!("its sweep record {} is not a regular file", path.display()),
            ));
        }
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(io_msg(
                    out,
                    std::io::ErrorKind::WouldBlock,
                    format!(
                        "is being written by another sweep{}: wait for it to end, or give another output",
                        writer_of(&text)
                    ),
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(io_msg(
                    out,
                    e.kind(),
                    format!("{e} (locking its sweep record {})", path.display()),
                ));
            }
        }
        Ok(Self { file, path })
    }

    /// Replaces the record's contents with `text` (flushed to disk).
    pub fn write_record(&mut self, out: &Path, text: &str) -> Result<(), Error> {
        let r = self
            .file
            .set_len(0)
            .and_then(|_| self.file.seek(std::io::SeekFrom::Start(0)))
            .and_then(|_| self.file.write_all(text.as_bytes()))
            .and_then(|_| self.file.sync_all());
        r.map_err(|e| {
            io_msg(
                out,
                e.kind(),
                format!("{e} (writing its sweep record {})", self.path.display()),
            )
        })
    }
}

/// " (process 123, delta-cli sweep 0.1.0)" from a record's JSON text, or
/// nothing when it names no writer (the other has not written it yet). The
/// record is whatever is in the file: its names are shown escaped and cut
/// to 40 characters, so that the message stays one short line.
pub fn writer_of(text: &str) -> String {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(text) else {
        return String::new();
    };
    let shown = |s: &str| -> String {
        let e: String = s.escape_debug().collect();
        match e.char_indices().nth(40) {
            Some((i, _)) => format!("{}...", &e[..i]),
            None => e,
        }
    };
    let w = &v["writer"];
    match (w["pid"].as_u64(), w["program"].as_str()) {
        (Some(pid), Some(program)) => {
            let version = v["version"].as_str().unwrap_or("?");
            format!(" (process {pid}, {} {})", shown(program), shown(version))
        }
        (Some(pid), None) => format!(" (process {pid})"),
        _ => String::new(),
    }
}

/// The record a program writes: `program` (`"delta-cli sweep"`), this
/// process, the version, and `extra` fields (a JSON object's members).
pub fn record_text(program: &str, version: &str, extra: serde_json::Value) -> String {
    let mut v = serde_json::json!({
        "writer": { "program": program, "pid": std::process::id() },
        "version": version,
    });
    if let (Some(m), Some(e)) = (v.as_object_mut(), extra.as_object()) {
        for (k, x) in e {
            m.insert(k.clone(), x.clone());
        }
    }
    v.to_string()
}
