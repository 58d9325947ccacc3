#![doc = include_str!("../README.md")]

mod compare;
mod inputs;
mod outputs;
mod overrides;
mod paper;
mod plots;
mod reproduce;
mod retrofit;
mod sweep;

pub use compare::*;
/// How a log is compressed ([`Outputs::log_compression`]).
pub use delta_log::LogCompression;
pub use inputs::*;
pub use outputs::*;
pub use overrides::*;
pub use paper::*;
pub use plots::*;
pub use reproduce::*;
pub use retrofit::*;
pub use sweep::*;
