//! A sweep's rows: one per run, flat (the CSV columns), written as CSV
//! with a header or as JSON lines.

use crate::sweep::plan::{SweepPoint, SweepRun};
use delta_dyn::Error;
use delta_dyn::sim::Report;
use delta_files::AtomicFile;
use serde::{Deserialize, Serialize};

use std::io::Write;
use std::path::Path;

/// One row of a sweep's (or a comparison's) output: the run, its swept
/// values (empty where not swept), its seed, and the report's figures flat,
/// or its error. Flat on purpose: these are the CSV columns, the swept
/// values one column per sweep axis ([`crate::options::SweepAxis::column`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run index.
    pub run: usize,
    /// Controller name.
    pub controller: String,
    /// The swept values.
    pub point: SweepPoint,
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

/// The figures of a row, after its run, controller, swept values and seed.
const FIGURES: [&str; 8] = [
    "rmse_joint1_rad",
    "rmse_joint2_rad",
    "rmse_joint3_rad",
    "rmse_x_m",
    "rmse_y_m",
    "rmse_z_m",
    "takeover_time_s",
    "guard_total",
];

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
            point: p.clone(),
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

    /// The figures in the order of [`FIGURES`].
    fn figures(&self) -> [Option<f64>; 7] {
        [
            self.rmse_joint1_rad,
            self.rmse_joint2_rad,
            self.rmse_joint3_rad,
            self.rmse_x_m,
            self.rmse_y_m,
            self.rmse_z_m,
            self.takeover_time_s,
        ]
    }
}

impl Serialize for Row {
    /// As a struct of the columns (which the CSV writer takes as its
    /// header), the point's one per axis.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let axes: Vec<_> = self.point.iter().collect();
        let mut st = s.serialize_struct("Row", 4 + axes.len() + FIGURES.len())?;
        st.serialize_field("run", &self.run)?;
        st.serialize_field("controller", &self.controller)?;
        for (o, v) in axes {
            if let Some(a) = o.axis {
                st.serialize_field(a.column, &v)?;
            }
        }
        st.serialize_field("seed", &self.seed)?;
        for (name, v) in FIGURES.iter().zip(self.figures()) {
            st.serialize_field(name, &v)?;
        }
        st.serialize_field("guard_total", &self.guard_total)?;
        st.serialize_field("error", &self.error)?;
        st.end()
    }
}

impl<'de> Deserialize<'de> for Row {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let mut m: std::collections::BTreeMap<String, serde_json::Value> =
            std::collections::BTreeMap::deserialize(d)?;
        let mut take = |k: &str| m.remove(k).unwrap_or(serde_json::Value::Null);
        let num = |v: serde_json::Value| v.as_f64();
        let mut r = Row {
            run: take("run")
                .as_u64()
                .ok_or_else(|| D::Error::custom("`run` is not a count"))? as usize,
            controller: take("controller").as_str().unwrap_or_default().to_string(),
            point: SweepPoint::default(),
            seed: take("seed").as_u64().unwrap_or_default(),
            rmse_joint1_rad: num(take("rmse_joint1_rad")),
            rmse_joint2_rad: num(take("rmse_joint2_rad")),
            rmse_joint3_rad: num(take("rmse_joint3_rad")),
            rmse_x_m: num(take("rmse_x_m")),
            rmse_y_m: num(take("rmse_y_m")),
            rmse_z_m: num(take("rmse_z_m")),
            takeover_time_s: num(take("takeover_time_s")),
            guard_total: take("guard_total").as_u64(),
            error: take("error").as_str().map(str::to_string),
        };
        for (k, v) in m {
            if let Some(v) = v.as_f64() {
                r.point.set(&k, v).map_err(D::Error::custom)?;
            } else if !v.is_null() {
                return Err(D::Error::custom(format!("column `{k}` is not a number")));
            } else if crate::options::by_axis_column(&k).is_none() {
                return Err(D::Error::custom(format!("unknown column `{k}`")));
            }
        }
        Ok(r)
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
    /// use delta_run::sweep::RowFormat;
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
pub(crate) enum RowWriter {
    Csv(Box<csv::Writer<std::io::BufWriter<std::fs::File>>>),
    Json(std::io::BufWriter<std::fs::File>),
}

impl RowWriter {
    pub(crate) fn new(format: RowFormat, file: std::fs::File) -> Self {
        let w = std::io::BufWriter::new(file);
        match format {
            RowFormat::JsonLines => RowWriter::Json(w),
            RowFormat::Csv => RowWriter::Csv(Box::new(csv::Writer::from_writer(w))),
        }
    }

    pub(crate) fn write(&mut self, row: &Row) -> Result<(), String> {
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
