#![no_std]
#![doc = include_str!("../README.md")]

pub mod board;
mod control_loop;

pub use control_loop::{BoardConfig, ConfigError, ControlLoop, LoopError, RunError};
