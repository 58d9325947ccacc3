#![no_std]
#![doc = include_str!("../README.md")]

pub mod device;
mod error;
pub mod message;
pub mod timing;
pub mod wire;

pub use error::LinkError;
