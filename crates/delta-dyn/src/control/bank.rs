//! `JointBank`: the learning controllers of any number of joints (a 2-joint
//! planar arm, a 7-joint arm), stepped in it2fnn's lockstep chunks
//! ([`it2fnn::lane_chunks`]), and `FeedbackBank`: their PD and PID
//! counterparts, for robots other than the Delta.

use crate::error::Error;
use it2fnn::{Feedback, GuardStats, Joints, Output, Slit2fnn};

/// One chunk of joints, stepped as an [`it2fnn::Joints`] of its size.
// The chunks sit in one `Vec`: a smaller chunk's unused bytes cost less
// than a pointer chased at every step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Chunk<const I: usize, const J: usize> {
    One(Joints<f64, I, J, 1>),
    Two(Joints<f64, I, J, 2>),
    Three(Joints<f64, I, J, 3>),
    Four(Joints<f64, I, J, 4>),
}

/// `$body` with `$j` the chunk's `Joints` and `$n` its size.
macro_rules! each_size {
    ($chunk:expr, $j:ident, $n:ident => $body:expr) => {
        match $chunk {
            Chunk::One($j) => {
                #[allow(dead_code)]
                const $n: usize = 1;
                $body
            }
            Chunk::Two($j) => {
                #[allow(dead_code)]
                const $n: usize = 2;
                $body
            }
            Chunk::Three($j) => {
                #[allow(dead_code)]
                const $n: usize = 3;
                $body
            }
            Chunk::Four($j) => {
                #[allow(dead_code)]
                const $n: usize = 4;
                $body
            }
        }
    };
}

/// The slice `s` as an array of `N` (the chunk's own range of a slice
/// checked to be one value per joint).
fn arr<T: Copy + Default, const N: usize>(s: &[T]) -> [T; N] {
    let mut a = [T::default(); N];
    a.copy_from_slice(s);
    a
}

/// Any number of joints' SLIT2FNN (or T1FNN) controllers, `I × J` rules
/// each, stepped together: each chunk of [`it2fnn::lane_chunks`] as an
/// [`it2fnn::Joints`], so that each joint's outputs are, bit for bit,
/// those of its controller stepped alone.
///
/// ```
/// use delta_dyn::control::JointBank;
/// use it2fnn::{Config, Output, Slit2fnn};
///
/// let one = Slit2fnn::<f64>::new(Config::default())?;
/// let mut arm = JointBank::new(vec![one; 7])?;
/// let mut out = [Output::default(); 7];
/// arm.step(&[0.01; 7], &[0.0; 7], 1e-3, &[false; 7], &mut out)?;
/// assert!(out.iter().all(|o| o.tau == o.tau_pd - o.tau_nn));
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct JointBank<const I: usize = 2, const J: usize = 2> {
    chunks: Vec<Chunk<I, J>>,
    n: usize,
}

impl<const I: usize, const J: usize> JointBank<I, J> {
    /// The joints `joints` (at least one), joint `k` taking index `k` of
    /// every array.
    pub fn new(joints: Vec<Slit2fnn<f64, I, J>>) -> Result<Self, Error> {
        let n = joints.len();
        if n == 0 {
            return Err(Error::PerJoint {
                input: "joints",
                len: 0,
                joints: 1,
            });
        }
        let chunks = it2fnn::lane_chunks(n)
            .map(|r| {
                let js = &joints[r];
                match js.len() {
                    1 => Chunk::One(Joints::new([js[0].clone()])),
                    2 => Chunk::Two(Joints::new(core::array::from_fn(|k| js[k].clone()))),
                    3 => Chunk::Three(Joints::new(core::array::from_fn(|k| js[k].clone()))),
                    _ => Chunk::Four(Joints::new(core::array::from_fn(|k| js[k].clone()))),
                }
            })
            .collect();
        Ok(Self { chunks, n })
    }

