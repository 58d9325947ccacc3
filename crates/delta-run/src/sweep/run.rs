//! Running a sweep's runs in parallel through the one run function, each
//! row written as soon as its run finishes.

use crate::outputs::{Outcome, Outputs, run_checked};
use crate::sweep::plan::{SweepPlan, SweepRun};
use crate::sweep::rows::{Row, RowFormat, RowWriter};
use delta_dyn::Error;
use delta_dyn::sim::{Cancel, WorkspaceChecks};
use delta_files::lock::record_text;
use delta_files::{AtomicFile, OutputLock};
use rayon::prelude::*;
use std::path::Path;
use std::sync::Mutex;

/// The row of one sweep run, run through the one run function (its MCAP
/// log into `mcap_dir` as `run-000042.mcap` when given), validated through
/// `checks`, which the sweep's runs share (one workspace walk for them
/// all).
pub fn sweep_row(
    r: &SweepRun,
    mcap_dir: Option<&Path>,
    cancel: &Cancel,
    checks: &WorkspaceChecks,
) -> Option<Row> {
    let outputs = Outputs {
        mcap: mcap_dir.map(|d| d.join(format!("run-{:06}.mcap", r.run))),
        source: "sweep".into(),
        ..Outputs::default()
    };
    match run_checked(r.spec.clone(), &outputs, cancel, checks) {
        Ok(Outcome::Completed { report, .. }) => Some(Row::of_run(r, Ok(&report))),
        Ok(Outcome::Interrupted { .. }) => None,
        Err(e) => Some(Row::of_run(r, Err(&e))),
    }
}

/// How a sweep ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepSummary {
    /// Rows written.
    pub done: usize,
    /// Of which runs that failed.
    pub failed: usize,
    /// Whether it was cancelled before every run was done (the file then
    /// holds the rows done, complete).
    pub interrupted: bool,
}

/// A sweep's rows file, taken for writing: its format known from its name
/// and its record file ([`delta_files::lock::record_path`]) locked, so that
/// no other sweep (of this program or of the Python package) writes the
/// same rows file meanwhile. Opened before the runs, so that an output in
/// use is refused before any run starts.
#[derive(Debug)]
pub struct SweepOut {
    path: std::path::PathBuf,
    format: RowFormat,
    lock: OutputLock,
}

impl SweepOut {
    /// Checks `out`'s format and takes its lock (an error names `out`, and
    /// the other sweep when one holds it).
    pub fn open(out: &Path) -> Result<Self, Error> {
        let format = RowFormat::for_path(out)?;
        let lock = OutputLock::take(out)?;
        Ok(Self {
            path: out.to_path_buf(),
            format,
            lock,
        })
    }

    fn record(&mut self, state: serde_json::Value) -> Result<(), Error> {
        let text = record_text("delta-cli sweep", env!("CARGO_PKG_VERSION"), state);
        self.lock.write_record(&self.path, &text)
    }
}

/// Runs `runs` into `out` ([`run_sweep_to`]), taking it first
/// ([`SweepOut::open`]).
pub fn run_sweep(
    runs: &[SweepRun],
    out: &Path,
    cancel: &Cancel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SweepSummary, Error> {
    run_sweep_to(runs, &mut SweepOut::open(out)?, cancel, progress)
}

/// Runs `runs` on all cores into `sweep_out`, as [`run_plan_to`] does, for
/// runs already made.
pub fn run_sweep_to(
    runs: &[SweepRun],
    sweep_out: &mut SweepOut,
    cancel: &Cancel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SweepSummary, Error> {
    let chunk = |r: std::ops::Range<usize>| Ok(runs[r].to_vec());
    run_runs(runs.len(), &chunk, sweep_out, cancel, progress)
}

/// Runs `plan`'s runs on all cores, writing each row to `sweep_out` as it
/// finishes, in the format its name asks for ([`RowFormat::for_path`]);
/// the runs are made [`CHUNK`] at a time as the sweep goes: a Monte Carlo
/// of millions of runs holds a few thousand descriptions, not all of them,
/// and Ctrl-C stops it at once, whatever its size. The file appears at its
/// path when the sweep ends, or is cancelled: then with the rows done. A
/// write error stops the sweep. `progress(done)` is called after each row.
/// The record beside the file says which program and version wrote the
/// rows, how many runs the sweep has and how many it did.
pub fn run_plan_to(
    plan: &SweepPlan,
    sweep_out: &mut SweepOut,
    cancel: &Cancel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SweepSummary, Error> {
    let n = plan.len()?;
    plan.check_axes()?;
    let chunk = |r: std::ops::Range<usize>| r.map(|i| plan.run_at(i)).collect();
    run_runs(n, &chunk, sweep_out, cancel, progress)
}

/// Runs made at a time by [`run_plan_to`]: enough to keep every core busy
/// between chunks (a few seconds of runs), few enough to hold (about
/// 0.8 kB each).
pub const CHUNK: usize = 4096;

/// The runs of a sweep.
type Chunk<'a> = dyn Fn(std::ops::Range<usize>) -> Result<Vec<SweepRun>, Error> + Sync + 'a;

/// Runs the `n` runs that `chunk` makes ([`CHUNK`] at a time) on all
/// cores, writing each row to `sweep_out` as it finishes, in the format its
/// name asks for ([`RowFormat::for_path`]). The file appears at its path
/// when the sweep ends, or is cancelled: then with the rows done. A write
/// error stops the sweep. `progress(done)` is called after each row. The
/// record beside the file says which program and version wrote the rows,
/// how many runs the sweep has and how many it did.
// Long on purpose: the rows' writer shared by the runs, and the record
// before and after, in one place.
fn run_runs(
    n: usize,
    chunk: &Chunk<'_>,
    sweep_out: &mut SweepOut,
    cancel: &Cancel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SweepSummary, Error> {
    let (out, format) = (sweep_out.path.clone(), sweep_out.format);
    let out = out.as_path();
    sweep_out.record(serde_json::json!({ "runs": n, "state": "running" }))?;
    let mut file = AtomicFile::create(out)?;
    let handle = file.handle()?;
    let state = Mutex::new((
        RowWriter::new(format, handle),
        SweepSummary::default(),
        None,
    ));
    // A write error stops the runs not started yet.
    let stop = Cancel::new();
    let checks = WorkspaceChecks::new();
    let mut start = 0;
    while start < n && !cancel.is_cancelled() && !stop.is_cancelled() {
        let end = (start + CHUNK).min(n);
        let runs = chunk(start..end)?;
        start = end;
        runs.par_iter().for_each(|r| {
            if cancel.is_cancelled() || stop.is_cancelled() {
                return;
            }
            let Some(row) = sweep_row(r, None, cancel, &checks) else {
                return;
            };
            let mut st = state.lock().unwrap_or_else(|p| p.into_inner());
            let (w, summary, err) = &mut *st;
            if err.is_some() {
                return;
            }
            match w.write(&row) {
                Ok(()) => {
                    summary.done += 1;
                    summary.failed += usize::from(row.error.is_some());
                    progress(summary.done);
                }
                Err(message) => {
                    *err = Some(Error::Sink(message).at_output(out));
                    stop.cancel();
                }
            }
        });
    }
    let (w, mut summary, err) = state.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = err {
        return Err(e);
    }
    drop(w);
    summary.interrupted = summary.done < n;
    file.commit()?;
    sweep_out.record(serde_json::json!({
        "runs": n,
        "state": if summary.interrupted { "interrupted" } else { "complete" },
        "done": summary.done,
        "failed": summary.failed,
    }))?;
    Ok(summary)
}
