//! The actuator around the plant: what a real servo does to the commanded
//! torque (saturation, slew-rate limit, computation delay) and to the
//! measured angle (encoder quantization, velocity by finite differences,
//! optionally low-pass filtered)
//! (`docs/RETROFIT.md`).

use crate::error::{Error, check};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The actuator of every joint (the same on the three): each limit is
/// optional, and none is the ideal actuator of the paper.
///
/// ```toml
/// [actuator]
/// torque_limit_nm = 12.0
/// encoder_counts = 16384
/// delay_periods = 1
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Actuator {
    /// The largest torque the drive applies, `|τ| ≤` this, N·m. Default
    /// none. Range: > 0.
    pub torque_limit_nm: Option<f64>,
    /// The largest rate of change of the applied torque, N·m/s (per
    /// drive tick, `|Δτ| ≤ slew · dt`). Default none. Range: > 0.
    pub slew_nm_per_s: Option<f64>,
    /// Encoder counts per revolution of the joint: the measured angle is
    /// the nearest count (`2π / counts` rad apart) and the measured rate
    /// the difference of two successive measured angles over the drive's
    /// period, as a drive computes it (the rate noise of
    /// [`Noise`](crate::sim::spec::Noise) is then unused; its angle noise is added
    /// before quantization). Default none (exact angles). Range: 2 to
    /// 2³⁰.
    pub encoder_counts: Option<u32>,
    /// The time constant of the first-order low-pass through which the
    /// drive filters its encoder's rate, s, at the drive's own rate `h`
    /// (backward Euler: `qd ← qd + h / (τ + h) · (raw − qd)`, `raw` the
    /// difference of two counts over `h`). One count's step in the raw
    /// rate, `2π / counts / h`, then moves the filtered rate by
    /// `2π / counts / (τ + h)` at most: with 14 bits at 4 kHz and τ = 1 ms,
    /// 0.31 rad/s against 1.53 (`docs/RETROFIT.md`). Needs
    /// [`encoder_counts`](Self::encoder_counts). Default none (the raw
    /// difference). Range: (0, 1] s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_filter_s: Option<f64>,
    /// Computation delay, whole control periods: the controller's command
    /// of step `k` is applied during period `k + delay_periods` (zero
    /// torque from the controller before its first command arrives). With
    /// a [`Drive`](crate::sim::Drive), it delays the run controller's torque, not the drive's
    /// own loop. Default 0. Range: 0 to 1000.
    pub delay_periods: u32,
    /// Measurement latency, whole control periods: what the sensors read
    /// (noise and encoder included) reaches the drive and the controller
    /// this many periods later (`periods × ticks` drive ticks); until the
    /// first reading arrives they see the first one (the robot at rest at
    /// its start). Default 0. Range: 0 to 1000.
    #[serde(skip_serializing_if = "is_zero")]
    pub measurement_delay_periods: u32,
    /// Command latency, whole control periods: the torque the drive and
    /// the controller send together reaches the power stage (where the
    /// torque limit and the slew act) this many periods later (`periods ×
    /// ticks` drive ticks); zero torque before the first arrives. Unlike
    /// [`delay_periods`](Self::delay_periods) it delays the drive's own
    /// loop too. Default 0. Range: 0 to 1000.
    #[serde(skip_serializing_if = "is_zero")]
    pub command_delay_periods: u32,
    /// Whether the drive tells the controller that it limited the torque
    /// (a status bit, one period late): SLIT2FNN and T1FNN then freeze
    /// their learning for that step (anti-windup). Default true.
    pub report_saturation: bool,
}

impl Default for Actuator {
    fn default() -> Self {
        Self {
            torque_limit_nm: None,
            slew_nm_per_s: None,
            encoder_counts: None,
            velocity_filter_s: None,
            delay_periods: 0,
            measurement_delay_periods: 0,
            command_delay_periods: 0,
            report_saturation: true,
        }
    }
}

