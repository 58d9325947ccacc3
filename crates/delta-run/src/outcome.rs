//! How a run ended: its report and the files it wrote, or where it was
//! interrupted; what a learning controller learned.

use delta_dyn::control::NetworkView;
use delta_dyn::sim::Report;
use std::path::PathBuf;

/// What a finished run wrote.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Written {
    /// The log.
    pub mcap: Option<PathBuf>,
    /// The summary.
    pub summary: Option<PathBuf>,
    /// The figures.
    pub plots: Vec<PathBuf>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It ran to its end; its outputs are written.
    Completed {
        /// The result.
        report: Box<Report>,
        /// The files written.
        written: Written,
        /// The learning controller's networks at the start and the end,
        /// if one ran.
        learned: Option<Box<Learned>>,
    },
    /// It was cancelled at `at_s`; the log (if one was asked for) holds a
    /// valid log of the run until then, nothing else was written.
    Interrupted {
        /// Simulation time of the first step not run, s.
        at_s: f64,
        /// The truncated log.
        log: Option<PathBuf>,
    },
}

impl Outcome {
    /// The report of a completed run.
    pub fn report(&self) -> Option<&Report> {
        match self {
            Outcome::Completed { report, .. } => Some(report),
            Outcome::Interrupted { .. } => None,
        }
    }
}

/// What a learning controller learned: every joint's network at the start
/// and at the end of the run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Learned {
    /// Before the first step (after sim 2's switch: as the network joins).
    pub start: [NetworkView; 3],
    /// After the last step.
    pub end: [NetworkView; 3],
}
