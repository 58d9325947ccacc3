//! Sweeps: a grid or a seeded Monte Carlo over uncertainties and gains,
//! expanded into run descriptions, run in parallel through the one run
//! function, one row per run written as soon as it finishes.

use crate::{Outcome, Outputs, controller_for, run_checked};
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, Tuning};
use delta_dyn::sim::{Cancel, Gaussian, Noise, Report, RunSpec, WorkspaceChecks};
use delta_files::AtomicFile;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

/// One swept quantity: values (a grid) or a range sampled uniformly (Monte
/// Carlo). Written `0,2,5` or `LO..HI`; as JSON `{"values": [0, 2, 5]}` or
/// `{"range": [LO, HI]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// These values.
    Values(Vec<f64>),
    /// Uniform in `[lo, hi]`.
    Range(f64, f64),
}

impl std::str::FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not a comma list of numbers (0,2,5) or a range LO..HI");
        if let Some((lo, hi)) = s.split_once("..") {
            let (lo, hi): (f64, f64) = (
                lo.trim().parse().map_err(|_| bad())?,
                hi.trim().parse().map_err(|_| bad())?,
            );
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(bad());
            }
            return Ok(Axis::Range(lo, hi));
        }
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        Axis::values(v).map_err(|_| bad())
    }
}

impl Axis {
    /// A grid axis of `values`: at least one, all finite.
    pub fn values(values: Vec<f64>) -> Result<Self, String> {
        if values.is_empty() || values.iter().any(|x| !x.is_finite()) {
            return Err(format!("{values:?} is not a list of finite numbers"));
        }
        Ok(Axis::Values(values))
    }
}

/// One value per swept quantity, each `None` where it is not swept: the
/// axes of a sweep ([`SweepAxes`]) and the values of one of its runs
/// ([`SweepPoint`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepValues<T> {
    /// Payload, kg (the base's payload step time is kept).
    pub payload_kg: Option<T>,
    /// Friction of the plant, × nominal.
    pub friction_scale: Option<T>,
    /// Every mass of the plant, × nominal (model-based controllers keep the
    /// nominal model).
    pub mass_scale: Option<T>,
    /// Sensor noise on `q`, rad ([`Noise::from_q_std`]; 0 = none).
    pub noise_std_rad: Option<T>,
    /// Learning rate β of the networks, N·m/s.
    pub beta: Option<T>,
    /// `K_P` of every controller with a PD part, N·m/rad.
    pub kp: Option<T>,
    /// `K_D` of every controller with a PD part, N·m·s/rad.
    pub kd: Option<T>,
}

impl<T> Default for SweepValues<T> {
    /// Nothing swept.
    fn default() -> Self {
        Self::from_array([None, None, None, None, None, None, None])
    }
}

/// What a sweep varies.
pub type SweepAxes = SweepValues<Axis>;

/// The drawn (or gridded) values of one run.
pub type SweepPoint = SweepValues<f64>;

impl<T> SweepValues<T> {
    /// The seven quantities in order, with their names.
    fn each(&self) -> [(&'static str, &Option<T>); 7] {
        [
            ("payload_kg", &self.payload_kg),
            ("friction_scale", &self.friction_scale),
            ("mass_scale", &self.mass_scale),
            ("noise_std_rad", &self.noise_std_rad),
            ("beta", &self.beta),
            ("kp", &self.kp),
            ("kd", &self.kd),
        ]
    }

    fn from_array(
        [
            payload_kg,
            friction_scale,
            mass_scale,
            noise_std_rad,
            beta,
            kp,
            kd,
        ]: [Option<T>; 7],
    ) -> Self {
        Self {
            payload_kg,
            friction_scale,
            mass_scale,
            noise_std_rad,
            beta,
            kp,
            kd,
        }
    }
}

/// A sweep: the base scenario, the controllers, the axes. Serializable, so
/// that a cluster's workers get the plan and expand their own runs
/// ([`SweepPlan::run_at`]) instead of every description.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepPlan {
    /// The scenario every run starts from (its seed seeds the Monte Carlo
    /// draws; run `i` of a point gets `seed + point index` for its noise).
    pub base: RunSpec,
    /// The controllers, each run at every point.
    pub controllers: Vec<ControllerKind>,
    /// Their settings ([`controller_for`]).
    pub config: Option<ControllerConfig>,
    /// What varies.
    pub axes: SweepAxes,
    /// Monte Carlo draws per controller (ranges allowed); None: the grid
    /// of all value combinations (ranges not allowed).
    pub monte_carlo: Option<usize>,
}

