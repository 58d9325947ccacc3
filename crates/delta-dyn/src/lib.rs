#![doc = include_str!("../README.md")]

mod controller;
mod dynamics;
mod error;
mod integrator;
mod kinematics;
mod learning_ctl;
mod metrics;
mod noise;
mod params;
mod pick_place;
mod reproduce;
mod scenario;
mod setup;
mod sink;
mod trajectory;
mod waypoints;

pub use controller::*;
pub use dynamics::*;
pub use error::*;
pub use integrator::*;
pub use kinematics::*;
pub use learning_ctl::*;
pub use metrics::*;
pub use noise::*;
pub use params::*;
pub use pick_place::*;
pub use reproduce::*;
pub use scenario::*;
pub use setup::*;
pub use sink::*;
pub use trajectory::*;
pub use waypoints::*;

pub use nalgebra::{Matrix3, Vector3};
