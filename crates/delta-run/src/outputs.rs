//! The one run function: a validated description run with the outputs a
//! front end asked for (summary JSON, MCAP log, plots) and a cancellation
//! token. Every output is checked and opened before the run starts, and
//! appears at its path only when complete.

pub use crate::outcome::{Learned, Outcome, Written};
use crate::plots::{FIGURES, write_plots};
use delta_dyn::Error;
use delta_dyn::control::Controller;
use delta_dyn::sim::{Cancel, Recorder, Sink, Tee, ValidRun, WorkspaceChecks};
use delta_files::AtomicFile;
pub use delta_log::LogCompression;
use delta_log::{LogOptions, McapSink};
use std::collections::BTreeMap;
use std::path::PathBuf;
/// What to write besides the [`Report`](delta_dyn::sim::Report) a run returns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outputs {
    /// An MCAP log (opens in Foxglove; stores the exact description).
    pub mcap: Option<PathBuf>,
    /// Rate of the log's numeric channels, Hz (None: every control step).
    /// Range: > 0.
    pub log_rate_hz: Option<f64>,
    /// How the log's chunks are compressed. Default none (the fastest;
    /// [`LogCompression`] has the measured sizes and costs).
    pub log_compression: LogCompression,
    /// The report as JSON.
    pub summary: Option<PathBuf>,
    /// A folder for PNG figures (created if missing).
    pub plots: Option<PathBuf>,
    /// Who writes the log (the `source` of its `run` record), e.g.
    /// `delta-cli 0.1.0`.
    pub source: String,
    /// More keys for the log's `run` record (the CLI's command line).
    pub metadata: BTreeMap<String, String>,
    /// The files the run was made from, each with the option that named
    /// it ([`RunOverrides::input_files`](crate::overrides::RunOverrides::input_files)):
    /// no output may land on one.
    pub inputs: Vec<(String, PathBuf)>,
}

impl Outputs {
    /// Checks these outputs before a run, writing nothing: no two land on
    /// one file, none on a file the run reads ([`inputs`](Self::inputs)),
    /// none inside the plots folder under a figure's name ([`FIGURES`]);
    /// no file output is a folder, and the plots folder is not a file.
    /// [`Job::new`] calls it; a front end with several runs calls it for
    /// each before the first starts.
    pub fn check(&self) -> Result<(), Error> {
        let outputs = self;
        // Every output against every other and every input, each figure
        // the plots folder may get included (a summary named like one
        // would be overwritten by it).
        let figures: Vec<PathBuf> = match &outputs.plots {
            Some(d) => FIGURES.iter().map(|f| d.join(f)).collect(),
            None => Vec::new(),
        };
        let mut files = vec![
            ("the log: --out, mcap=", outputs.mcap.as_deref()),
            (
                "the summary: --summary, summary=",
                outputs.summary.as_deref(),
            ),
            (
                "the plots folder: --plots, plots=",
                outputs.plots.as_deref(),
            ),
        ];
        files.extend(figures.iter().map(|f| {
            (
                "a figure of the plots folder: --plots, plots=",
                Some(f.as_path()),
            )
        }));
        delta_files::check_outputs(&files, &outputs.inputs)?;
        for p in [&self.mcap, &self.summary].into_iter().flatten() {
            delta_files::check_file_output(p)?;
        }
        if let Some(d) = &self.plots {
            delta_files::check_folder_output(d)?;
        }
        Ok(())
    }
}

/// Samples kept for figures at most, however long the run: 20 points a
/// pixel of a figure 1000 pixels wide (an 8-s run keeps 1600; a run of
/// days is thinned evenly instead of filling memory).
const PLOT_SAMPLES: usize = 20_000;

/// Samples kept for figures: one every 5 ms of simulated time (the figures
/// are 1000 pixels wide; 8 s give 1600 points).
const PLOT_PERIOD_S: f64 = 0.005;

/// A run with its outputs opened: every path checked, temporary files
/// created, before any simulation.
pub struct Job {
    run: ValidRun,
    mcap: Option<(McapSink, PathBuf)>,
    summary: Option<(AtomicFile, PathBuf)>,
    plots: Option<(Recorder, PathBuf)>,
}