impl Actuator {
    /// Largest [`encoder_counts`](Self::encoder_counts): beyond, the count
    /// grid is finer than the `f64` angle near ±π resolves usefully.
    pub const MAX_ENCODER_COUNTS: u32 = 1 << 30;
    /// Largest [`delay_periods`](Self::delay_periods).
    pub const MAX_DELAY_PERIODS: u32 = 1000;
    /// Largest [`velocity_filter_s`](Self::velocity_filter_s), s: a slower
    /// filter lags the rate by more than the loops it feeds can bear.
    pub const MAX_VELOCITY_FILTER_S: f64 = 1.0;

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(l) = self.torque_limit_nm {
            check("actuator torque_limit_nm", l, l > 0.0, "(0, inf) N·m")?;
        }
        if let Some(s) = self.slew_nm_per_s {
            check("actuator slew_nm_per_s", s, s > 0.0, "(0, inf) N·m/s")?;
        }
        if let Some(c) = self.encoder_counts {
            check(
                "actuator encoder_counts",
                f64::from(c),
                (2..=Self::MAX_ENCODER_COUNTS).contains(&c),
                "2 to 1073741824 counts per revolution",
            )?;
        }
        if let Some(tau) = self.velocity_filter_s {
            check(
                "actuator velocity_filter_s",
                tau,
                tau > 0.0 && tau <= Self::MAX_VELOCITY_FILTER_S,
                "(0, 1] s",
            )?;
            if self.encoder_counts.is_none() {
                return Err(Error::InvalidParam {
                    field: "actuator velocity_filter_s",
                    value: tau,
                    allowed: "(0, 1] s with encoder_counts set (it filters the encoder's rate)",
                });
            }
        }
        for (field, v) in [
            ("actuator delay_periods", self.delay_periods),
            (
                "actuator measurement_delay_periods",
                self.measurement_delay_periods,
            ),
            ("actuator command_delay_periods", self.command_delay_periods),
        ] {
            check(
                field,
                f64::from(v),
                v <= Self::MAX_DELAY_PERIODS,
                "0 to 1000 periods",
            )?;
        }
        Ok(())
    }

    /// The angle between two encoder counts, rad.
    pub fn encoder_resolution_rad(&self) -> Option<f64> {
        self.encoder_counts
            .map(|c| 2.0 * core::f64::consts::PI / f64::from(c))
    }
}

/// Whether a latency is zero (then not written into a description).
fn is_zero(v: &u32) -> bool {
    *v == 0
}

/// How often the actuator limited each joint's torque during a run, and
/// the largest torque asked of it: in the [`Report`](crate::sim::report::Report) of a
/// run with an [`Actuator`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ActuatorStats {
    /// Control periods in which saturation or the slew limit changed the
    /// joint's torque, per joint.
    pub limited_periods: [u64; 3],
    /// The largest `|τ|` commanded (before the limits), per joint, N·m.
    pub peak_command_nm: [f64; 3],
    /// When the actuator first limited the joint's torque, s (`None`:
    /// never).
    pub first_limited_s: [Option<f64>; 3],
}

/// A delay line of `len` values: each value passed in comes out `len`
/// passes later; until then the line gives its `fill` (`None`: the first
/// value passed).
#[derive(Debug, Clone)]
struct Line<T> {
    len: usize,
    fill: Option<T>,
    queue: VecDeque<T>,
}

impl<T: Copy> Line<T> {
    fn new(len: usize, fill: Option<T>) -> Self {
        Self {
            len,
            fill,
            queue: VecDeque::with_capacity(len + 1),
        }
    }

    /// `x` in, the value of `len` passes ago out (`x` itself when `len` is
    /// 0).
    fn pass(&mut self, x: T) -> T {
        if self.len == 0 {
            return x;
        }
        if self.queue.is_empty() {
            let fill = self.fill.unwrap_or(x);
            self.queue.extend(std::iter::repeat_n(fill, self.len));
        }
        self.queue.push_back(x);
        self.queue.pop_front().unwrap_or(x)
    }
}

/// The actuator in operation: the delay lines, the last applied
/// torque (for the slew limit), the last measured angle (for the rate)
/// and what it limited.
#[derive(Debug, Clone)]
pub(crate) struct ActuatorState {
    cfg: Actuator,
    resolution: Option<f64>,
    /// The controller's commands on their way (`delay_periods`, one a
    /// control period).
    delay: Line<Vector3<f64>>,
    applied: Vector3<f64>,
    last_q: Option<Vector3<f64>>,
    /// The filtered rate (with a velocity filter).
    rate: Vector3<f64>,
    /// Readings on their way to the drive and the controller (the
    /// measurement latency, one a drive tick).
    readings: Line<(Vector3<f64>, Vector3<f64>)>,
    /// Torques on their way to the power stage (the command latency, one
    /// a drive tick).
    sent: Line<Vector3<f64>>,
    /// Joints limited during the current control period.
    limited_now: [bool; 3],
    /// Joints limited during the previous control period (what the drive
    /// reports).
    limited_prev: [bool; 3],
    /// Per joint, where the torque limit (not the slew) cut the last
    /// torque: +1 above, −1 below, 0 not.
    at_limit: [i8; 3],
    pub(crate) stats: ActuatorStats,
}

