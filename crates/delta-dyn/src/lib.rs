#![doc = include_str!("../README.md")]
//!
//! [`DeltaParams`]: model::DeltaParams
//! [`Delta`]: model::Delta
//! [`Integrator`]: model::Integrator
//! [`Trajectory`]: reference::Trajectory
//! [`Circle`]: reference::Circle
//! [`PickPlace`]: reference::PickPlace
//! [`Waypoints`]: reference::Waypoints
//! [`TrajectorySpec`]: reference::TrajectorySpec
//! [`Controller`]: control::Controller
//! [`Pd`]: control::Pd
//! [`Pid`]: control::Pid
//! [`PdGravity`]: control::PdGravity
//! [`ComputedTorque`]: control::ComputedTorque
//! [`LearningJoints`]: control::LearningJoints
//! [`ControllerSpec`]: control::ControllerSpec
//! [`RunSpec`]: sim::RunSpec
//! [`RunSpec::preset`]: sim::RunSpec::preset
//! [`ValidRun`]: sim::ValidRun
//! [`ValidRun::run_with`]: sim::ValidRun::run_with
//! [`Sink`]: sim::Sink
//! [`Metrics`]: sim::Metrics
//! [`Noise`]: sim::Noise
//! [`Cancel`]: sim::Cancel
//! [`Report`]: sim::Report
//! [`WorkspaceChecks`]: sim::WorkspaceChecks
//! [`Error`]: Error

pub mod control;
pub mod error;
pub mod input;
pub mod model;
pub mod prelude;
pub mod reference;
pub mod sim;

pub use error::Error;
pub use nalgebra::{Matrix3, Vector3};
