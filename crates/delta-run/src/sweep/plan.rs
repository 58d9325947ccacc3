//! A sweep's plan: the base scenario, the controllers and the axes, and
//! its expansion into runs (a grid's every combination, or a Monte Carlo's
//! seeded draws), each a run description.

use crate::options::{self, Applying, RunOption, Value};
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind};
use delta_dyn::sim::{Cancel, Gaussian, RunSpec};
use delta_files::AtomicFile;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::io::Write;
use std::path::Path;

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

/// One value per sweep axis ([`options::axes`], in their order), each
/// `None` where it is not swept: the axes of a sweep ([`SweepAxes`]) and
/// the values of one of its runs ([`SweepPoint`]). Written as a map from
/// each axis' column (`payload_kg`, …) to its value or null.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepValues<T> {
    values: Vec<Option<T>>,
}

impl<T> Default for SweepValues<T> {
    /// Nothing swept.
    fn default() -> Self {
        Self {
            values: options::axes().iter().map(|_| None).collect(),
        }
    }
}

/// What a sweep varies.
pub type SweepAxes = SweepValues<Axis>;

/// The drawn (or gridded) values of one run.
pub type SweepPoint = SweepValues<f64>;

impl<T> SweepValues<T> {
    /// The value of the axis whose column is `column`.
    pub fn get(&self, column: &str) -> Option<&T> {
        let i = options::axes()
            .iter()
            .position(|o| o.axis.is_some_and(|a| a.column == column))?;
        self.values.get(i)?.as_ref()
    }

    /// Sets the axis whose column is `column`; an error naming the column
    /// for one that is no axis'.
    pub fn set(&mut self, column: &str, value: T) -> Result<(), Error> {
        let i = options::axes()
            .iter()
            .position(|o| o.axis.is_some_and(|a| a.column == column))
            .ok_or_else(|| Error::UnknownName {
                what: "sweep axis",
                name: column.to_string(),
                allowed: "payload_kg, friction_scale, mass_scale, noise_std_rad, beta, kp, kd",
            })?;
        self.values[i] = Some(value);
        Ok(())
    }

    /// [`set`](Self::set), consuming and returning the values.
    pub fn with(mut self, column: &str, value: T) -> Result<Self, Error> {
        self.set(column, value)?;
        Ok(self)
    }

    /// Every axis' option with its value, in the axes' order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static RunOption, Option<&T>)> {
        options::axes()
            .into_iter()
            .zip(self.values.iter().map(Option::as_ref))
    }
}

impl<T: Serialize> Serialize for SweepValues<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.values.len()))?;
        for (o, v) in self.iter() {
            if let Some(a) = o.axis {
                m.serialize_entry(a.column, &v)?;
            }
        }
        m.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for SweepValues<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Columns<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for Columns<T> {
            type Value = SweepValues<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map from sweep axes' columns to values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = SweepValues::default();
                while let Some(key) = map.next_key::<String>()? {
                    let value: Option<T> = map.next_value()?;
                    let i = options::axes()
                        .iter()
                        .position(|o| o.axis.is_some_and(|a| a.column == key))
                        .ok_or_else(|| {
                            serde::de::Error::custom(format!("unknown sweep axis `{key}`"))
                        })?;
                    out.values[i] = value;
                }
                Ok(out)
            }
        }
        d.deserialize_map(Columns(std::marker::PhantomData))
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
    /// Their settings ([`controller_for`](crate::overrides::controller_for)).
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

/// Draws per Monte Carlo point from the base seed's stream: one for each
/// of the axes of slots 0 to 6, swept or not, so that the draws of a point
/// do not depend on which axes are given. An axis of a later slot draws
/// from a stream of its own, so that adding one changes no earlier
/// sweep's draws.
const DRAWS_PER_POINT: u64 = 7;

