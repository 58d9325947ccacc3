//! Runs: the description ([`RunSpec`]), its checks and its one validation
//! ([`ValidRun`]; a batch's runs share their workspace walk through
//! [`WorkspaceChecks`]), the closed loop ([`Stepper`]), where samples go
//! ([`Sink`]), metrics, sensor noise, the actuator and the drive around the
//! plant, cancellation and the [`Report`]; and [`JointLoop`], the control
//! periods of any robot's joints for a simulator that steps its own plant.

pub(crate) mod actuator;
pub(crate) mod cancel;
pub(crate) mod check;
pub(crate) mod drive;
pub(crate) mod joint_loop;
pub(crate) mod metrics;
pub(crate) mod noise;
pub(crate) mod report;
pub(crate) mod run;
pub(crate) mod sink;
pub(crate) mod spec;
pub(crate) mod stepper;
pub(crate) mod valid;
pub(crate) mod workspace_checks;

pub use actuator::{Actuator, ActuatorStats};
pub use cancel::Cancel;
pub use check::{MAX_PLANT_STEPS, MAX_STEPS, MAX_SUBSTEPS};
pub use drive::Drive;
pub use joint_loop::{Gears, JointControl, JointLoop, JointRecord, MAX_COMMAND};
pub use metrics::{
    JointTakeover, Metrics, MetricsAccumulator, Rmse, TAKEOVER_FILTER_S, Takeover, metrics_of,
};
pub use noise::Gaussian;
pub use report::Report;
pub use sink::{ActuatorSample, NullSink, Recorder, Sample, Sink, Tee};
pub use spec::{Event, Noise, Preset, RunSpec};
pub use stepper::Stepper;
pub use valid::{MAX_KEPT_REFERENCES, ValidRun};
pub use workspace_checks::WorkspaceChecks;