/// One run of a sweep: its index, controller, point and description.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Index in the sweep, from 0.
    pub run: usize,
    /// The controller.
    pub controller: ControllerKind,
    /// The swept values.
    pub point: SweepPoint,
    /// The run.
    pub spec: RunSpec,
}

/// The largest sweep accepted, in runs: beyond it the expansion alone
/// would not fit in memory on one machine (10⁹ descriptions of ~1.5 kB).
/// A cluster study of 10⁶ runs is well inside it.
pub const MAX_SWEEP_RUNS: usize = 100_000_000;

/// Draws per Monte Carlo point: one per axis, swept or not, so the draws of
/// a point do not depend on which axes are given.
const DRAWS_PER_POINT: u64 = 7;

impl SweepPlan {
    /// The number of points: `monte_carlo`, or the product of the grid's
    /// axis lengths (ranges need a Monte Carlo).
    pub fn points_len(&self) -> Result<usize, Error> {
        if let Some(n) = self.monte_carlo {
            // Zero draws is a slip, not a sweep: refused like any count
            // outside its range.
            if n == 0 {
                return Err(Error::InvalidParam {
                    field: "monte_carlo",
                    value: 0.0,
                    allowed: "1 to 1e8 draws per controller",
                });
            }
            return Ok(n);
        }
        let mut n = 1usize;
        for (name, a) in self.axes.each() {
            match a {
                None => {}
                Some(Axis::Values(v)) => n = n.saturating_mul(v.len()),
                &Some(Axis::Range(lo, hi)) => {
                    return Err(Error::RangeWithoutDraws { axis: name, lo, hi });
                }
            }
        }
        Ok(n)
    }

    /// The number of runs: points × controllers, at most
    /// [`MAX_SWEEP_RUNS`].
    pub fn len(&self) -> Result<usize, Error> {
        let n = self.points_len()?.saturating_mul(self.controllers.len());
        if n > MAX_SWEEP_RUNS {
            return Err(Error::InvalidParam {
                field: "runs (points x controllers)",
                value: n as f64,
                allowed: "at most 1e8 runs",
            });
        }
        Ok(n)
    }

    /// Whether the sweep has no run.
    pub fn is_empty(&self) -> Result<bool, Error> {
        Ok(self.len()? == 0)
    }

    /// Point `pi` (`pi < points_len()`): of a grid, the last axis varying
    /// fastest; of a Monte Carlo, the draws `7 pi … 7 pi + 6` of the stream
    /// seeded by the base's seed, one per axis in order.
    pub fn point(&self, pi: usize) -> SweepPoint {
        let axes = self.axes.each();
        let mut v = [None; 7];
        match self.monte_carlo {
            Some(_) => {
                let mut g = Gaussian::new(self.base.seed);
                g.skip(DRAWS_PER_POINT.wrapping_mul(pi as u64));
                for (slot, (_, a)) in v.iter_mut().zip(axes) {
                    let u = g.uniform();
                    *slot = a.as_ref().map(|a| match a {
                        Axis::Range(lo, hi) => lo + (hi - lo) * u,
                        Axis::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
                    });
                }
            }
            None => {
                let mut rest = pi;
                for (slot, (_, a)) in v.iter_mut().zip(axes).rev() {
                    if let Some(Axis::Values(vals)) = a {
                        *slot = Some(vals[rest % vals.len()]);
                        rest /= vals.len();
                    }
                }
            }
        }
        SweepPoint::from_array(v)
    }

    /// Run `i` of the sweep (controller by controller, point by point),
    /// computed without the runs before it.
    pub fn run_at(&self, i: usize) -> Result<SweepRun, Error> {
        let n = self.points_len()?;
        let (k, pi) = (i / n.max(1), i % n.max(1));
        let &controller = self.controllers.get(k).ok_or(Error::InvalidParam {
            field: "run",
            value: i as f64,
            allowed: "an index below the sweep's number of runs",
        })?;
        let p = self.point(pi);
        let s = self.spec_at(controller, &p, pi);
        Ok(SweepRun {
            run: i,
            controller,
            point: p,
            spec: s,
        })
    }

