//! The `Controller` trait that runs call at the control period, and what
//! goes in and out of it.

use crate::error::Error;
use crate::reference::trajectory::JointRef;
use it2fnn::GuardStats;
use nalgebra::Vector3;

/// What a controller sees at one control step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// Time, s.
    pub t: f64,
    /// Control period, s.
    pub dt: f64,
    /// Measured joint angles, rad (with sensor noise, if any).
    pub q: Vector3<f64>,
    /// Measured joint rates, rad/s.
    pub qd: Vector3<f64>,
    /// The joint reference.
    pub reference: &'a JointRef,
    /// The command of the existing drive this controller works beside, at
    /// this step, N·m: present when the run has a [`Drive`](crate::sim::drive::Drive),
    /// whose torque the plant adds to this controller's. SLIT2FNN and
    /// T1FNN then learn from it in place of their own PD. With the drive's
    /// [`learn_from_pd`](crate::sim::drive::Drive::learn_from_pd), only its
    /// proportional and derivative parts (the command without a PID's
    /// integral).
    pub tau_fb: Option<Vector3<f64>>,
    /// Per joint, whether the actuator limited the torque during the
    /// previous period (an [`Actuator`](crate::sim::actuator::Actuator) that reports
    /// saturation): SLIT2FNN and T1FNN freeze learning for the joint.
    pub saturated: [bool; 3],
    /// Per joint, +1 / −1 where the actuator's torque limit (not its slew
    /// limit) cut the last torque applied from above / below, 0 where it
    /// did not or there is no actuator: what a drive's own integrator
    /// knows of its output stage (a drive's controller always sees it; the
    /// controller beside a drive, where the drive reports saturation).
    pub at_torque_limit: [i8; 3],
}

impl ControlInput<'_> {
    /// `e = q_d − q`, rad.
    pub fn e(&self) -> Vector3<f64> {
        self.reference.q - self.q
    }
    /// `ė = q̇_d − q̇`, rad/s.
    pub fn de(&self) -> Vector3<f64> {
        self.reference.qd - self.qd
    }
}

/// A controller's torques, N·m, always with `tau = tau_pd − tau_nn` (the
/// sign convention of Eq. 30). Controllers without a learned or model part
/// report all of `tau` as `tau_pd`; model-based ones report their model
/// torque, negated, as `tau_nn`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The torque to apply.
    pub tau: Vector3<f64>,
    /// The feedback (PD) part.
    pub tau_pd: Vector3<f64>,
    /// The learned part (τ = τ_PD − τ_NN for SLIT2FNN).
    pub tau_nn: Vector3<f64>,
}

/// The learning state of one joint's network, for logs and plots
/// (serialized with these field names in the MCAP log's `/learning`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct JointLearning {
    /// The type-reduction weight `q` (Eq. 28).
    pub q: f64,
    /// Smallest and largest base point of the error MFs (lower and upper), rad.
    pub c_e: [f64; 2],
    /// Smallest and largest base point of the error-rate MFs, rad/s.
    pub c_de: [f64; 2],
    /// Smallest and largest blurring degree relative to its base point.
    pub alpha_ratio: [f64; 2],
    /// Smallest and largest consequent `f_ij`, N·m.
    pub f: [f64; 2],
    /// How often each guard acted.
    pub guards: GuardStats,
}

/// A joint-space controller for the three arms, called at the control
/// period.
pub trait Controller: Send {
    /// A short name (`pd`, `slit2fnn`, …).
    fn name(&self) -> &str;
    /// The torques for this step.
    fn control(&mut self, input: &ControlInput<'_>) -> Result<ControlOutput, Error>;
    /// Back to the initial state (learned parameters, integrators).
    fn reset(&mut self);
    /// The learning state of each joint, for controllers that learn.
    fn learning(&self) -> Option<[JointLearning; 3]> {
        None
    }
    /// Whether [`learning`](Self::learning) is `Some`, without computing
    /// it (a run asks every step; override it where `learning` costs).
    fn learns(&self) -> bool {
        self.learning().is_some()
    }
    /// Each joint's whole network (its MFs, consequents and `q`), for
    /// controllers that learn: what was learned, for plots.
    fn networks(&self) -> Option<[NetworkView; 3]> {
        None
    }
    /// The integral term in the last torque, N·m, for controllers with one
    /// (PID): what a drive's command is without its proportional and
    /// derivative parts.
    fn integral_term(&self) -> Option<Vector3<f64>> {
        None
    }
}

/// One joint's network, whatever its MF grid: the antecedents of `e` and
/// `ė`, the consequents `f_ij` (N·m) and the type-reduction weight `q`
/// (Eq. 28).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NetworkView {
    /// The MFs of `e` (rad), MF `k + 1` at index `k`.
    pub mf_e: Vec<it2fnn::TrapezoidIt2<f64>>,
    /// The MFs of `ė` (rad/s).
    pub mf_de: Vec<it2fnn::TrapezoidIt2<f64>>,
    /// `f[i][j]` of rule (MF `i + 1` of `e`, MF `j + 1` of `ė`), N·m.
    pub f: Vec<Vec<f64>>,
    /// `q`.
    pub q: f64,
}

impl<const I: usize, const J: usize> From<&it2fnn::Params<f64, I, J>> for NetworkView {
    /// The view of a network's parameters, whatever its MF grid.
    fn from(p: &it2fnn::Params<f64, I, J>) -> Self {
        NetworkView {
            mf_e: p.mf_e.to_vec(),
            mf_de: p.mf_de.to_vec(),
            f: p.f.iter().map(|row| row.to_vec()).collect(),
            q: p.q,
        }
    }
}

impl NetworkView {
    /// Lower and upper membership of input `input` (0 for `e`, 1 for `ė`)
    /// in its MF `k` (0-based) at `x`: the crate's own formulas
    /// (Eqs. 10–17).
    pub fn membership(&self, input: usize, k: usize, x: f64) -> Option<(f64, f64)> {
        let mfs = if input == 0 { &self.mf_e } else { &self.mf_de };
        let m = mfs.get(k)?;
        let s = it2fnn::membership::mf_sign::<f64>(k);
        Some((m.lower(s, x), m.upper(s, x)))
    }
}
