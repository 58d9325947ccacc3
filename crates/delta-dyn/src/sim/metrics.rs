//! Tracking metrics: RMSE and maximum error per joint and per axis over a
//! time window, and the learning takeover time.

use crate::sim::sink::Sample;
use serde::{Deserialize, Serialize};

/// Root-mean-square tracking errors: per joint (rad) and per axis (m). The
/// row of the paper's Tables 1 and 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rmse {
    /// RMSE of `q_d − q` per joint, rad.
    #[serde(rename = "rmse_joint_rad")]
    pub joint_rad: [f64; 3],
    /// RMSE of `X_d − X` per axis (x, y, z), m.
    #[serde(rename = "rmse_position_m")]
    pub position_m: [f64; 3],
}

/// Errors over a time window. Serialized flat: `from_s`, `to_s`,
/// `samples`, `rmse_joint_rad`, `rmse_position_m`,
/// `max_abs_error_joint_rad`, `max_abs_error_position_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Window start, s.
    pub from_s: f64,
    /// Window end, s.
    pub to_s: f64,
    /// Samples in the window.
    pub samples: usize,
    /// RMSE per joint and axis.
    #[serde(flatten)]
    pub rmse: Rmse,
    /// Largest `|q_d − q|` per joint, rad.
    pub max_abs_error_joint_rad: [f64; 3],
    /// Largest `|X_d − X|` per axis, m.
    pub max_abs_error_position_m: [f64; 3],
}

/// Accumulates [`Metrics`] over the samples with `from ≤ t < to`.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    from: f64,
    to: f64,
    n: usize,
    se_q: [f64; 3],
    se_x: [f64; 3],
    max_q: [f64; 3],
    max_x: [f64; 3],
}

impl MetricsAccumulator {
    /// An empty window `[from, to)`, s.
    pub fn new(from: f64, to: f64) -> Self {
        Self {
            from,
            to,
            n: 0,
            se_q: [0.0; 3],
            se_x: [0.0; 3],
            max_q: [0.0; 3],
            max_x: [0.0; 3],
        }
    }

    /// Adds one sample (ignored outside the window).
    pub fn add(&mut self, s: &Sample) {
        if !(s.t >= self.from && s.t < self.to) {
            return;
        }
        self.n += 1;
        for i in 0..3 {
            let eq = s.q_ref[i] - s.q[i];
            let ex = s.x_ref[i] - s.x[i];
            self.se_q[i] += eq * eq;
            self.se_x[i] += ex * ex;
            self.max_q[i] = self.max_q[i].max(eq.abs());
            self.max_x[i] = self.max_x[i].max(ex.abs());
        }
    }

    /// The metrics so far (zeros for an empty window).
    pub fn finish(&self) -> Metrics {
        self.finish_at(self.to)
    }

    /// The metrics so far, reporting the window as ending at `to_s` (the
    /// end of a run whose window was open-ended).
    pub fn finish_at(&self, to_s: f64) -> Metrics {
        let n = self.n.max(1) as f64;
        Metrics {
            from_s: self.from,
            to_s,
            samples: self.n,
            rmse: Rmse {
                joint_rad: self.se_q.map(|s| (s / n).sqrt()),
                position_m: self.se_x.map(|s| (s / n).sqrt()),
            },
            max_abs_error_joint_rad: self.max_q,
            max_abs_error_position_m: self.max_x,
        }
    }
}

/// Metrics of recorded samples over `[from, to)`.
pub fn metrics_of(samples: &[Sample], from: f64, to: f64) -> Metrics {
    let mut m = MetricsAccumulator::new(from, to);
    samples.iter().for_each(|s| m.add(s));
    m.finish()
}

/// The learning takeover: the first time after which `|τ_NN|` stays larger
/// than `|τ_PD|` until the end of the run, per joint.
///
/// Both magnitudes are first smoothed by a first-order low-pass of time
/// constant `filter_s` (default 0.05 s, our choice), so that the zero
/// crossings of a small `τ_PD` do not count as takeovers. Only samples where
/// a learning controller is active count.
#[derive(Debug, Clone)]
pub struct Takeover {
    filter_s: f64,
    joints: [JointTakeover; 3],
    last_t: Option<f64>,
}

/// One joint's takeover detector ([`Takeover`]'s rule, for any number of
/// joints: a robot of `n` joints keeps `n` of these).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointTakeover {
    lp_nn: f64,
    lp_pd: f64,
    since: Option<f64>,
}

impl JointTakeover {
    /// The low-pass gain of a step of `dt` (s) for time constant
    /// `filter_s` (s): `dt / (filter_s + dt)`, 1 without a filter.
    pub fn gain(filter_s: f64, dt: f64) -> f64 {
        if filter_s > 0.0 {
            dt / (filter_s + dt)
        } else {
            1.0
        }
    }

    /// Adds the joint's torques at time `t` (s), `a` being the step's
    /// low-pass gain ([`gain`](Self::gain)).
    pub fn add(&mut self, a: f64, t: f64, tau_pd: f64, tau_nn: f64) {
        self.lp_nn += a * (tau_nn.abs() - self.lp_nn);
        self.lp_pd += a * (tau_pd.abs() - self.lp_pd);
        if self.lp_nn > self.lp_pd {
            self.since.get_or_insert(t);
        } else {
            self.since = None;
        }
    }

    /// The takeover time, s (None if the network has not taken over for good).
    pub fn since(&self) -> Option<f64> {
        self.since
    }
}

/// The takeover detector's low-pass time constant, s (our choice: the zero
/// crossings of a small `τ_PD` would otherwise count as takeovers).
pub const TAKEOVER_FILTER_S: f64 = 0.05;

impl Default for Takeover {
    fn default() -> Self {
        Self::new(TAKEOVER_FILTER_S)
    }
}

impl Takeover {
    /// A detector with low-pass time constant `filter_s`, s.
    pub fn new(filter_s: f64) -> Self {
        Self {
            filter_s,
            joints: [JointTakeover::default(); 3],
            last_t: None,
        }
    }

    /// Adds one sample.
    pub fn add(&mut self, s: &Sample) {
        if s.learning.is_none() {
            self.joints = [JointTakeover::default(); 3];
            self.last_t = None;
            return;
        }
        let dt = self.last_t.map_or(0.0, |t| s.t - t);
        self.last_t = Some(s.t);
        let a = JointTakeover::gain(self.filter_s, dt);
        for (i, j) in self.joints.iter_mut().enumerate() {
            j.add(a, s.t, s.tau_pd[i], s.tau_nn[i]);
        }
    }

    /// The takeover time of each joint, s (None if the network never took
    /// over for good).
    pub fn per_joint(&self) -> [Option<f64>; 3] {
        self.joints.map(|j| j.since)
    }

    /// The time by which every joint had taken over, s.
    pub fn overall(&self) -> Option<f64> {
        let [a, b, c] = self.per_joint();
        Some(a?.max(b?).max(c?))
    }
}
