//! Runs: the description ([`RunSpec`]), its one validation
//! ([`ValidRun`]; a batch's runs share their workspace walk through
//! [`WorkspaceChecks`]), the closed loop, where samples go ([`Sink`]),
//! metrics, sensor noise, the actuator and drive around the plant,
//! cancellation and the [`Report`].

mod actuator;
mod cancel;
mod metrics;
mod noise;
mod report;
mod run;
mod sink;
mod spec;
mod workspace_checks;

pub use actuator::*;
pub use cancel::*;
pub use metrics::*;
pub use noise::*;
pub use report::*;
pub use run::*;
pub use sink::*;
pub use spec::*;
pub use workspace_checks::*;
