//! `JointLoop`: one control period of any robot's joints, for a simulator
//! that steps the plant itself (MuJoCo through `slit2fnn.mujoco.track`):
//! the reference's row, the errors, the controller, the torque through
//! the gears into commands clipped to their range (the clipping reported
//! as saturation at the next period), and the record of the run.

use crate::control::{FeedbackBank, JointBank};
use crate::error::Error;
use crate::sim::metrics::{JointTakeover, TAKEOVER_FILTER_S};
use it2fnn::Output;

/// The largest command a [`JointLoop`] sends: MuJoCo's bound on a valid
/// value (`mjMAXVAL`).
pub const MAX_COMMAND: f64 = 1e10;

/// A controller of `n` joints as [`JointLoop`] steps it.
pub trait JointControl: Send {
    /// The torques at errors `e` (rad), rates `de` (rad/s) after `dt` (s),
    /// each joint's actuator `saturated` at the last period, into `out`
    /// (N·m, `tau = tau_pd − tau_nn`).
    fn control(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: &[bool],
        out: &mut [Output<f64>],
    ) -> Result<(), Error>;
}

impl<const I: usize, const J: usize> JointControl for JointBank<I, J> {
    fn control(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: &[bool],
        out: &mut [Output<f64>],
    ) -> Result<(), Error> {
        self.step(e, de, dt, saturated, out)
    }
}

impl JointControl for FeedbackBank {
    fn control(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: &[bool],
        out: &mut [Output<f64>],
    ) -> Result<(), Error> {
        Error::check_per_joint(self.gains().len(), &[("out", out.len())])?;
        self.torques(e, de, dt, Some(saturated), |k, t| {
            out[k] = Output {
                tau: t,
                tau_pd: t,
                tau_nn: 0.0,
            }
        })
    }
}

/// What a [`JointLoop`] records at each period, row-major `(steps, n)`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointRecord {
    /// Measured angles, rad.
    pub q: Vec<f64>,
    /// Measured rates, rad/s.
    pub qd: Vec<f64>,
    /// The controller's torques, N·m.
    pub tau: Vec<f64>,
    /// Their feedback part, N·m.
    pub tau_pd: Vec<f64>,
    /// Their learned (or model) part, N·m.
    pub tau_nn: Vec<f64>,
    /// The commands sent, after clipping (`tau / gear` within the range).
    pub ctrl: Vec<f64>,
    /// Where the clipping changed the command.
    pub saturated: Vec<bool>,
    /// Each joint's takeover time, s from the run's start ([`Takeover`](crate::sim::Takeover)'s
    /// rule with its 50 ms filter; None where `τ_NN` did not take over
    /// for good, or the controller does not learn).
    pub takeover_s: Vec<Option<f64>>,
}

impl JointRecord {
    /// Every array cut back to its first `len` values (whole periods).
    fn truncate_to(&mut self, len: usize) {
        for v in [
            &mut self.q,
            &mut self.qd,
            &mut self.tau,
            &mut self.tau_pd,
            &mut self.tau_nn,
            &mut self.ctrl,
        ] {
            v.truncate(len);
        }
        self.saturated.truncate(len);
    }
}

/// The actuators of a [`JointLoop`]: each joint's gear (torque = command ×
/// gear) and command range.
#[derive(Debug, Clone, PartialEq)]
pub struct Gears {
    /// Torque per unit of command, N·m (≠ 0, finite).
    pub gear: Vec<f64>,
    /// Lowest command (−∞ where unlimited).
    pub lo: Vec<f64>,
    /// Highest command (+∞ where unlimited).
    pub hi: Vec<f64>,
}

/// The control periods of a run of `n` joints along a reference sampled at
/// each period: [`step`](Self::step) takes the measured state, gives the
/// commands, and records.
pub struct JointLoop<C> {
    control: C,
    gears: Gears,
    dt: f64,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    n: usize,
    k: usize,
    saturated: Vec<bool>,
    e: Vec<f64>,
    de: Vec<f64>,
    out: Vec<Output<f64>>,
    takeover: Vec<JointTakeover>,
    record: JointRecord,
}

