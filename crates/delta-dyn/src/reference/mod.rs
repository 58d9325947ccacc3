//! References of the tool-centre point: the trajectory trait and joint
//! references, the paper's circle and helix, pick-and-place, waypoints, and
//! their description in a run ([`TrajectorySpec`]).

mod circle;
mod pick_place;
mod spec;
mod trajectory;
mod waypoints;

pub use circle::*;
pub use pick_place::*;
pub use spec::*;
pub use trajectory::*;
pub use waypoints::*;
