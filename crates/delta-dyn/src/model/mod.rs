//! The robot: parameters, kinematics, Codourey's dynamics, integrators,
//! the MuJoCo export.

mod dynamics;
mod integrator;
mod kinematics;
mod mjcf;
mod params;
mod trig;

pub use dynamics::*;
pub use integrator::*;
pub use kinematics::*;
pub use mjcf::*;
pub use params::*;
pub use trig::*;
