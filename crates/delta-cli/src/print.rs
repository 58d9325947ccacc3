//! Printing that cannot panic, and where it goes: a closed stdout or
//! stderr (`delta-cli ... | head`) loses the text, not the run's files
//! (`println!` would panic). Messages and tables go to standard output,
//! or to standard error when standard output carries a file the user
//! asked for (`--out /dev/stdout`).

/// A line of messages or tables (standard output, or standard error when
/// standard output is one of the command's files).
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if crate::print::stdout_is_output() {
            let _ = writeln!(std::io::stderr(), $($t)*);
        } else {
            let _ = writeln!(std::io::stdout(), $($t)*);
        }
    }};
}

/// As [`outln!`], without the line's end.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if crate::print::stdout_is_output() {
            let _ = write!(std::io::stderr(), $($t)*);
        } else {
            let _ = write!(std::io::stdout(), $($t)*);
            let _ = std::io::stdout().flush();
        }
    }};
}

/// A line on standard error.
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

use std::sync::atomic::{AtomicBool, Ordering};

/// Set when an argument names the file standard output writes to.
static STDOUT_IS_OUTPUT: AtomicBool = AtomicBool::new(false);

/// Whether standard output carries one of the command's files.
pub fn stdout_is_output() -> bool {
    STDOUT_IS_OUTPUT.load(Ordering::Relaxed)
}

/// Notes whether one of the command's arguments (`--flag=VALUE` or a
/// value after its flag) names the file standard output writes to: the
/// messages and tables then move to standard error so that they do not
/// corrupt it.
pub fn detect_stdout_output(args: impl Iterator<Item = std::ffi::OsString>) {
    use std::os::unix::ffi::OsStrExt;
    let names = args.into_iter().any(|a| {
        let bytes = a.as_os_str().as_bytes();
        let value = match bytes.iter().position(|&b| b == b'=') {
            Some(i) if bytes.starts_with(b"--") => &bytes[i + 1..],
            _ => bytes,
        };
        !value.is_empty()
            && !value.starts_with(b"-")
            && names_stdout(std::ffi::OsStr::from_bytes(value))
    });
    STDOUT_IS_OUTPUT.store(names, Ordering::Relaxed);
}

/// Whether `path` is the file (pipe, device, regular file) standard output
/// writes to: `/dev/stdout`, `/proc/self/fd/1`, or the file it is
/// redirected to.
fn names_stdout(path: &std::ffi::OsStr) -> bool {
    use std::os::fd::AsFd;
    use std::os::unix::fs::MetadataExt;
    let Ok(target) = std::fs::metadata(path) else {
        return false;
    };
    let Ok(fd) = std::io::stdout().as_fd().try_clone_to_owned() else {
        return false;
    };
    let Ok(out) = std::fs::File::from(fd).metadata() else {
        return false;
    };
    target.dev() == out.dev() && target.ino() == out.ino()
}
