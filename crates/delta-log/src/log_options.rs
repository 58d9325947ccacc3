//! How a run is logged: everything a log needs besides its path and its
//! samples.

use crate::compression::LogCompression;
use delta_dyn::model::Delta;
use std::collections::BTreeMap;

/// How a run is logged: everything an MCAP log needs besides its path and
/// its samples.
///
/// ```no_run
/// use delta_dyn::sim::{Cancel, Preset, RunSpec};
/// use delta_log::{LogCompression, LogOptions, McapSink};
///
/// let run = RunSpec::preset(Preset::Sim3).validate()?;
/// let options = LogOptions {
///     log_rate_hz: Some(100.0),
///     compression: LogCompression::Zstd,
///     ..LogOptions::for_run(&run)
/// };
/// let mut log = McapSink::create("sim3.mcap".as_ref(), options)?;
/// run.run(&mut log, &Cancel::new())?;
/// log.finish()?;
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LogOptions {
    /// The robot of the run (its geometry draws the 3-D scene).
    pub robot: Delta,
    /// The run's control period, s.
    pub dt_s: f64,
    /// Rate of the numeric channels, Hz; None: every control step (the
    /// 3-D scene is logged at up to 50 Hz whatever this is).
    pub log_rate_hz: Option<f64>,
    /// The run's metadata, stored as the log's `run` metadata record
    /// ([`run_metadata`](crate::metadata::run_metadata) gives the description and its source).
    pub metadata: BTreeMap<String, String>,
    /// How the chunks are compressed. Default none.
    pub compression: LogCompression,
    /// Whether the log carries `/measured` (what the controllers saw) and
    /// `/actuator` (its output per step, the disturbance, the saturation):
    /// [`for_run`](Self::for_run) sets it for a run with sensor noise, an
    /// actuator, a drive or a disturbance between the plant and the
    /// controllers.
    pub drive: bool,
}

impl LogOptions {
    /// A log of every step of `run`, uncompressed, without metadata.
    pub fn for_run(run: &delta_dyn::sim::ValidRun) -> Self {
        Self {
            robot: run.robot().clone(),
            dt_s: run.spec().dt_s,
            log_rate_hz: None,
            metadata: BTreeMap::new(),
            compression: LogCompression::default(),
            drive: {
                let s = run.spec();
                s.noise.is_some()
                    || s.actuator.is_some()
                    || s.drive.is_some()
                    || s.events
                        .iter()
                        .any(|e| matches!(e, delta_dyn::sim::Event::Disturbance { .. }))
            },
        }
    }
}
