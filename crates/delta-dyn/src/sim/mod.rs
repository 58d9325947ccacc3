//! Runs: the description ([`RunSpec`]), its one validation
//! ([`ValidRun`]), the closed loop, where samples go ([`Sink`]), metrics,
//! sensor noise, cancellation and the [`Report`].

mod cancel;
mod metrics;
mod noise;
mod report;
mod run;
mod sink;
mod spec;

pub use cancel::*;
pub use metrics::*;
pub use noise::*;
pub use report::*;
pub use run::*;
pub use sink::*;
pub use spec::*;