impl ActuatorState {
    /// The actuator of a plant whose drive runs `ticks` periods a control
    /// period (1 without a drive).
    pub(crate) fn new(cfg: Actuator, ticks: u32) -> Self {
        let line = |periods: u32| periods as usize * ticks.max(1) as usize;
        Self {
            // Before the first reading arrives: the first one (the robot at
            // rest at its start); before the first torque: none.
            readings: Line::new(line(cfg.measurement_delay_periods), None),
            sent: Line::new(line(cfg.command_delay_periods), Some(Vector3::zeros())),
            cfg,
            resolution: cfg.encoder_resolution_rad(),
            delay: Line::new(cfg.delay_periods as usize, Some(Vector3::zeros())),
            applied: Vector3::zeros(),
            last_q: None,
            rate: Vector3::zeros(),
            limited_now: [false; 3],
            limited_prev: [false; 3],
            at_limit: [0; 3],
            stats: ActuatorStats::default(),
        }
    }

    /// What the drive and the controller see, at a drive tick, of the
    /// (noisy) angle `q` and rate `qd` read now, `h` seconds after the
    /// previous reading: the encoder's reading, as old as the measurement
    /// latency.
    pub(crate) fn measure(
        &mut self,
        q: Vector3<f64>,
        qd: Vector3<f64>,
        h: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let now = self.read(q, qd, h);
        self.readings.pass(now)
    }

    /// The torque `want` sent now, in; the one reaching the power stage
    /// now, out (as old as the command latency).
    pub(crate) fn transport(&mut self, want: Vector3<f64>) -> Vector3<f64> {
        self.sent.pass(want)
    }

    /// The encoder's reading of `q` and `qd` (quantized, the rate from
    /// counts, filtered when asked).
    fn read(&mut self, q: Vector3<f64>, qd: Vector3<f64>, h: f64) -> (Vector3<f64>, Vector3<f64>) {
        let Some(res) = self.resolution else {
            return (q, qd);
        };
        let qm = q.map(|v| (v / res).round() * res);
        // At the first measurement the robot is at rest: no difference
        // yet, the drive reports 0.
        let raw = self.last_q.map_or(Vector3::zeros(), |prev| (qm - prev) / h);
        self.last_q = Some(qm);
        let qdm = match self.cfg.velocity_filter_s {
            Some(tau) => {
                self.rate += (raw - self.rate) * (h / (tau + h));
                self.rate
            }
            None => raw,
        };
        (qm, qdm)
    }

    /// The controller's command of this period in, the one due now out
    /// (`delay_periods` periods old).
    pub(crate) fn delay(&mut self, command: Vector3<f64>) -> Vector3<f64> {
        self.delay.pass(command)
    }

    /// The torque applied for `want` over one drive period of `h` s from
    /// `t`: saturated, then slew-limited from the last applied torque.
    pub(crate) fn limit(&mut self, want: Vector3<f64>, t: f64, h: f64) -> Vector3<f64> {
        let mut tau = want;
        for k in 0..3 {
            self.stats.peak_command_nm[k] = self.stats.peak_command_nm[k].max(want[k].abs());
            if let Some(l) = self.cfg.torque_limit_nm {
                tau[k] = tau[k].clamp(-l, l);
                self.at_limit[k] = i8::from(want[k] > l) - i8::from(want[k] < -l);
            }
            if let Some(s) = self.cfg.slew_nm_per_s {
                let step = s * h;
                tau[k] = tau[k].clamp(self.applied[k] - step, self.applied[k] + step);
            }
            if tau[k] != want[k] {
                self.limited_now[k] = true;
                self.stats.first_limited_s[k].get_or_insert(t);
            }
        }
        self.applied = tau;
        tau
    }

