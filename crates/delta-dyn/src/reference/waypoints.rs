//! A trajectory through waypoints `(t, x, y, z)` read from CSV, interpolated
//! by a clamped cubic spline per axis (C², at rest at both ends).

use crate::error::Error;
use crate::reference::trajectory::{Pose, Trajectory};
use nalgebra::Vector3;

/// A clamped cubic spline through the waypoints: position, velocity and
/// acceleration are continuous inside `[t_0, t_n]` and the velocity is zero
/// at both ends. Before `t_0` and after `t_n` the point holds still (the
/// acceleration jumps there from the spline's end value to zero).
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    t: Vec<f64>,
    y: [Vec<f64>; 3],
    /// Second derivatives at the knots, per axis.
    m: [Vec<f64>; 3],
}

/// Second derivatives of the clamped spline (end slopes 0) through `y` at
/// knots `t`, by the Thomas algorithm.
fn clamped_second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Tridiagonal system a_i M_{i-1} + b_i M_i + c_i M_{i+1} = d_i.
    let mut a = vec![0.0; n];
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = 6.0 * slope[0];
    for i in 1..n - 1 {
        a[i] = h[i - 1];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i];
        d[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    a[n - 1] = h[n - 2];
    b[n - 1] = 2.0 * h[n - 2];
    d[n - 1] = -6.0 * slope[n - 2];
    for i in 1..n {
        let w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        d[i] -= w * d[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = d[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (d[i] - c[i] * m[i + 1]) / b[i];
    }
    m
}

/// Most waypoints a trajectory may have: two and a half minutes at 1 kHz
/// (a spline needs far fewer). What the program writes it must read back,
/// and a description carries its points: a run file takes at most 406
/// bytes a point (four floats of 24 characters, a line each), so this many
/// stay under the 64 MiB a run file may be
/// ([`MAX_INPUT_BYTES`](crate::input::MAX_INPUT_BYTES)).
pub const MAX_WAYPOINTS: usize = 150_000;

/// Checks waypoints `(t, x, y, z)`: at least two and at most
/// [`MAX_WAYPOINTS`], finite, with strictly increasing non-negative times.
/// Errors give the 1-based point number as the line.
pub fn check_points(points: &[[f64; 4]]) -> Result<(), Error> {
    let bad = |line: usize, message: String| Error::Csv {
        path: "<points>".into(),
        line: line as u64,
        message,
    };
    if points.len() < 2 {
        return Err(bad(
            0,
            format!("need at least 2 waypoints, got {}", points.len()),
        ));
    }
    if points.len() > MAX_WAYPOINTS {
        return Err(bad(
            MAX_WAYPOINTS + 1,
            format!(
                "{} waypoints, more than the {MAX_WAYPOINTS} a trajectory may have (its run file would be too large to read back)",
                points.len()
            ),
        ));
    }
    for (k, p) in points.iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(bad(k + 1, "every value must be a finite number".into()));
        }
        if p[0] < 0.0 {
            return Err(bad(k + 1, format!("time {} s is negative", p[0])));
        }
        if k > 0 && p[0] <= points[k - 1][0] {
            return Err(bad(
                k + 1,
                format!(
                    "time {} s does not increase (previous {} s)",
                    p[0],
                    points[k - 1][0]
                ),
            ));
        }
    }
    Ok(())
}

impl Waypoints {
    /// A spline through `points` `(t, x, y, z)` (s, m): at least two, with
    /// strictly increasing, non-negative, finite times.
    pub fn new(points: &[[f64; 4]]) -> Result<Self, Error> {
        check_points(points)?;
        Ok(Self::through(points))
    }

    /// The spline through points that passed [`check_points`].
    fn through(points: &[[f64; 4]]) -> Self {
        let t: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let y = [1, 2, 3].map(|a| points.iter().map(|p| p[a]).collect::<Vec<f64>>());
        let m = [0, 1, 2].map(|a| clamped_second_derivatives(&t, &y[a]));
        Self { t, y, m }
    }

    /// Reads `t,x,y,z` rows (s, m) from a CSV file; a first row none of
    /// whose fields is a number is a header (one with any number is a
    /// point, so that a typo cannot make a point vanish). Errors name the
    /// file and line.
    pub fn from_csv(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        Ok(Self::through(&Self::read_csv_points(path)?))
    }

