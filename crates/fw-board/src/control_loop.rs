//! The control loop of the joint controllers' firmware, independent of the
//! board: each period it reads the encoders, turns counts into angles and
//! filtered rates, steps the three SLIT2FNN controllers
//! ([`pil_link::device::Controllers`], the code the processor-in-the-loop
//! board runs), limits the torques and writes them, the limit's status
//! freezing learning the next period.

use crate::board::{Encoders, PeriodicTimer, Setpoints, TorqueOutputs};
use pil_link::device::Controllers;
use pil_link::message::{Hello, JOINTS, Measure, Torque};

/// What the loop needs to know of the hardware.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardConfig {
    /// Encoder counts per joint revolution (after the gear). Range: ≥ 4.
    pub counts_per_rev: u32,
    /// Each joint's angle at count 0, rad (where the encoder was zeroed).
    pub zero_rad: [f32; JOINTS],
    /// Time constant of the rate's first-order low-pass, s; 0: the raw
    /// difference of counts. Range: [0, 1].
    pub velocity_filter_s: f32,
    /// The torque limit of each joint's output, N·m. Range: > 0.
    pub torque_limit_nm: f32,
}

impl Default for BoardConfig {
    /// A 2¹⁴-count encoder zeroed at angle 0, a 1 ms rate filter and a
    /// 7 N·m limit (`docs/RETROFIT.md`'s realistic drive).
    fn default() -> Self {
        Self {
            counts_per_rev: 1 << 14,
            zero_rad: [0.0; JOINTS],
            velocity_filter_s: 1e-3,
            torque_limit_nm: 7.0,
        }
    }
}

/// What a loop cannot be made with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConfigError {
    /// A [`BoardConfig`] field outside its range, by name.
    Field(&'static str),
    /// The controllers' configuration or `dt` refused.
    Controller(it2fnn::Error),
}

/// What stops the loop: the board's errors (`E` the encoders', `T` the
/// outputs', `P` the timer's) or the controllers'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopError<E, T, P = core::convert::Infallible> {
    /// Reading the encoders failed; nothing was written this period.
    Encoders(E),
    /// Writing the torques failed.
    Outputs(T),
    /// The timer failed.
    Timer(P),
    /// A controller refused its configuration or a step; nothing was
    /// written this period.
    Controller(it2fnn::Error),
}

/// What [`ControlLoop::run`] stops with, for the board's encoders `E`,
/// outputs `T` and timer `P`.
pub type RunError<E, T, P> =
    LoopError<<E as Encoders>::Error, <T as TorqueOutputs>::Error, <P as PeriodicTimer>::Error>;

/// The loop's state: the controllers and what it keeps between periods.
#[derive(Debug, Clone)]
pub struct ControlLoop {
    ctl: Controllers,
    cfg: BoardConfig,
    dt: f32,
    rad_per_count: f32,
    last: Option<[i32; JOINTS]>,
    rate: [f32; JOINTS],
    saturated: [bool; JOINTS],
    /// Periods run.
    pub k: u32,
}

impl ControlLoop {
    /// The loop for the controllers `hello` describes on the board `cfg`.
    pub fn new(hello: &Hello, cfg: BoardConfig) -> Result<Self, ConfigError> {
        if cfg.counts_per_rev < 4 {
            return Err(ConfigError::Field("counts_per_rev"));
        }
        if !(cfg.velocity_filter_s >= 0.0 && cfg.velocity_filter_s <= 1.0) {
            return Err(ConfigError::Field("velocity_filter_s"));
        }
        if !(cfg.torque_limit_nm > 0.0 && cfg.torque_limit_nm.is_finite()) {
            return Err(ConfigError::Field("torque_limit_nm"));
        }
        if !cfg.zero_rad.iter().all(|z| z.is_finite()) {
            return Err(ConfigError::Field("zero_rad"));
        }
        Ok(Self {
            ctl: Controllers::new(hello).map_err(ConfigError::Controller)?,
            cfg,
            dt: hello.dt,
            rad_per_count: core::f32::consts::TAU / cfg.counts_per_rev as f32,
            last: None,
            rate: [0.0; JOINTS],
            saturated: [false; JOINTS],
            k: 0,
        })
    }

    /// The controllers.
    pub fn controllers(&self) -> &Controllers {
        &self.ctl
    }

    /// The angle and rate of counts `c`, the rate through the filter
    /// (0 at the first period: no difference yet).
    fn measure(&mut self, c: [i32; JOINTS]) -> ([f32; JOINTS], [f32; JOINTS]) {
        let q = core::array::from_fn(|j| c[j] as f32 * self.rad_per_count + self.cfg.zero_rad[j]);
        if let Some(prev) = self.last {
            let a = self.dt / (self.cfg.velocity_filter_s + self.dt);
            for j in 0..JOINTS {
                // Wrapping: a 32-bit count rolls over in the far future,
                // and the difference stays right across it.
                let raw = c[j].wrapping_sub(prev[j]) as f32 * self.rad_per_count / self.dt;
                self.rate[j] += (raw - self.rate[j]) * a;
            }
        }
        self.last = Some(c);
        (q, self.rate)
    }

    /// One control period with `setpoints`: read, step, limit, write.
    /// Returns the torques (`tau` as written, within the limit).
    pub fn step<E: Encoders, T: TorqueOutputs>(
        &mut self,
        encoders: &mut E,
        outputs: &mut T,
        setpoints: [(f32, f32); JOINTS],
    ) -> Result<Torque, LoopError<E::Error, T::Error>> {
        let counts = encoders.counts().map_err(LoopError::Encoders)?;
        let (q, qd) = self.measure(counts);
        let m = Measure {
            e: core::array::from_fn(|j| setpoints[j].0 - q[j]),
            de: core::array::from_fn(|j| setpoints[j].1 - qd[j]),
            saturated: self.saturated,
            tau_fb: None,
        };
        let mut t = self.ctl.step(&m).map_err(LoopError::Controller)?;
        let l = self.cfg.torque_limit_nm;
        for j in 0..JOINTS {
            let limited = t.tau[j].clamp(-l, l);
            self.saturated[j] = limited != t.tau[j];
            t.tau[j] = limited;
        }
        outputs.set_torques(&t.tau).map_err(LoopError::Outputs)?;
        self.k += 1;
        Ok(t)
    }

    /// Runs the loop: each period waits for the timer, then
    /// [`step`](Self::step)s with `setpoints`; `periods` of them, or for
    /// ever with `None`.
    pub fn run<E: Encoders, T: TorqueOutputs, P: PeriodicTimer, S: Setpoints>(
        &mut self,
        encoders: &mut E,
        outputs: &mut T,
        timer: &mut P,
        setpoints: &mut S,
        periods: Option<u32>,
    ) -> Result<(), RunError<E, T, P>> {
        while periods.is_none_or(|n| self.k < n) {
            nb::block!(timer.wait()).map_err(LoopError::Timer)?;
            let sp = setpoints.setpoints(self.k);
            self.step(encoders, outputs, sp).map_err(|e| match e {
                LoopError::Encoders(e) => LoopError::Encoders(e),
                LoopError::Outputs(e) => LoopError::Outputs(e),
                LoopError::Controller(e) => LoopError::Controller(e),
            })?;
        }
        Ok(())
    }
}