    /// The description of the run of `controller` at point `p` (number
    /// `pi`, which seeds its noise).
    fn spec_at(&self, controller: ControllerKind, p: &SweepPoint, pi: usize) -> RunSpec {
        let mut s = self.base.clone();
        s.controller = controller_for(controller, &self.base.controller, self.config.as_ref());
        if let Some(kg) = p.payload_kg {
            let (_, at) = s.payload_step();
            s.set_payload_step(kg, at);
        }
        if p.friction_scale.is_some() || p.mass_scale.is_some() {
            s.perturb_plant(p.friction_scale.unwrap_or(1.0), p.mass_scale.unwrap_or(1.0));
        }
        if let Some(q) = p.noise_std_rad {
            // 0 is no noise; a negative value is refused by the run's checks.
            s.noise = (q != 0.0).then(|| Noise::from_q_std(q));
        }
        // Every controller sees the same noise at the same point.
        s.seed = self.base.seed.wrapping_add(pi as u64);
        s.controller.tune(&Tuning {
            kp: p.kp,
            kd: p.kd,
            beta: p.beta,
        });
        s
    }

    /// Checks the smallest and the largest value of every axis (a grid's
    /// values, a range's ends) with every controller against what a run's
    /// description allows ([`RunSpec::check_parameters`]), before any run:
    /// a sweep whose axis holds a bad value is refused as a whole, naming
    /// the axis ([`Error::InAxis`]), and one whose base no run could take,
    /// with the base's error. What each axis sets is allowed on an
    /// interval (a payload ≥ 0, a scale > 0, gains ≥ 0, …), so the two
    /// ends stand for every value between them.
    pub fn check_axes(&self) -> Result<(), Error> {
        // The base first, so that an axis is not blamed for what no run
        // could take anyway (its error is the base's own).
        for &c in &self.controllers {
            self.spec_at(c, &SweepPoint::default(), 0)
                .check_parameters()?;
        }
        for (k, (axis, values)) in self.axes.each().into_iter().enumerate() {
            let (lo, hi) = match values {
                None => continue,
                Some(Axis::Range(lo, hi)) => (*lo, *hi),
                Some(Axis::Values(v)) => v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                        (lo.min(x), hi.max(x))
                    }),
            };
            for value in [lo, hi] {
                let mut v = [None; 7];
                v[k] = Some(value);
                let p = SweepPoint::from_array(v);
                for &c in &self.controllers {
                    self.spec_at(c, &p, 0)
                        .check_parameters()
                        .map_err(|e| Error::InAxis {
                            axis,
                            value,
                            source: Box::new(e),
                        })?;
                }
            }
        }
        Ok(())
    }

    /// Every point, in order.
    pub fn points(&self) -> Result<Vec<SweepPoint>, Error> {
        Ok((0..self.points_len()?).map(|pi| self.point(pi)).collect())
    }

    /// Every run of the sweep, in order, once its axes are checked
    /// ([`check_axes`](Self::check_axes)).
    pub fn expand(&self) -> Result<Vec<SweepRun>, Error> {
        let n = self.len()?;
        self.check_axes()?;
        (0..n).map(|i| self.run_at(i)).collect()
    }

    /// Writes every run to `out` as an [`EmittedRun`] JSON line (what
    /// `delta-cli sweep --emit-specs` writes), complete or not at all;
    /// returns how many. The runs are made one at a time, not held.
    pub fn write_runs(&self, out: &Path) -> Result<usize, Error> {
        let n = self.len()?;
        self.check_axes()?;
        let io = |source| Error::Io {
            path: out.display().to_string(),
            source,
        };
        let mut file = AtomicFile::create(out)?;
        let mut w = std::io::BufWriter::new(file.handle()?);
        for i in 0..n {
            let line = serde_json::to_string(&EmittedRun::from(&self.run_at(i)?))
                .map_err(|e| Error::Sink(e.to_string()).at_output(out))?;
            writeln!(w, "{line}").map_err(io)?;
        }
        w.flush().map_err(io)?;
        drop(w);
        file.commit()?;
        Ok(n)
    }
}

