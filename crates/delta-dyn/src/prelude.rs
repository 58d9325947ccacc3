//! The types most programs that run the robot name: `use
//! delta_dyn::prelude::*;` gives a run description, its validation and
//! its report, the controllers and trajectories by name, the robot.
//!
//! ```
//! use delta_dyn::prelude::*;
//!
//! let run = RunSpec::preset(Preset::Sim1).validate()?;
//! let report = run.run(&mut NullSink, &Cancel::new())?;
//! assert_eq!(report.controller, ControllerKind::Slit2fnn.name());
//! # Ok::<(), Error>(())
//! ```

pub use crate::Error;
pub use crate::control::{ControllerConfig, ControllerKind, ControllerSpec};
pub use crate::model::{Delta, DeltaParams};
pub use crate::reference::TrajectorySpec;
pub use crate::sim::{Cancel, NullSink, Preset, Recorder, Report, RunSpec, ValidRun};
pub use nalgebra::{Matrix3, Vector3};