    /// The number of joints.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always `false`: a bank has at least one joint.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The chunk holding joint `k` and `k`'s place in it (`None` for
    /// `k ≥ len`).
    fn locate(&self, k: usize) -> Option<(usize, usize)> {
        it2fnn::lane_chunks(self.n)
            .enumerate()
            .find(|(_, r)| r.contains(&k))
            .map(|(c, r)| (c, k - r.start))
    }

    /// [`Slit2fnn::step_with_saturation`] of each joint `k` at `e[k]`
    /// (rad), `de[k]` (rad/s), `saturated[k]` after `dt` (s), into
    /// `out[k]`, in turn: on the first joint's error that error with the
    /// joint's index, the joints before it stepped, it and those after it
    /// unchanged (as [`it2fnn::Joints::step`]).
    pub fn step(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: &[bool],
        out: &mut [Output<f64>],
    ) -> Result<(), Error> {
        Error::check_per_joint(
            self.n,
            &[
                ("e", e.len()),
                ("de", de.len()),
                ("saturated", saturated.len()),
                ("out", out.len()),
            ],
        )?;
        for (r, chunk) in it2fnn::lane_chunks(self.n).zip(&mut self.chunks) {
            let first = r.start;
            let joint_error = |(k, source): (usize, it2fnn::Error)| Error::InJoint {
                joint: first + k,
                source,
            };
            each_size!(chunk, j, N => {
                let o = j
                    .step_indexed(
                        arr::<f64, N>(&e[r.clone()]),
                        arr(&de[r.clone()]),
                        dt,
                        arr(&saturated[r.clone()]),
                    )
                    .map_err(joint_error)?;
                out[r].copy_from_slice(&o);
            });
        }
        Ok(())
    }

    /// [`Slit2fnn::step_feedback`] of each joint `k` at `fb[k]` after `dt`
    /// (s): each joint's `τ_NN` (N·m) into `tau_nn[k]`.
    pub fn step_feedback(
        &mut self,
        fb: &[Feedback<f64>],
        dt: f64,
        tau_nn: &mut [f64],
    ) -> Result<(), Error> {
        Error::check_per_joint(self.n, &[("feedback", fb.len()), ("tau_nn", tau_nn.len())])?;
        for (r, chunk) in it2fnn::lane_chunks(self.n).zip(&mut self.chunks) {
            let first = r.start;
            each_size!(chunk, j, N => {
                let mut f = [Feedback::default(); N];
                f.copy_from_slice(&fb[r.clone()]);
                let t = j
                    .step_feedback_indexed(f, dt)
                    .map_err(|(k, source)| Error::InJoint { joint: first + k, source })?;
                tau_nn[r].copy_from_slice(&t);
            });
        }
        Ok(())
    }

    /// Joint `k`'s controller as it is now (a copy), `None` for `k ≥ len`.
    pub fn joint(&self, k: usize) -> Option<Slit2fnn<f64, I, J>> {
        let (c, i) = self.locate(k)?;
        Some(each_size!(&self.chunks[c], j, N => j.joints()[i].clone()))
    }

    /// Joint `k`'s controller, to freeze, restore or reset it.
    pub fn joint_mut(&mut self, k: usize) -> Option<&mut Slit2fnn<f64, I, J>> {
        let (c, i) = self.locate(k)?;
        Some(each_size!(&mut self.chunks[c], j, N => &mut j.joints_mut()[i]))
    }

    /// Joint `k`'s guard counters.
    pub fn stats(&self, k: usize) -> Option<GuardStats> {
        let (c, i) = self.locate(k)?;
        each_size!(&self.chunks[c], j, N => j.stats(i).copied())
    }
}

