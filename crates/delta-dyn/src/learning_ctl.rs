//! The adapter that runs one `it2fnn::Slit2fnn` per joint (Fig. 6: three
//! identical controllers, one per active joint).

use crate::controller::{ControlInput, ControlOutput, Controller, JointLearning};
use crate::error::Error;
use it2fnn::{Config, Kind, Slit2fnn};

/// Three SLIT2FNN joint controllers (or their type-1 counterparts), `I × J`
/// rules each, `f64`.
#[derive(Debug, Clone)]
pub struct LearningJoints<const I: usize = 2, const J: usize = 2> {
    joints: [Slit2fnn<f64, I, J>; 3],
    name: &'static str,
}

impl<const I: usize, const J: usize> LearningJoints<I, J> {
    /// Three type-2 SLIT2FNN joints with the same configuration.
    pub fn type2(config: Config<f64>) -> Result<Self, Error> {
        let c = Slit2fnn::new(config)?;
        Ok(Self {
            joints: [c.clone(), c.clone(), c],
            name: "slit2fnn",
        })
    }

    /// Three type-1 joints (the FOU collapsed) with the same configuration.
    pub fn type1(config: Config<f64>) -> Result<Self, Error> {
        let c = Slit2fnn::new_type1(config)?;
        Ok(Self {
            joints: [c.clone(), c.clone(), c],
            name: "t1fnn",
        })
    }

    /// The joint controllers.
    pub fn joints(&self) -> &[Slit2fnn<f64, I, J>; 3] {
        &self.joints
    }

    /// The joint controllers, to freeze, restore or inspect.
    pub fn joints_mut(&mut self) -> &mut [Slit2fnn<f64, I, J>; 3] {
        &mut self.joints
    }

    /// Type-2 or type-1.
    pub fn kind(&self) -> Kind {
        self.joints[0].kind()
    }
}

fn range(it: impl Iterator<Item = f64>) -> [f64; 2] {
    it.fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], v| {
        [lo.min(v), hi.max(v)]
    })
}

impl<const I: usize, const J: usize> Controller for LearningJoints<I, J> {
    fn name(&self) -> &str {
        self.name
    }

    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let (e, de) = (i.e(), i.de());
        let mut out = ControlOutput::default();
        for (k, c) in self.joints.iter_mut().enumerate() {
            let o = c.step(e[k], de[k], i.dt)?;
            out.tau[k] = o.tau;
            out.tau_pd[k] = o.tau_pd;
            out.tau_nn[k] = o.tau_nn;
        }
        Ok(out)
    }

    fn reset(&mut self) {
        for c in &mut self.joints {
            c.reset();
        }
    }

    fn learning(&self) -> Option<[JointLearning; 3]> {
        Some(self.joints.each_ref().map(|c| {
            let p = c.params();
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
                guards: *c.stats(),
            }
        }))
    }
}

/// Builds the learning controller for a run-time number of MFs per input
/// (each in [`it2fnn::MF_COUNTS`]), as the CLI and Python need.
pub fn learning_controller(
    kind: Kind,
    mfs_e: usize,
    mfs_de: usize,
    config: Config<f64>,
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
    it2fnn::with_mf_grid(mfs_e, mfs_de, Make(kind, config))?
}