impl std::fmt::Debug for Job {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job")
            .field("run", &self.run)
            .finish_non_exhaustive()
    }
}

impl Job {
    /// The control steps of its run.
    pub fn steps(&self) -> usize {
        self.run.steps()
    }

    /// Checks `outputs` and opens them for `run`: the log rate, that no two
    /// outputs share a path, the folders; creates the plot folder and the
    /// temporary files. Nothing is simulated yet.
    pub fn new(run: ValidRun, outputs: &Outputs) -> Result<Self, Error> {
        if let Some(r) = outputs.log_rate_hz {
            // At least one message per run, at most one per control step.
            let spec = run.spec();
            let ok = r.is_finite() && r * spec.duration_s >= 1.0 && r * spec.dt_s <= 1.0 + 1e-9;
            if !ok {
                return Err(Error::InvalidParam {
                    field: "log_rate_hz",
                    value: r,
                    allowed: "[1 / duration_s, 1 / dt_s] Hz: from one message per run to every control step",
                });
            }
        }
        outputs.check()?;
        let plots = match &outputs.plots {
            Some(dir) => {
                delta_files::create_output_folder(dir)?;
                let every = ((PLOT_PERIOD_S / run.spec().dt_s).round() as usize).max(1);
                Some((Recorder::every(every).at_most(PLOT_SAMPLES), dir.clone()))
            }
            None => None,
        };
        let summary = match &outputs.summary {
            Some(p) => Some((AtomicFile::create(p)?, p.clone())),
            None => None,
        };
        let mcap = match &outputs.mcap {
            Some(p) => {
                let mut meta = delta_log::run_metadata(run.spec(), &outputs.source);
                meta.extend(outputs.metadata.clone());
                let options = LogOptions {
                    log_rate_hz: outputs.log_rate_hz,
                    metadata: meta,
                    compression: outputs.log_compression,
                    ..LogOptions::for_run(&run)
                };
                let sink = McapSink::create(p, options)?;
                Some((sink, p.clone()))
            }
            None => None,
        };
        Ok(Self {
            run,
            mcap,
            summary,
            plots,
        })
    }

    /// The validated run.
    pub fn valid_run(&self) -> &ValidRun {
        &self.run
    }

    /// Runs it, streaming also to `extra` (e.g. a recorder for arrays).
    /// A failed run leaves nothing at any output path; an interrupted one
    /// leaves a valid truncated log and nothing else.
    pub fn run(
        self,
        cancel: &Cancel,
        extra: Option<&mut (dyn Sink + Send)>,
    ) -> Result<Outcome, Error> {
        self.run_controllers(cancel, extra, None)
    }

    /// As [`run`](Self::run) with the caller's own `first` controller (and
    /// `second` after the switch), as [`ValidRun::run_with`].
    pub fn run_with(
        self,
        cancel: &Cancel,
        extra: Option<&mut (dyn Sink + Send)>,
        first: &mut dyn Controller,
        second: Option<&mut dyn Controller>,
    ) -> Result<Outcome, Error> {
        self.run_controllers(cancel, extra, Some((first, second)))
    }

    /// As [`run`](Self::run) with the caller's own controller `own` as
    /// the description's controller: from the switch on, when the
    /// description has one, after what runs before it
    /// ([`ValidRun::before_switch`]).
    pub fn run_own(
        self,
        cancel: &Cancel,
        extra: Option<&mut (dyn Sink + Send)>,
        own: &mut dyn Controller,
    ) -> Result<Outcome, Error> {
        match self.run.before_switch()? {
            Some(mut first) => self.run_with(cancel, extra, first.as_mut(), Some(own)),
            None => self.run_with(cancel, extra, own, None),
        }
    }

    fn run_controllers(
        self,
        cancel: &Cancel,
        extra: Option<&mut (dyn Sink + Send)>,
        controllers: Option<(&mut dyn Controller, Option<&mut dyn Controller>)>,
    ) -> Result<Outcome, Error> {
        match controllers {
            Some((first, second)) => self.run_pair(cancel, extra, first, second),
            None => {
                let (mut first, mut second) = self.run.controllers()?;
                self.run_pair(
                    cancel,
                    extra,
                    first.as_mut(),
                    second.as_mut().map(|c| c.as_mut() as &mut dyn Controller),
                )
            }
        }
    }

