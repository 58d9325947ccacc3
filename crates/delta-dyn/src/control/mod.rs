//! Controllers: the trait scenarios call, the classical and model-based
//! controllers, the three learning joints, and their description in a run
//! ([`ControllerSpec`]); and banks of any number of joints' controllers
//! for other robots ([`JointBank`], [`FeedbackBank`]).

pub(crate) mod bank;
pub(crate) mod controller;
pub(crate) mod feedback;
pub(crate) mod learning;
pub(crate) mod model_based;
pub(crate) mod spec;

pub use bank::{FeedbackBank, JointBank};
pub use controller::{ControlInput, ControlOutput, Controller, JointLearning, NetworkView};
pub use feedback::{NoTorque, Pd, PdGains, Pid, PidGains};
pub use learning::{LearningJoints, NetworkConfig, learning_controller};
pub use model_based::{ComputedTorque, ComputedTorqueConfig, PdGravity, PdGravityConfig};
pub use spec::{ControllerConfig, ControllerKind, ControllerSpec, Gain};
