//! Printing that cannot panic, and where it goes: a closed stdout or
//! stderr (`delta-cli ... | head`) loses the text, not the run's files
//! (`println!` would panic). Messages and tables go to standard output,
//! or to standard error when standard output carries a file the user
//! asked for (`--out /dev/stdout`).

/// A line of messages or tables (standard output, or standard error when
/// standard output is one of the command's files).
macro_rules! outln {
    ($($t:tt)*) => {
        crate::print::emit(crate::print::To::Out, format_args!($($t)*), true)
    };
}

/// As [`outln!`], without the line's end.
macro_rules! out {
    ($($t:tt)*) => {
        crate::print::emit(crate::print::To::Out, format_args!($($t)*), false)
    };
}

/// A line on standard error.
macro_rules! errln {
    ($($t:tt)*) => {
        crate::print::emit(crate::print::To::Err, format_args!($($t)*), true)
    };
}

/// Where a line goes.
#[derive(Debug, Clone, Copy)]
pub enum To {
    /// Messages and tables: standard output, or standard error when
    /// standard output carries one of the command's files.
    Out,
    /// Standard error.
    Err,
}

/// Writes `text` (and a line's end when `line`), every control character
/// but the line's end and tab escaped (`\u{1b}`): text from a file (a
/// run's name from a log, a crafted MCAP's topic) reaches the terminal as
/// text, never as a title change or a screen clear. Write errors are
/// dropped (a closed pipe loses the text, not the run's files).
pub fn emit(to: To, text: std::fmt::Arguments<'_>, line: bool) {
    use std::io::Write as _;
    let mut s = terminal_safe(&text.to_string());
    if line {
        s.push('\n');
    }
    match to {
        To::Out if !stdout_is_output() => {
            let mut o = std::io::stdout().lock();
            let _ = o.write_all(s.as_bytes());
            let _ = o.flush();
        }
        _ => {
            let _ = std::io::stderr().write_all(s.as_bytes());
        }
    }
}

/// `text` with its control characters other than `\n` and `\t` escaped.
pub fn terminal_safe(text: &str) -> String {
    if !text
        .chars()
        .any(|c| c.is_control() && c != '\n' && c != '\t')
    {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() && c != '\n' && c != '\t' {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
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