/// The uniform draw of the axis in `slot` at point `pi` of a Monte Carlo
/// seeded with `seed`, for a slot past the base stream's
/// ([`DRAWS_PER_POINT`]).
fn own_draw(seed: u64, slot: usize, pi: usize) -> f64 {
    let mut g = Gaussian::new(seed ^ (slot as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    g.skip(pi as u64);
    g.uniform()
}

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
        for (o, a) in self.axes.iter() {
            match a {
                None => {}
                Some(Axis::Values(v)) => n = n.saturating_mul(v.len()),
                Some(&Axis::Range(lo, hi)) => {
                    let axis = o.axis.map_or(o.name, |a| a.column);
                    return Err(Error::RangeWithoutDraws { axis, lo, hi });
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
        let axes: Vec<(usize, Option<&Axis>)> = self
            .axes
            .iter()
            .map(|(o, a)| (o.axis.map_or(0, |x| x.slot), a))
            .collect();
        let mut p = SweepPoint::default();
        match self.monte_carlo {
            Some(_) => {
                let mut g = Gaussian::new(self.base.seed);
                g.skip(DRAWS_PER_POINT.wrapping_mul(pi as u64));
                for (k, &(slot, a)) in axes.iter().enumerate() {
                    let u = if (slot as u64) < DRAWS_PER_POINT {
                        g.uniform()
                    } else {
                        own_draw(self.base.seed, slot, pi)
                    };
                    p.values[k] = a.map(|a| match a {
                        Axis::Range(lo, hi) => lo + (hi - lo) * u,
                        Axis::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
                    });
                }
            }
            None => {
                let mut rest = pi;
                for (k, &(_, a)) in axes.iter().enumerate().rev() {
                    if let Some(Axis::Values(vals)) = a {
                        p.values[k] = Some(vals[rest % vals.len()]);
                        rest /= vals.len();
                    }
                }
            }
        }
        p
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
        let point = self.point(pi);
        let spec = self.spec_at(controller, &point, pi)?;
        Ok(SweepRun {
            run: i,
            controller,
            point,
            spec,
        })
    }

    /// The description of the run of `controller` at point `p` (number
    /// `pi`, which seeds its noise): the base with the controller (its
    /// settings as the controller option takes them) and each swept value
    /// applied as its option applies it.
    fn spec_at(
        &self,
        controller: ControllerKind,
        p: &SweepPoint,
        pi: usize,
    ) -> Result<RunSpec, Error> {
        let mut a = Applying {
            spec: self.base.clone(),
            config: self.config,
            ..Applying::default()
        };
        a.controller(controller);
        for (o, v) in p.iter() {
            if let Some(&v) = v {
                (o.apply)(&mut a, &Value::Number(v))?;
            }
        }
        // Every controller sees the same noise at the same point.
        a.spec.seed = self.base.seed.wrapping_add(pi as u64);
        Ok(a.spec)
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
            self.spec_at(c, &SweepPoint::default(), 0)?
                .check_parameters()?;
        }
        for (k, (o, values)) in self.axes.iter().enumerate() {
            let (lo, hi) = match values {
                None => continue,
                Some(Axis::Range(lo, hi)) => (*lo, *hi),
                Some(Axis::Values(v)) => v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                        (lo.min(x), hi.max(x))
                    }),
            };
            let axis = o.axis.map_or(o.name, |a| a.column);
            for value in [lo, hi] {
                let mut p = SweepPoint::default();
                p.values[k] = Some(value);
                for &c in &self.controllers {
                    self.spec_at(c, &p, 0)?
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

    /// Checks what [`write_runs`](Self::write_runs) would write to `out`
    /// before it starts: the plan's size and axes, and the bytes it would
    /// take (its first and last lines' sizes times the runs) against the
    /// free space of `out`'s folder; returns the number of runs.
    pub fn check_emit(&self, out: &Path) -> Result<usize, Error> {
        let n = self.len()?;
        self.check_axes()?;
        if n == 0 {
            return Ok(0);
        }
        let line =
            |i| -> Result<u64, Error> { Ok(emitted_line(&self.run_at(i)?, out)?.len() as u64 + 1) };
        let per_run = line(0)?.max(line(n - 1)?);
        // Lines differ a little with their numbers' digits: a margin.
        let bytes = per_run.saturating_mul(n as u64).saturating_mul(21) / 20;
        delta_files::check_space(out, bytes, &format!("{n} run descriptions"))?;
        Ok(n)
    }

    /// Writes every run to `out` as an [`EmittedRun`] JSON line (what
    /// `delta-cli sweep --emit-specs` writes), complete or not at all;
    /// returns how many, or None when `cancel` stopped it (nothing is then
    /// left at `out`). The runs are made one at a time, not held. Call
    /// [`check_emit`](Self::check_emit) first: what fails here is the
    /// writing.
    pub fn write_runs(&self, out: &Path, cancel: &Cancel) -> Result<Option<usize>, Error> {
        let n = self.len()?;
        self.check_axes()?;
        let io = |source| Error::Io {
            path: out.display().to_string(),
            source,
        };
        let mut file = AtomicFile::create(out)?;
        let mut w = std::io::BufWriter::new(file.handle()?);
        for i in 0..n {
            if cancel.is_cancelled() {
                drop(w);
                file.discard();
                return Ok(None);
            }
            writeln!(w, "{}", emitted_line(&self.run_at(i)?, out)?).map_err(io)?;
        }
        w.flush().map_err(io)?;
        drop(w);
        file.commit()?;
        Ok(Some(n))
    }
}

/// The JSON line of run `r` in an `--emit-specs` file.
fn emitted_line(r: &SweepRun, out: &Path) -> Result<String, Error> {
    serde_json::to_string(&EmittedRun::from(r))
        .map_err(|e| Error::Sink(e.to_string()).at_output(out))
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
            point: r.point.clone(),
            spec: r.spec.clone(),
        }
    }
}