impl<C: JointControl> JointLoop<C> {
    /// A run of `control` at period `dt` (s) along `q_ref`, `qd_ref`
    /// (row-major `(steps, n)`, rad and rad/s) through `gears`.
    pub fn new(
        control: C,
        gears: Gears,
        dt: f64,
        q_ref: Vec<f64>,
        qd_ref: Vec<f64>,
    ) -> Result<Self, Error> {
        let n = gears.gear.len();
        Error::check_per_joint(n, &[("lo", gears.lo.len()), ("hi", gears.hi.len())])?;
        if n == 0 || q_ref.len() % n != 0 || q_ref.len() != qd_ref.len() {
            return Err(Error::PerJoint {
                input: "reference",
                len: q_ref.len(),
                joints: n,
            });
        }
        it2fnn::check_dt(dt)?;
        if let Some(k) = (0..n).find(|&k| {
            let g = gears.gear[k];
            !(g.is_finite() && g != 0.0)
                || gears.lo[k].is_nan()
                || gears.hi[k].is_nan()
                || gears.lo[k] > gears.hi[k]
        }) {
            return Err(Error::InvalidParam {
                field: "gear",
                value: gears.gear[k],
                allowed: "finite, non-zero gears with lo ≤ hi command ranges",
            });
        }
        let steps = q_ref.len() / n;
        let cap = steps * n;
        let record = JointRecord {
            q: Vec::with_capacity(cap),
            qd: Vec::with_capacity(cap),
            tau: Vec::with_capacity(cap),
            tau_pd: Vec::with_capacity(cap),
            tau_nn: Vec::with_capacity(cap),
            ctrl: Vec::with_capacity(cap),
            saturated: Vec::with_capacity(cap),
            takeover_s: Vec::new(),
        };
        Ok(Self {
            control,
            gears,
            dt,
            q_ref,
            qd_ref,
            n,
            k: 0,
            saturated: vec![false; n],
            e: vec![0.0; n],
            de: vec![0.0; n],
            out: vec![Output::default(); n],
            takeover: vec![JointTakeover::default(); n],
            record,
        })
    }

    /// The number of periods of the reference.
    pub fn steps(&self) -> usize {
        self.q_ref.len() / self.n
    }

    /// The periods taken so far.
    pub fn taken(&self) -> usize {
        self.k
    }

    /// The controller.
    pub fn control(&self) -> &C {
        &self.control
    }

    /// The controller, mutably (to take what it stashed).
    pub fn control_mut(&mut self) -> &mut C {
        &mut self.control
    }

    /// One period at the measured `q` (rad), `qd` (rad/s): the commands
    /// into `ctrl`, each joint's `tau / gear` clipped to its range. `None`
    /// when the reference has no period left.
    pub fn step(&mut self, q: &[f64], qd: &[f64], ctrl: &mut [f64]) -> Result<Option<()>, Error> {
        let n = self.n;
        Error::check_per_joint(n, &[("q", q.len()), ("qd", qd.len()), ("ctrl", ctrl.len())])?;
        if self.k >= self.steps() {
            return Ok(None);
        }
        let row = self.k * n..(self.k + 1) * n;
        for j in 0..n {
            self.e[j] = self.q_ref[row.start + j] - q[j];
            self.de[j] = self.qd_ref[row.start + j] - qd[j];
        }
        self.control
            .control(&self.e, &self.de, self.dt, &self.saturated, &mut self.out)?;
        // The first sample has no step before it (gain 0), as in `Takeover`.
        let a = JointTakeover::gain(TAKEOVER_FILTER_S, if self.k == 0 { 0.0 } else { self.dt });
        let t = self.k as f64 * self.dt;
        let r = &mut self.record;
        r.q.extend_from_slice(q);
        r.qd.extend_from_slice(qd);
        for j in 0..n {
            let o = self.out[j];
            let u = o.tau / self.gears.gear[j];
            let c = u.clamp(self.gears.lo[j], self.gears.hi[j]);
            // What no simulator takes (MuJoCo warns above 1e10 and zeroes
            // it) ends the run here, the record up to the period before.
            if !(c.abs() <= MAX_COMMAND) {
                let (joint, value, time) = (j, c, t);
                r.truncate_to(self.k * n);
                return Err(Error::BadCommand { joint, value, time });
            }
            self.saturated[j] = c != u;
            ctrl[j] = c;
            r.tau.push(o.tau);
            r.tau_pd.push(o.tau_pd);
            r.tau_nn.push(o.tau_nn);
            r.ctrl.push(c);
            r.saturated.push(self.saturated[j]);
            self.takeover[j].add(a, t, o.tau_pd, o.tau_nn);
        }
        self.k += 1;
        Ok(Some(()))
    }

    /// The record, and the controller, taken back.
    pub fn finish(mut self) -> (JointRecord, C) {
        self.record.takeover_s = self.takeover.iter().map(JointTakeover::since).collect();
        (self.record, self.control)
    }
}
