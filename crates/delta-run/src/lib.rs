#![doc = include_str!("../README.md")]
//!
//! [`RunSpec`]: delta_dyn::sim::RunSpec
//! [`Cancel`]: delta_dyn::sim::Cancel
//! [`RunOverrides`]: overrides::RunOverrides
//! [`run`]: outputs::run
//! [`Job`]: outputs::Job
//! [`Comparison`]: compare::Comparison
//! [`SweepPlan`]: sweep::SweepPlan
//! [`run_sweep`]: sweep::run_sweep
//! [`reproduce`]: reproduce::reproduce
//! [`PAPER_SIM1_PD`]: paper::PAPER_SIM1_PD

pub mod compare;
pub mod options;
pub mod outcome;
pub mod outputs;
pub mod overrides;
pub mod paper;
pub mod pil;
pub mod plots;
pub mod prelude;
pub mod reproduce;
pub mod retrofit;
pub mod sweep;
pub mod units;
