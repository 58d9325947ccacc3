//! References of the tool-centre point: the trajectory trait and joint
//! references, the paper's circle and helix, pick-and-place, waypoints, and
//! their description in a run ([`TrajectorySpec`]).

pub(crate) mod circle;
pub(crate) mod pick_place;
pub(crate) mod spec;
pub(crate) mod trajectory;
pub(crate) mod waypoints;

pub use circle::Circle;
pub use pick_place::PickPlace;
pub use spec::TrajectorySpec;
pub use trajectory::{
    JointRef, Pose, Trajectory, check_workspace, joint_reference, workspace_references,
};
pub use waypoints::{MAX_WAYPOINTS, Waypoints, check_points};
