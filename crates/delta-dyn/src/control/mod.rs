//! Controllers: the trait scenarios call, the classical and model-based
//! controllers, the three learning joints, and their description in a run
//! ([`ControllerSpec`]).

mod controller;
mod feedback;
mod learning;
mod model_based;
mod spec;

pub use controller::*;
pub use feedback::*;
pub use learning::*;
pub use model_based::*;
pub use spec::*;
