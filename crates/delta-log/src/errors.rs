//! The log's errors as one-line messages.

/// An I/O or MCAP error as a one-line message (the operating system's
/// reason included: `mcap`'s own text for an I/O error names none, so a
/// full disk said only "I/O error from writing").
pub fn mcap_err(e: impl Into<McapOrIo>) -> delta_dyn::Error {
    let text = match e.into() {
        McapOrIo::Io(io) => io.to_string(),
        McapOrIo::Mcap(mcap::McapError::Io(io)) => io.to_string(),
        McapOrIo::Mcap(other) => other.to_string(),
        McapOrIo::Json(j) => j.to_string(),
    };
    delta_dyn::Error::Sink(format!("writing the MCAP log: {text}"))
}

/// What [`mcap_err`] takes.
#[derive(Debug)]
pub enum McapOrIo {
    /// An error of the `mcap` crate.
    Mcap(mcap::McapError),
    /// An I/O error.
    Io(std::io::Error),
    /// A message that did not serialize.
    Json(serde_json::Error),
}

impl From<serde_json::Error> for McapOrIo {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(e)
    }
}

impl From<mcap::McapError> for McapOrIo {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e)
    }
}

impl From<std::io::Error> for McapOrIo {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// The error of a sample or message after the log was finished.
pub(crate) fn already_finished() -> delta_dyn::Error {
    delta_dyn::Error::Sink("the MCAP log is already finished".into())
}

/// The error of a log whose writer thread is gone without one of its own.
pub(crate) fn writer_stopped() -> delta_dyn::Error {
    delta_dyn::Error::Sink("the MCAP log writer stopped".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The writer's errors reach the user naming the log as given; a
    /// file's own errors, which name it already, pass unchanged. (What a
    /// full disk gives, checked by hand on a 1 MB tmpfs: `error:
    /// /tmp/small/a.mcap: writing the MCAP log: No space left on device`;
    /// `test_hostile.py` runs a write refused part-way.)
    #[test]
    fn a_logs_errors_name_its_path() {
        let p = std::path::Path::new("runs/a.mcap");
        let e = mcap_err(std::io::Error::other("disk full")).at_output(p);
        assert_eq!(
            e.to_string(),
            "runs/a.mcap: writing the MCAP log: disk full"
        );
        let io = delta_dyn::Error::Io {
            path: "runs/a.mcap".into(),
            source: std::io::Error::other("denied"),
        };
        assert_eq!(io.at_output(p).to_string(), "runs/a.mcap: denied");
    }
}