    fn run_pair(
        mut self,
        cancel: &Cancel,
        extra: Option<&mut (dyn Sink + Send)>,
        first: &mut dyn Controller,
        mut second: Option<&mut dyn Controller>,
    ) -> Result<Outcome, Error> {
        // The learner is the controller after the switch, if there is one.
        let networks = |f: &dyn Controller, s: Option<&dyn Controller>| match s {
            Some(c) => c.networks(),
            None => f.networks(),
        };
        let start = networks(&*first, second.as_deref());
        let result = {
            let mut sinks: Vec<&mut dyn Sink> = Vec::new();
            if let Some((l, _)) = self.mcap.as_mut() {
                sinks.push(l);
            }
            if let Some((r, _)) = self.plots.as_mut() {
                sinks.push(r);
            }
            if let Some(e) = extra {
                sinks.push(e);
            }
            // A reborrow with a shorter object lifetime, so that `second`
            // is still ours after the run.
            let again = second.as_mut().map(|c| &mut **c as &mut dyn Controller);
            self.run
                .run_with(&mut *first, again, &mut Tee(sinks), cancel)
        };
        let learned = match (start, networks(&*first, second.as_deref())) {
            (Some(start), Some(end)) => Some(Box::new(Learned { start, end })),
            _ => None,
        };
        let report = match result {
            Ok(r) => r,
            Err(Error::Interrupted { time }) => {
                let log = match self.mcap {
                    Some((l, p)) => {
                        l.finish()?;
                        Some(p)
                    }
                    None => None,
                };
                return Ok(Outcome::Interrupted { at_s: time, log });
            }
            // Dropping the log and the summary removes their temporary
            // files: nothing appears at the requested paths.
            Err(e) => return Err(e),
        };
        let mut written = Written::default();
        if let Some((rec, dir)) = &self.plots {
            let title = format!("{} / {}", report.scenario, report.controller);
            written.plots = write_plots(dir, &rec.samples, &title, learned.as_deref())?;
        }
        if let Some((l, p)) = self.mcap {
            l.finish()?;
            written.mcap = Some(p);
        }
        if let Some((mut f, p)) = self.summary {
            let mut bytes = serde_json::to_vec_pretty(&report)
                .map_err(|e| Error::Sink(format!("summary: {e}")))?;
            bytes.push(b'\n');
            f.write_all(&bytes)?;
            f.commit()?;
            written.summary = Some(p);
        }
        Ok(Outcome::Completed {
            report: Box::new(report),
            written,
            learned,
        })
    }
}

/// Validates `spec`'s run, opens `outputs` and runs it: the path of
/// `delta-cli run`, `compare`, `sweep`, `reproduce` and Python's
/// `simulate`.
///
/// ```
/// use delta_dyn::sim::{Cancel, Preset, RunSpec};
/// use delta_run::outputs::{Outputs, run};
///
/// let out = run(RunSpec::preset(Preset::Sim1), &Outputs::default(), &Cancel::new())?;
/// assert!(out.report().unwrap().metrics.rmse.joint_rad[0] < 0.02);
/// # Ok::<(), delta_dyn::Error>(())
/// ```
pub fn run(
    spec: delta_dyn::sim::RunSpec,
    outputs: &Outputs,
    cancel: &Cancel,
) -> Result<Outcome, Error> {
    run_checked(spec, outputs, cancel, &WorkspaceChecks::new())
}

/// As [`run`], validated through `checks`: the runs of a batch (a sweep,
/// a comparison) that share `checks` walk their common trajectory once.
pub fn run_checked(
    spec: delta_dyn::sim::RunSpec,
    outputs: &Outputs,
    cancel: &Cancel,
    checks: &WorkspaceChecks,
) -> Result<Outcome, Error> {
    Job::new(checks.validate(spec)?, outputs)?.run(cancel, None)
}
