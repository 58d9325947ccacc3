#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![doc = include_str!("../README.md")]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("it2fnn needs its `std` feature (default) or, for no_std, `libm`");

mod config;
mod controller;
mod error;
mod firing;
mod grid;
mod joints;
#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod lanes;
mod learning;
#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod lockstep;
pub mod membership;
mod network;
mod real;
#[cfg(feature = "serde")]
mod serde_arrays;
#[cfg(test)]
mod test_cases;

pub use config::*;
pub use controller::*;
pub use error::*;
pub use firing::*;
pub use grid::*;
pub use joints::*;
pub use learning::*;
pub use membership::TrapezoidIt2;
pub use network::*;
pub use real::Real;
