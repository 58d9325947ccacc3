//! The robot: parameters, kinematics, Codourey's dynamics, integrators.

mod dynamics;
mod integrator;
mod kinematics;
mod params;

pub use dynamics::*;
pub use integrator::*;
pub use kinematics::*;
pub use params::*;
