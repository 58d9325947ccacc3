//! The room a command's results may take: the free space of the folder an
//! output goes into, and the memory the system has available for what is
//! kept in memory (a run's arrays, a log read back), each checked against
//! an estimate before the work starts (a full disk found at the end would
//! lose the work; an allocation that fails aborts the process).

use delta_dyn::Error;
use std::path::Path;

/// Bytes free to this user in the file system holding `dir`, where the
/// system says (None elsewhere, or when it cannot be asked).
pub fn free_space(dir: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let s = rustix::fs::statvfs(dir).ok()?;
        Some(s.f_bavail.saturating_mul(s.f_frsize))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
}

/// The memory the system has available for new allocations, bytes
/// (Linux's `MemAvailable`); None where it does not say.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

/// An error naming `out` if `bytes` (an estimate of what will be written
/// to it, `what` says of what) exceed the free space of its folder.
pub fn check_space(out: &Path, bytes: u64, what: &str) -> Result<(), Error> {
    let dir = out.parent().unwrap_or(Path::new("."));
    match free_space(dir) {
        Some(free) if bytes > free => Err(Error::Io {
            path: out.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                format!(
                    "{what} would take about {}, and its folder has {} free",
                    human(bytes),
                    human(free)
                ),
            ),
        }),
        _ => Ok(()),
    }
}

/// A size for people: `1.2 GB`, `800 kB`, `12 B`.
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if b >= scale {
            return format!("{:.1} {unit}", b / scale);
        }
    }
    format!("{bytes} B")
}