    /// Closes a control period: counts what was limited and makes it the
    /// status the next period reports.
    pub(crate) fn end_period(&mut self) {
        for k in 0..3 {
            if self.limited_now[k] {
                self.stats.limited_periods[k] += 1;
            }
        }
        self.limited_prev = self.limited_now;
        self.limited_now = [false; 3];
    }

    /// Per joint, +1 / −1 where the torque limit cut the last torque from
    /// above / below, 0 where it did not (the slew limit is not counted):
    /// what a drive's own integrator knows of its output stage.
    pub(crate) fn at_torque_limit(&self) -> [i8; 3] {
        self.at_limit
    }

    /// The joints limited so far in this period.
    pub(crate) fn limited_now(&self) -> [bool; 3] {
        self.limited_now
    }

    /// The status the drive reports to the controller: the joints limited
    /// in the previous period, if it reports them.
    pub(crate) fn saturated(&self) -> [bool; 3] {
        if self.cfg.report_saturation {
            self.limited_prev
        } else {
            [false; 3]
        }
    }

    /// [`at_torque_limit`](Self::at_torque_limit) as the drive reports it
    /// to the controller: only if it reports saturation.
    pub(crate) fn reported_at_torque_limit(&self) -> [i8; 3] {
        if self.cfg.report_saturation {
            self.at_limit
        } else {
            [0; 3]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The velocity filter's chatter bound: for an angle that moves by at
    /// most one count a drive tick, the filtered rate moves by at most
    /// `2 · res / (τ + h)` a tick (the raw rate by up to `2 · res / h`), so
    /// `K_D` times it is the drive's torque chatter; and on a ramp the
    /// filtered rate is the ramp's rate on average.
    #[test]
    fn the_velocity_filter_bounds_the_chatter_of_one_count() {
        let (counts, h) = (1u32 << 14, 1.0 / 4000.0);
        let res = 2.0 * core::f64::consts::PI / f64::from(counts);
        for tau in [2.5e-4, 1e-3, 5e-3] {
            let cfg = Actuator {
                encoder_counts: Some(counts),
                velocity_filter_s: Some(tau),
                ..Actuator::default()
            };
            cfg.validate().unwrap();
            let mut filtered = ActuatorState::new(cfg, 1);
            let mut raw = ActuatorState::new(
                Actuator {
                    velocity_filter_s: None,
                    ..cfg
                },
                1,
            );
            // At rest on a count boundary, dithered by noise of a fraction
            // of a count: the worst case, counts flipping back and forth.
            let mut rng = crate::sim::Gaussian::new(0x9e37_79b9_7f4a_7c15);
            let (mut last_f, mut last_r) = (Vector3::zeros(), Vector3::zeros());
            let (mut worst_f, mut worst_r) = (0.0f64, 0.0f64);
            for k in 0..20_000 {
                let q = Vector3::repeat(0.5 * res + 0.8 * res * (rng.uniform() - 0.5));
                let (_, qd_f) = filtered.measure(q, Vector3::zeros(), h);
                let (_, qd_r) = raw.measure(q, Vector3::zeros(), h);
                if k > 0 {
                    worst_f = worst_f.max((qd_f - last_f).amax());
                    worst_r = worst_r.max((qd_r - last_r).amax());
                }
                last_f = qd_f;
                last_r = qd_r;
            }
            let bound = 2.0 * res / (tau + h);
            assert!(
                worst_f <= bound * (1.0 + 1e-9),
                "τ {tau}: {worst_f} > {bound}"
            );
            // The raw difference reaches its own bound; the filter divides
            // it by (τ + h) / h.
            assert!(worst_r > 0.99 * 2.0 * res / h, "raw {worst_r}");
            assert!(worst_f < worst_r * h / (tau + h) * 1.0001);
            // A ramp of 0.3 rad/s: the filtered rate's mean over the last
            // second is the ramp's rate.
            let mut ramp = ActuatorState::new(cfg, 1);
            let (mut sum, mut n) = (0.0, 0);
            for k in 0..8000 {
                let t = k as f64 * h;
                let (_, qd) = ramp.measure(Vector3::repeat(0.3 * t), Vector3::zeros(), h);
                if k >= 4000 {
                    sum += qd.x;
                    n += 1;
                }
            }
            let mean = sum / f64::from(n);
            assert!((mean - 0.3).abs() < 0.003, "τ {tau}: mean rate {mean}");
        }
    }
}