/// PD or PID on each of any number of joints, each with its own gains:
/// `τ = K_P e + K_I ∫e + K_D ė`, the integral term clamped to
/// `±integral_limit_nm` (anti-windup), as [`Pid`](crate::control::Pid) on
/// the Delta's three joints.
///
/// ```
/// use delta_dyn::control::{FeedbackBank, PidGains};
///
/// let pd = PidGains { ki: 0.0, ..PidGains::default() };
/// let mut arm = FeedbackBank::new(vec![pd; 2])?;
/// let mut tau = [0.0; 2];
/// arm.step(&[0.01, -0.02], &[0.0, 0.5], 1e-3, &mut tau)?;
/// assert_eq!(tau[0], pd.kp * 0.01);
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackBank {
    gains: Vec<crate::control::PidGains>,
    /// `K_I ∫e` of each joint, N·m.
    integral: Vec<f64>,
}

impl FeedbackBank {
    /// Joint `k` with `gains[k]` (at least one joint, each validated).
    pub fn new(gains: Vec<crate::control::PidGains>) -> Result<Self, Error> {
        if gains.is_empty() {
            return Err(Error::PerJoint {
                input: "gains",
                len: 0,
                joints: 1,
            });
        }
        for g in &gains {
            g.validate()?;
        }
        Ok(Self {
            integral: vec![0.0; gains.len()],
            gains,
        })
    }

    /// Each joint's gains.
    pub fn gains(&self) -> &[crate::control::PidGains] {
        &self.gains
    }

    /// Each joint's integral term `K_I ∫e`, N·m.
    pub fn integral(&self) -> &[f64] {
        &self.integral
    }

    /// Back to a zero integral.
    pub fn reset(&mut self) {
        self.integral.fill(0.0);
    }

    /// Each joint's torque at `e[k]` (rad), `de[k]` (rad/s) after `dt` (s),
    /// into `tau[k]` (N·m); the integral grows only where `saturated` is
    /// not set for the joint (`None`: nowhere saturated), the second
    /// anti-windup of a drive whose actuator limits.
    pub fn step(&mut self, e: &[f64], de: &[f64], dt: f64, tau: &mut [f64]) -> Result<(), Error> {
        self.step_with_saturation(e, de, dt, None, tau)
    }

    /// [`step`](Self::step), the integral held on the joints `saturated`
    /// marks.
    pub fn step_with_saturation(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: Option<&[bool]>,
        tau: &mut [f64],
    ) -> Result<(), Error> {
        Error::check_per_joint(self.gains.len(), &[("tau", tau.len())])?;
        self.torques(e, de, dt, saturated, |k, t| tau[k] = t)
    }

    /// Each joint's torque, N·m, handed to `put(k, τ)` (what
    /// [`step_with_saturation`](Self::step_with_saturation) writes, without
    /// an array of its own for a caller that stores it elsewhere).
    pub(crate) fn torques(
        &mut self,
        e: &[f64],
        de: &[f64],
        dt: f64,
        saturated: Option<&[bool]>,
        mut put: impl FnMut(usize, f64),
    ) -> Result<(), Error> {
        let n = self.gains.len();
        Error::check_per_joint(
            n,
            &[
                ("e", e.len()),
                ("de", de.len()),
                ("saturated", saturated.map_or(n, <[bool]>::len)),
            ],
        )?;
        it2fnn::check_dt(dt)?;
        if let Some(k) = (0..n).find(|&k| !(e[k].is_finite() && de[k].is_finite())) {
            let (input, value) = if e[k].is_finite() {
                ("de", de[k])
            } else {
                ("e", e[k])
            };
            return Err(Error::InJoint {
                joint: k,
                source: it2fnn::Error::InvalidInput {
                    input,
                    value,
                    allowed: "finite values",
                },
            });
        }
        for k in 0..n {
            let g = &self.gains[k];
            let lim = g.integral_limit_nm;
            if !saturated.is_some_and(|s| s[k]) {
                self.integral[k] = (self.integral[k] + g.ki * dt * e[k]).clamp(-lim, lim);
            }
            put(k, g.kp * e[k] + self.integral[k] + g.kd * de[k]);
        }
        Ok(())
    }
}