/// A sweep run as a line of `delta-cli sweep --emit-specs`: its index,
/// controller, swept values, seed and the whole run description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmittedRun {
    /// Index in the sweep.
    pub run: usize,
    /// Controller name.
    pub controller: ControllerKind,
    /// The swept values.
    pub point: SweepPoint,
    /// The run.
    pub spec: RunSpec,
}

impl From<&SweepRun> for EmittedRun {
    fn from(r: &SweepRun) -> Self {
        Self {
            run: r.run,
            controller: r.controller,
            point: r.point,
            spec: r.spec.clone(),
        }
    }
}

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

/// One row of a sweep's (or a comparison's) output: the run, its swept
/// values (empty where not swept), its seed, and the report's figures flat,
/// or its error. Flat on purpose: these are the CSV columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Run index.
    pub run: usize,
    /// Controller name.
    pub controller: String,
    /// Payload, kg.
    pub payload_kg: Option<f64>,
    /// Friction scale.
    pub friction_scale: Option<f64>,
    /// Mass scale.
    pub mass_scale: Option<f64>,
    /// Noise on `q`, rad.
    pub noise_std_rad: Option<f64>,
    /// β, N·m/s.
    pub beta: Option<f64>,
    /// `K_P`, N·m/rad.
    pub kp: Option<f64>,
    /// `K_D`, N·m·s/rad.
    pub kd: Option<f64>,
    /// The run's noise seed.
    pub seed: u64,
    /// RMSE of joint 1, rad.
    pub rmse_joint1_rad: Option<f64>,
    /// RMSE of joint 2, rad.
    pub rmse_joint2_rad: Option<f64>,
    /// RMSE of joint 3, rad.
    pub rmse_joint3_rad: Option<f64>,
    /// RMSE along x, m.
    pub rmse_x_m: Option<f64>,
    /// RMSE along y, m.
    pub rmse_y_m: Option<f64>,
    /// RMSE along z, m.
    pub rmse_z_m: Option<f64>,
    /// Takeover, s.
    pub takeover_time_s: Option<f64>,
    /// All guard counters summed.
    pub guard_total: Option<u64>,
    /// Why the run failed.
    pub error: Option<String>,
}

impl Row {
    /// The row of run `run` (controller `controller`, swept values `p`,
    /// noise seed `seed`) with its result.
    pub fn new(
        run: usize,
        controller: &str,
        p: &SweepPoint,
        seed: u64,
        result: Result<&Report, &Error>,
    ) -> Self {
        let mut r = Row {
            run,
            controller: controller.to_string(),
            payload_kg: p.payload_kg,
            friction_scale: p.friction_scale,
            mass_scale: p.mass_scale,
            noise_std_rad: p.noise_std_rad,
            beta: p.beta,
            kp: p.kp,
            kd: p.kd,
            seed,
            rmse_joint1_rad: None,
            rmse_joint2_rad: None,
            rmse_joint3_rad: None,
            rmse_x_m: None,
            rmse_y_m: None,
            rmse_z_m: None,
            takeover_time_s: None,
            guard_total: None,
            error: None,
        };
        match result {
            Ok(rep) => {
                let m = &rep.metrics.rmse;
                [r.rmse_joint1_rad, r.rmse_joint2_rad, r.rmse_joint3_rad] = m.joint_rad.map(Some);
                [r.rmse_x_m, r.rmse_y_m, r.rmse_z_m] = m.position_m.map(Some);
                r.takeover_time_s = rep.takeover_time_s;
                r.guard_total = rep.guard_counts.map(|g| g.total());
            }
            Err(e) => r.error = Some(e.to_string()),
        }
        r
    }

    /// The row of a sweep run.
    pub fn of_run(r: &SweepRun, result: Result<&Report, &Error>) -> Self {
        Self::new(r.run, r.controller.name(), &r.point, r.spec.seed, result)
    }
}

