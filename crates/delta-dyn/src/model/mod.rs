//! The robot: parameters, kinematics, Codourey's dynamics, integrators,
//! the MuJoCo export.

pub(crate) mod dynamics;
pub(crate) mod integrator;
pub(crate) mod kinematics;
pub(crate) mod mjcf;
pub(crate) mod params;
pub(crate) mod trig;

pub use dynamics::{DynTerms, check_payload};
pub use integrator::{Integrator, State};
pub use kinematics::{Delta, KinState};
pub use mjcf::MJCF_TIMESTEP_S;
pub use params::{DeltaParams, HOME};
pub use trig::sin_cos3;
