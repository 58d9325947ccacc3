//! The robot: parameters, kinematics, Codourey's dynamics, integrators,
//! the MuJoCo export.

mod dynamics;
mod integrator;
mod kinematics;
mod mjcf;
mod params;

pub use dynamics::*;
pub use integrator::*;
pub use kinematics::*;
pub use mjcf::*;
pub use params::*;
