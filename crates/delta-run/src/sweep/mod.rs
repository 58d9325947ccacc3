//! Sweeps: a grid or a seeded Monte Carlo over the options that have a
//! sweep axis ([`crate::options::SweepAxis`]), expanded into run
//! descriptions ([`plan`]), run in parallel through the one run function
//! ([`run`]), one row per run written as soon as it finishes ([`rows`]).

pub mod plan;
pub mod rows;
pub mod run;

pub use plan::{
    Axis, EmittedRun, MAX_SWEEP_RUNS, SweepAxes, SweepPlan, SweepPoint, SweepRun, SweepValues,
};
pub use rows::{Row, RowFormat, row_fields, write_rows, write_rows_to};
pub use run::{CHUNK, SweepOut, SweepSummary, run_plan_to, run_sweep, run_sweep_to, sweep_row};
