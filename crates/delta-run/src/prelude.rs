//! The types a front end names to run something: `use
//! delta_run::prelude::*;`.

pub use crate::compare::Comparison;
pub use crate::options::{OPTIONS, RunOption, Value};
pub use crate::outputs::{Job, Outcome, Outputs, run};
pub use crate::overrides::{Base, RunOverrides};
pub use crate::sweep::{Axis, SweepPlan, run_sweep};
