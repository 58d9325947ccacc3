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
mod kind;
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
mod lane_laws;
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
mod lanes;
mod learning;
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
mod lockstep;
pub mod membership;
mod network;
#[cfg(all(feature = "simd", target_arch = "x86_64"))]
mod packed;
mod real;
#[cfg(feature = "serde")]
mod serde_arrays;
#[cfg(test)]
mod test_cases;

pub use config::{Config, F_MAX_DEFAULT, Guards};
pub use controller::{Feedback, MAX_DT_S, Output, Slit2fnn, Snapshot, check_dt};
pub use error::Error;
pub use firing::Layers;
pub use grid::{MF_COUNTS, MfGrid, check_mf_grid, with_mf_grid};
pub use joints::{Joints, LANES, lane_chunks};
pub use kind::Kind;
pub use learning::{GuardStats, c_rate, smooth_sign};
pub use membership::TrapezoidIt2;
pub use network::Params;
pub use real::Real;
