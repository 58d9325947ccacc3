#![doc = include_str!("../README.md")]

mod control;
mod error;
mod model;
mod reference;
mod sim;

pub use control::*;
pub use error::*;
pub use model::*;
pub use reference::*;
pub use sim::*;

pub use nalgebra::{Matrix3, Vector3};
