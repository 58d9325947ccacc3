//! The adapter that runs one `it2fnn::Slit2fnn` per joint (Fig. 6: three
//! identical controllers, one per active joint).

use crate::control::controller::{ControlInput, ControlOutput, Controller, JointLearning};
use crate::error::Error;
use it2fnn::{Config, Feedback, Joints, Kind, Slit2fnn};
use serde::{Deserialize, Serialize};

/// The learning controllers' settings: MFs per input and the `it2fnn`
/// configuration of every joint (its `kp`, `kd` are the SLIT2FNN's PD
/// gains).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkConfig {
    /// MFs of the error `e` (the paper's I). Default 2. Range:
    /// [`it2fnn::MF_COUNTS`].
    pub mfs_e: usize,
    /// MFs of `ė` (the paper's J). Default 2. Range: [`it2fnn::MF_COUNTS`].
    pub mfs_de: usize,
    /// The network, its learning laws and guards, and the PD in parallel.
    pub it2fnn: Config<f64>,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            mfs_e: 2,
            mfs_de: 2,
            it2fnn: Config::default(),
        }
    }
}

impl NetworkConfig {
    /// Checks the MF counts and the `it2fnn` configuration.
    pub fn validate(&self) -> Result<(), Error> {
        it2fnn::check_mf_grid(self.mfs_e, self.mfs_de)?;
        Ok(self.it2fnn.validate()?)
    }
}

/// Three SLIT2FNN joint controllers (or their type-1 counterparts), `I × J`
/// rules each, `f64`, stepped together ([`it2fnn::Joints`]: in lockstep
/// where the CPU allows, to the bits of each joint stepped alone).
#[derive(Debug, Clone)]
pub struct LearningJoints<const I: usize = 2, const J: usize = 2> {
    joints: Joints<f64, I, J, 3>,
    name: &'static str,
}

impl<const I: usize, const J: usize> LearningJoints<I, J> {
    /// Three type-2 SLIT2FNN joints with the same configuration.
    pub fn type2(config: Config<f64>) -> Result<Self, Error> {
        let c = Slit2fnn::new(config)?;
        Ok(Self {
            joints: Joints::new([c.clone(), c.clone(), c]),
            name: "slit2fnn",
        })
    }

    /// Three type-1 joints (the FOU collapsed) with the same configuration.
    pub fn type1(config: Config<f64>) -> Result<Self, Error> {
        let c = Slit2fnn::new_type1(config)?;
        Ok(Self {
            joints: Joints::new([c.clone(), c.clone(), c]),
            name: "t1fnn",
        })
    }

    /// The joint controllers as they are now (copies: see
    /// [`Joints::joints`]).
    pub fn joints(&self) -> [Slit2fnn<f64, I, J>; 3] {
        self.joints.joints()
    }

    /// The joint controllers, to freeze, restore or inspect.
    pub fn joints_mut(&mut self) -> &mut [Slit2fnn<f64, I, J>; 3] {
        self.joints.joints_mut()
    }

    /// Type-2 or type-1.
    pub fn kind(&self) -> Kind {
        self.joints.joints()[0].kind()
    }
}

fn range(it: impl Iterator<Item = f64>) -> [f64; 2] {
    it.fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], v| {
        [lo.min(v), hi.max(v)]
    })
}

impl JointLearning {
    /// The learning state of a joint whose network has the parameters `p`
    /// and whose guards counted `guards`.
    pub fn of<const I: usize, const J: usize>(
        p: &it2fnn::Params<f64, I, J>,
        guards: it2fnn::GuardStats,
    ) -> Self {
        let cs = |mfs: &[it2fnn::TrapezoidIt2<f64>]| {
            range(mfs.iter().flat_map(|m| [m.c_lower, m.c_upper]))
        };
        JointLearning {
            q: p.q,
            c_e: cs(&p.mf_e),
            c_de: cs(&p.mf_de),
            alpha_ratio: range(
                p.mf_e
                    .iter()
                    .chain(&p.mf_de)
                    .flat_map(|m| [m.alpha_lower / m.c_lower, m.alpha_upper / m.c_upper]),
            ),
            f: range(p.f.iter().flatten().copied()),
            guards,
        }
    }
}

impl<const I: usize, const J: usize> Controller for LearningJoints<I, J> {
    fn name(&self) -> &str {
        self.name
    }

    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let (e, de) = (i.e(), i.de());
        let (e, de) = ([e[0], e[1], e[2]], [de[0], de[1], de[2]]);
        let mut out = ControlOutput::default();
        match i.tau_fb {
            // Beside an existing drive: learn from its command and add only
            // the network's torque (τ = τ_fb − τ_NN, Eq. 30 with the drive
            // as the PD).
            Some(fb) => {
                let feedback = core::array::from_fn(|k| Feedback {
                    e: e[k],
                    de: de[k],
                    tau_fb: fb[k],
                    saturated: i.saturated[k],
                });
                let nn = self.joints.step_feedback(feedback, i.dt)?;
                for k in 0..3 {
                    out.tau[k] = -nn[k];
                    out.tau_nn[k] = nn[k];
                }
            }
            // The paper's controller with its own PD, learning frozen while
            // the actuator saturates.
            None => {
                let o = self.joints.step(e, de, i.dt, i.saturated)?;
                for (k, o) in o.iter().enumerate() {
                    out.tau[k] = o.tau;
                    out.tau_pd[k] = o.tau_pd;
                    out.tau_nn[k] = o.tau_nn;
                }
            }
        }
        Ok(out)
    }

    fn reset(&mut self) {
        for c in self.joints.joints_mut() {
            c.reset();
        }
    }

    fn networks(&self) -> Option<[crate::control::controller::NetworkView; 3]> {
        Some(
            self.joints
                .joints()
                .each_ref()
                .map(|c| crate::control::controller::NetworkView::from(c.params())),
        )
    }

    fn learns(&self) -> bool {
        true
    }

    fn learning(&self) -> Option<[JointLearning; 3]> {
        // Each joint's parameters and counters, not a copy of the three
        // controllers: a run that records its samples asks every step.
        let joint = |k: usize| match (self.joints.params(k), self.joints.stats(k)) {
            (Some(p), Some(guards)) => JointLearning::of(&p, *guards),
            _ => JointLearning::default(),
        };
        Some([joint(0), joint(1), joint(2)])
    }
}

/// Builds the learning controller of `kind` with the run-time number of
/// MFs per input of `network` (each in [`it2fnn::MF_COUNTS`]).
pub fn learning_controller(
    kind: Kind,
    network: &NetworkConfig,
) -> Result<Box<dyn Controller>, Error> {
    struct Make(Kind, Config<f64>);
    impl it2fnn::MfGrid for Make {
        type Output = Result<Box<dyn Controller>, Error>;
        fn build<const I: usize, const J: usize>(self) -> Self::Output {
            Ok(Box::new(match self.0 {
                Kind::Type2 => LearningJoints::<I, J>::type2(self.1)?,
                Kind::Type1 => LearningJoints::<I, J>::type1(self.1)?,
            }))
        }
    }
    it2fnn::with_mf_grid(network.mfs_e, network.mfs_de, Make(kind, network.it2fnn))?
}
