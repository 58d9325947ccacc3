//! Where a run's time series go: a `Sink` receives one `Sample` per control
//! step, so a caller can stream to a file or collect into arrays.

use crate::control::controller::JointLearning;
use crate::error::Error;
use nalgebra::Vector3;

/// One control step of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Joint angles (true, not measured), rad.
    pub q: Vector3<f64>,
    /// Joint reference, rad.
    pub q_ref: Vector3<f64>,
    /// Joint rates, rad/s.
    pub qd: Vector3<f64>,
    /// Joint rate reference, rad/s.
    pub qd_ref: Vector3<f64>,
    /// Tool-centre point, m.
    pub x: Vector3<f64>,
    /// Its reference, m.
    pub x_ref: Vector3<f64>,
    /// The torque on the plant at the step's start (its first drive tick):
    /// the actuator's output plus any disturbance, N·m.
    pub tau: Vector3<f64>,
    /// The controller's PD part, N·m.
    pub tau_pd: Vector3<f64>,
    /// The controller's learned (or model) part, N·m.
    pub tau_nn: Vector3<f64>,
    /// Payload on the platform, kg.
    pub payload_kg: f64,
    /// Index of the active controller (0, or 1 after a switch).
    pub controller: usize,
    /// Learning state per joint, if the active controller learns.
    pub learning: Option<[JointLearning; 3]>,
    /// What the sensors gave and the actuator did during the step.
    pub actuator: ActuatorSample,
}

/// What the sensors gave the controllers and what the actuator did during
/// one control step, drive tick by drive tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorSample {
    /// The joint angles the controllers saw at the step's start (with the
    /// sensor noise, the encoder and the measurement latency), rad.
    pub q_measured: Vector3<f64>,
    /// The joint rates they saw, rad/s.
    pub qd_measured: Vector3<f64>,
    /// The actuator's output over the step's drive ticks (limits and slew
    /// applied, disturbances not added): the smallest, N·m.
    pub tau_min: Vector3<f64>,
    /// The largest, N·m.
    pub tau_max: Vector3<f64>,
    /// The mean, N·m.
    pub tau_mean: Vector3<f64>,
    /// The disturbance torque at the step's start, N·m.
    pub disturbance: Vector3<f64>,
    /// Per joint, whether the actuator limited the torque in some drive
    /// tick of the step.
    pub saturated: [bool; 3],
}

/// Receives every sample of a run.
pub trait Sink {
    /// Records one sample. An error stops the run and is returned by it.
    fn record(&mut self, sample: &Sample) -> Result<(), Error>;

    /// Whether the sink reads [`Sample::learning`]'s values (default yes).
    /// A run computes them (24 divisions a step for SLIT2FNN) only for a
    /// sink that does; for one that does not, a learning controller's
    /// samples carry zeros (`Some`, so that whether a network runs is
    /// still known).
    fn reads_learning(&self) -> bool {
        true
    }

    /// Completes what the sink writes (for a file: flush and rename it into
    /// place), once its run has succeeded; its error is the caller's to
    /// report. A sink dropped without `finish` must leave nothing
    /// half-written. The default does nothing.
    fn finish(&mut self) -> Result<(), Error> {
        Ok(())
    }
}

/// A sink that drops everything (metrics only).
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl Sink for NullSink {
    fn record(&mut self, _: &Sample) -> Result<(), Error> {
        Ok(())
    }

    fn reads_learning(&self) -> bool {
        false
    }
}

/// A sink that keeps every `every`-th sample in memory, at most
/// [`at_most`](Self::at_most) of them.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// The samples kept.
    pub samples: Vec<Sample>,
    every: usize,
    seen: usize,
    /// At most this many kept (0: no bound).
    max: usize,
}

impl Recorder {
    /// Keeps every sample.
    pub fn new() -> Self {
        Self::every(1)
    }

    /// Keeps one sample in `n` (n ≥ 1), starting with the first.
    pub fn every(n: usize) -> Self {
        Self {
            samples: Vec::new(),
            every: n.max(1),
            seen: 0,
            max: 0,
        }
    }

    /// Keeps at most `max` samples (≥ 2) however long the run: when full,
    /// every other sample kept is dropped and one in twice as many is kept
    /// from then on, so that the samples stay evenly spaced over the whole
    /// run (for figures, whose width bounds what they can show).
    pub fn at_most(mut self, max: usize) -> Self {
        self.max = max.max(2);
        self
    }
}

impl Sink for Recorder {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        if self.seen % self.every == 0 {
            if self.max > 0 && self.samples.len() >= self.max {
                // Keep the samples at multiples of the doubled period.
                let mut k = 0;
                self.samples.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.every *= 2;
            }
            if self.seen % self.every == 0 {
                self.samples.push(*s);
            }
        }
        self.seen += 1;
        Ok(())
    }
}

/// Sends every sample to several sinks, in order (e.g. a log and a
/// recorder). `S` is `dyn Sink` or, for sinks that cross threads,
/// `dyn Sink + Send`.
pub struct Tee<'a, S: ?Sized + Sink = dyn Sink>(pub Vec<&'a mut S>);

impl<S: ?Sized + Sink> Sink for Tee<'_, S> {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        self.0.iter_mut().try_for_each(|k| k.record(s))
    }

    fn finish(&mut self) -> Result<(), Error> {
        self.0.iter_mut().try_for_each(|k| k.finish())
    }

    fn reads_learning(&self) -> bool {
        self.0.iter().any(|k| k.reads_learning())
    }
}