    /// As [`from_csv`](Self::from_csv), from the file's text.
    pub fn from_csv_str(text: &str) -> Result<Self, Error> {
        Ok(Self::through(&Self::csv_points(text)?))
    }

    /// The checked points of a waypoint CSV file (for a description that
    /// carries them, see [`TrajectorySpec::Waypoints`](crate::reference::spec::TrajectorySpec)).
    pub fn read_csv_points(path: impl AsRef<std::path::Path>) -> Result<Vec<[f64; 4]>, Error> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = crate::input::read_input(path)?;
        Self::csv_points(&text).map_err(|e| match e {
            Error::Csv { line, message, .. } => Error::Csv {
                path: name,
                line,
                message,
            },
            other => other,
        })
    }

    /// The checked points of a waypoint CSV text.
    pub fn csv_points(text: &str) -> Result<Vec<[f64; 4]>, Error> {
        let bad = |line: u64, message: String| Error::Csv {
            path: "<string>".into(),
            line,
            message,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut points = Vec::new();
        let mut lines = Vec::new();
        for (k, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| bad(k as u64 + 1, e.to_string()))?;
            let line = rec.position().map_or(k as u64 + 1, |p| p.line());
            let parsed: Result<Vec<f64>, _> = rec.iter().map(str::parse::<f64>).collect();
            match parsed {
                Ok(v) if v.len() == 4 => {
                    points.push([v[0], v[1], v[2], v[3]]);
                    lines.push(line);
                }
                // A header: no field a number (a typo in a point's row
                // leaves its other fields numbers, and is an error).
                Err(_) if k == 0 && rec.iter().all(|f| f.parse::<f64>().is_err()) => continue,
                Ok(v) => {
                    return Err(bad(
                        line,
                        format!("expected 4 values t,x,y,z, got {}", v.len()),
                    ));
                }
                Err(e) => {
                    return Err(bad(
                        line,
                        format!(
                            "not a number ({e}): {:?} (only a first row with no number in it is a header)",
                            rec.iter().collect::<Vec<_>>()
                        ),
                    ));
                }
            }
        }
        // Map errors about the k-th point to its line in the file.
        check_points(&points).map_err(|e| match e {
            Error::Csv { line, message, .. } => {
                let l = if line == 0 {
                    0
                } else {
                    lines.get(line as usize - 1).copied().unwrap_or(line)
                };
                bad(l, message)
            }
            other => other,
        })?;
        Ok(points)
    }

    /// Time of the last waypoint, s.
    pub fn end_time(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
}

impl Trajectory for Waypoints {
    fn name(&self) -> &str {
        "waypoints"
    }
    fn pose(&self, t: f64) -> Pose {
        let n = self.t.len();
        let at = |k: usize| Vector3::new(self.y[0][k], self.y[1][k], self.y[2][k]);
        if t <= self.t[0] {
            return Pose {
                x: at(0),
                xd: Vector3::zeros(),
                xdd: Vector3::zeros(),
            };
        }
        if t >= self.t[n - 1] {
            return Pose {
                x: at(n - 1),
                xd: Vector3::zeros(),
                xdd: Vector3::zeros(),
            };
        }
        // The interval holding t (binary search on the knots).
        let i = self.t.partition_point(|&tk| tk <= t) - 1;
        let (t0, t1) = (self.t[i], self.t[i + 1]);
        let h = t1 - t0;
        let (u, w) = (t1 - t, t - t0);
        let axis = |a: usize| {
            let (y0, y1, m0, m1) = (
                self.y[a][i],
                self.y[a][i + 1],
                self.m[a][i],
                self.m[a][i + 1],
            );
            let (c0, c1) = (y0 / h - m0 * h / 6.0, y1 / h - m1 * h / 6.0);
            (
                m0 * u * u * u / (6.0 * h) + m1 * w * w * w / (6.0 * h) + c0 * u + c1 * w,
                -m0 * u * u / (2.0 * h) + m1 * w * w / (2.0 * h) - c0 + c1,
                m0 * u / h + m1 * w / h,
            )
        };
        let (x, y, z) = (axis(0), axis(1), axis(2));
        Pose {
            x: Vector3::new(x.0, y.0, z.0),
            xd: Vector3::new(x.1, y.1, z.1),
            xdd: Vector3::new(x.2, y.2, z.2),
        }
    }
}