/// The columns of a [`Row`], in order: the CSV header `delta-cli sweep`
/// writes.
pub fn row_fields() -> Vec<String> {
    let row = Row::new(
        0,
        "",
        &SweepPoint::default(),
        0,
        Err(&Error::Sink(String::new())),
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    // A row of plain values serializes into memory without error.
    let _ = w.serialize(&row);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes)
        .lines()
        .next()
        .unwrap_or_default()
        .split(',')
        .map(String::from)
        .collect()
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

/// How a rows file is written: CSV with a header, or one JSON object per
/// line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RowFormat {
    /// CSV with a header row.
    Csv,
    /// JSON lines: one object per row.
    JsonLines,
}

impl RowFormat {
    /// The format a rows file's name asks for: `.json` and `.jsonl` are
    /// JSON lines, `.csv` (or no extension) CSV; any other extension is
    /// refused (a sweep's `rows.txt` or `rows.parquet` would otherwise be
    /// CSV without saying so).
    ///
    /// ```
    /// use delta_run::RowFormat;
    /// use std::path::Path;
    /// assert_eq!(RowFormat::for_path(Path::new("mc.jsonl")).unwrap(), RowFormat::JsonLines);
    /// assert_eq!(RowFormat::for_path(Path::new("rows.csv")).unwrap(), RowFormat::Csv);
    /// assert!(RowFormat::for_path(Path::new("rows.txt")).is_err());
    /// ```
    pub fn for_path(out: &Path) -> Result<Self, Error> {
        match out
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
        {
            None => Ok(RowFormat::Csv),
            Some(e) if e == "csv" => Ok(RowFormat::Csv),
            Some(e) if e == "json" || e == "jsonl" => Ok(RowFormat::JsonLines),
            Some(_) => Err(Error::UnknownName {
                what: "format of the rows file",
                name: out.display().to_string(),
                allowed: ".csv, or .json / .jsonl for JSON lines",
            }),
        }
    }
}

/// Where rows go, each row flushed as it is written.
enum RowWriter {
    Csv(Box<csv::Writer<std::io::BufWriter<std::fs::File>>>),
    Json(std::io::BufWriter<std::fs::File>),
}

impl RowWriter {
    fn new(format: RowFormat, file: std::fs::File) -> Self {
        let w = std::io::BufWriter::new(file);
        match format {
            RowFormat::JsonLines => RowWriter::Json(w),
            RowFormat::Csv => RowWriter::Csv(Box::new(csv::Writer::from_writer(w))),
        }
    }

    fn write(&mut self, row: &Row) -> Result<(), String> {
        match self {
            RowWriter::Csv(w) => w
                .serialize(row)
                .and_then(|_| w.flush().map_err(csv::Error::from))
                .map_err(|e| e.to_string()),
            RowWriter::Json(w) => {
                let line = serde_json::to_string(row).map_err(|e| e.to_string())?;
                writeln!(w, "{line}")
                    .and_then(|_| w.flush())
                    .map_err(|e| e.to_string())
            }
        }
    }
}

/// Writes `rows` to `out` in the format its name asks for
/// ([`RowFormat::for_path`]), complete or not at all.
pub fn write_rows(out: &Path, rows: &[Row]) -> Result<(), Error> {
    let format = RowFormat::for_path(out)?;
    write_rows_to(AtomicFile::create(out)?, out, format, rows)
}

/// As [`write_rows`], in `format`, to a file opened before (to check an
/// output before the runs that fill it).
pub fn write_rows_to(
    mut file: AtomicFile,
    out: &Path,
    format: RowFormat,
    rows: &[Row],
) -> Result<(), Error> {
    let handle = file.handle()?;
    let mut w = RowWriter::new(format, handle);
    for r in rows {
        w.write(r).map_err(|m| Error::Sink(m).at_output(out))?;
    }
    drop(w);
    file.commit()
}

/// Runs `runs` on all cores, writing each row to `out` as it finishes, in
/// the format its name asks for ([`RowFormat::for_path`]). The file
/// appears at `out` when the sweep ends, or is cancelled: then with the
/// rows done. A write error stops the sweep. `progress(done)` is called
/// after each row.
pub fn run_sweep(
    runs: &[SweepRun],
    out: &Path,
    cancel: &Cancel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SweepSummary, Error> {
    let format = RowFormat::for_path(out)?;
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
    let (w, mut summary, err) = state.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = err {
        return Err(e);
    }
    drop(w);
    summary.interrupted = summary.done < runs.len();
    file.commit()?;
    Ok(summary)
}
