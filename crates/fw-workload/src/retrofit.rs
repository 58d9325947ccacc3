//! The retrofit workload: each of the three plants under an existing
//! drive (a PD with its own gains), with a `Slit2fnn<f32, 2, 2>` beside it
//! that learns from the drive's command ([`Slit2fnn::step_feedback`]) and
//! adds its torque, through the simulator's actuator model: a 14-bit
//! encoder read one period late, the rate from its counts through a 1 ms
//! low-pass, a torque limit and a slew limit; the actuator's saturation
//! status of the previous period freezes learning (anti-windup). [`RetrofitLoop::interrupt`] is what the firmware's 1 kHz
//! timer interrupt runs, [`RetrofitLoop::advance`] what the emulated world
//! (the plants, and the motion controller sending setpoints) does between
//! two interrupts; the host runs the same two in turn.

use crate::{DT, Fnv, JOINTS, Joint, Plant, reference};
use it2fnn::{Config, Feedback};

/// Steps of one retrofit run (5 s at 1 kHz).
pub const RETROFIT_STEPS: u32 = 5000;
/// The drive's proportional gain, N·m/rad: a drive tuned on its own, not
/// the network's defaults.
pub const DRIVE_KP: f32 = 60.0;
/// The drive's derivative gain, N·m·s/rad.
pub const DRIVE_KD: f32 = 4.0;
/// The drive's torque limit, N·m: below the start-up transient's 3.2–4 N·m
/// (the loops start at rest on moving references) and near the largest
/// holding torques (about 2.1 N·m), so it binds (with the slew limit, 808
/// of the 15,000 joint periods of a run: the record counts them) and
/// anti-windup is exercised.
pub const DRIVE_LIMIT: f32 = 2.5;
/// Encoder counts per revolution (14 bits, `docs/RETROFIT.md`'s
/// realistic drive).
pub const ENCODER_COUNTS: u32 = 1 << 14;
/// Periods between the encoder's reading and the interrupt that uses it
/// (the measurement latency).
pub const MEASUREMENT_DELAY: usize = 1;
/// Time constant of the rate's low-pass, s (as the simulator's
/// `velocity_filter_s`).
pub const VELOCITY_FILTER_S: f32 = 1e-3;
/// The actuator's slew limit, N·m/s.
pub const SLEW_NM_PER_S: f32 = 2000.0;

/// One drive's command for one joint, what it applies and whether it
/// limited it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveOut {
    /// The drive's own PD command `τ_fb`, N·m.
    pub tau_fb: f32,
    /// The network's torque `τ_NN` (added as `−τ_NN`), N·m.
    pub tau_nn: f32,
    /// The torque applied: `τ_fb − τ_NN` within `±DRIVE_LIMIT` and within
    /// [`SLEW_NM_PER_S`] of the last, N·m.
    pub applied: f32,
    /// Whether the torque or the slew limit changed it.
    pub saturated: bool,
}

/// The three drives with their networks, and the plants they move.
#[derive(Debug, Clone)]
pub struct RetrofitLoop {
    /// The networks beside the drives.
    pub joints: [Joint; JOINTS],
    /// The plants (the emulated world).
    pub plants: [Plant; JOINTS],
    /// The setpoints `(θ_d, θ̇_d)` of the next interrupt, as a motion
    /// controller sends them to the drives (computed outside the
    /// interrupt: `libm`'s `sinf` works in `f64`, which a Cortex-M4F
    /// emulates in software).
    pub setpoints: [(f32, f32); JOINTS],
    /// Per joint, whether the drive limited the torque last period.
    pub saturated: [bool; JOINTS],
    /// The encoder's counts on their way to the interrupt, oldest first
    /// (the measurement latency).
    pub readings: [[i32; JOINTS]; MEASUREMENT_DELAY + 1],
    /// The counts the last interrupt used, and the filtered rates, rad/s.
    pub last_counts: Option<[i32; JOINTS]>,
    /// The filtered rates, rad/s.
    pub rate: [f32; JOINTS],
    /// The last interrupt's outputs.
    pub out: [DriveOut; JOINTS],
    /// Interrupts run.
    pub k: u32,
    /// Joint periods in which the drive limited the torque.
    pub saturated_periods: u32,
}

impl RetrofitLoop {
    /// At rest on the references, networks with the default configuration.
    pub fn new() -> Result<Self, it2fnn::Error> {
        let w = crate::Workload::new()?;
        let ctl = Joint::new(Config::default())?;
        // Until the first reading arrives, the one at rest on the start.
        let first = encoder(&w.plants);
        Ok(Self {
            joints: [ctl.clone(), ctl.clone(), ctl],
            plants: w.plants,
            setpoints: core::array::from_fn(|j| reference(j, 0.0)),
            saturated: [false; JOINTS],
            readings: [first; MEASUREMENT_DELAY + 1],
            last_counts: None,
            rate: [0.0; JOINTS],
            out: [DriveOut::default(); JOINTS],
            k: 0,
            saturated_periods: 0,
        })
    }

    /// What the drive measures now: the counts that arrive, as angles, and
    /// the rates from their differences through the low-pass (0 at the
    /// first period), rad and rad/s.
    pub fn measure(&mut self) -> [(f32, f32); JOINTS] {
        let c = self.readings[0];
        let res = core::f32::consts::TAU / ENCODER_COUNTS as f32;
        if let Some(prev) = self.last_counts {
            let a = DT / (VELOCITY_FILTER_S + DT);
            for j in 0..JOINTS {
                let raw = (c[j] - prev[j]) as f32 * res / DT;
                self.rate[j] += (raw - self.rate[j]) * a;
            }
        }
        self.last_counts = Some(c);
        core::array::from_fn(|j| (c[j] as f32 * res, self.rate[j]))
    }

    /// The torque joint `j`'s actuator applies for `want`, N·m: limited,
    /// then slew-limited from the last applied; and whether either cut it.
    pub fn actuate(&self, j: usize, want: f32) -> (f32, bool) {
        let step = SLEW_NM_PER_S * DT;
        let last = self.out[j].applied;
        let applied = want
            .clamp(-DRIVE_LIMIT, DRIVE_LIMIT)
            .clamp(last - step, last + step);
        (applied, applied != want)
    }

    /// The timer interrupt: measure, run each drive's PD, add the
    /// network's torque, limit, and command the actuators.
    #[inline(never)]
    pub fn interrupt(&mut self) -> Result<(), it2fnn::Error> {
        let measured = self.measure();
        for j in 0..JOINTS {
            let (qd, wd) = self.setpoints[j];
            let (e, de) = (qd - measured[j].0, wd - measured[j].1);
            // The existing drive's loop, untouched.
            let tau_fb = DRIVE_KP * e + DRIVE_KD * de;
            // The network beside it.
            let tau_nn = self.joints[j].step_feedback(
                Feedback {
                    e,
                    de,
                    tau_fb,
                    saturated: self.saturated[j],
                },
                DT,
            )?;
            let want = tau_fb - tau_nn;
            let (applied, saturated) = self.actuate(j, want);
            self.saturated[j] = saturated;
            self.saturated_periods += u32::from(saturated);
            self.out[j] = DriveOut {
                tau_fb,
                tau_nn,
                applied,
                saturated,
            };
        }
        self.k += 1;
        Ok(())
    }

    /// The world between two interrupts: the plants under the applied
    /// torques for one period, the encoder's reading on its way, and the
    /// next setpoints.
    pub fn advance(&mut self) {
        for (p, o) in self.plants.iter_mut().zip(&self.out) {
            p.step(o.applied, DT);
        }
        self.readings.rotate_left(1);
        self.readings[MEASUREMENT_DELAY] = encoder(&self.plants);
        let t = self.k as f32 * DT;
        self.setpoints = core::array::from_fn(|j| reference(j, t));
    }
}

/// The encoder's counts of the plants' angles.
pub fn encoder(plants: &[Plant; JOINTS]) -> [i32; JOINTS] {
    let per = ENCODER_COUNTS as f32 / core::f32::consts::TAU;
    plants.map(|p| libm::floorf(p.theta * per) as i32)
}

/// The record of a retrofit run, line by line as both sides print it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RetrofitLine {
    /// The applied torques at interrupt `k`, as bit patterns.
    Sample {
        /// Interrupt number (from 0).
        k: u32,
        /// Applied torque of each joint (`f32::to_bits`).
        applied: [u32; JOINTS],
    },
    /// The checksum of `τ_fb`, `τ_NN` and the applied torque of every joint
    /// at every interrupt.
    Outputs(u64),
    /// The checksum of every learned parameter at the end.
    Params(u64),
    /// Joint periods the drive limited the torque in.
    Saturated(u32),
    /// The final angles (`f32::to_bits`).
    Theta([u32; JOINTS]),
}

impl core::fmt::Display for RetrofitLine {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RetrofitLine::Sample { k, applied: a } => {
                write!(f, "rsample {k} {:08x} {:08x} {:08x}", a[0], a[1], a[2])
            }
            RetrofitLine::Outputs(h) => write!(f, "routputs {h:016x}"),
            RetrofitLine::Params(h) => write!(f, "rparams {h:016x}"),
            RetrofitLine::Saturated(n) => write!(f, "rsaturated {n}"),
            RetrofitLine::Theta(t) => write!(f, "rtheta {:08x} {:08x} {:08x}", t[0], t[1], t[2]),
        }
    }
}

/// The record's running part: fed after every interrupt, it emits the
/// samples; [`finish`](Self::finish) emits the rest.
#[derive(Debug, Clone, Copy, Default)]
pub struct RetrofitRecord {
    hash: Fnv,
}

impl RetrofitRecord {
    /// Records the interrupt just run by `l` (its number is `l.k − 1`).
    pub fn add(&mut self, l: &RetrofitLoop, mut emit: impl FnMut(RetrofitLine)) {
        for o in &l.out {
            self.hash.add(o.tau_fb);
            self.hash.add(o.tau_nn);
            self.hash.add(o.applied);
        }
        let k = l.k - 1;
        if k % crate::SAMPLE_EVERY == 0 {
            emit(RetrofitLine::Sample {
                k,
                applied: l.out.map(|o| o.applied.to_bits()),
            });
        }
    }

    /// The final lines.
    pub fn finish(&self, l: &RetrofitLoop, mut emit: impl FnMut(RetrofitLine)) {
        emit(RetrofitLine::Outputs(self.hash.0));
        emit(RetrofitLine::Params(crate::params_hash(&l.joints)));
        emit(RetrofitLine::Saturated(l.saturated_periods));
        emit(RetrofitLine::Theta(l.plants.map(|p| p.theta.to_bits())));
    }
}

/// The whole retrofit run on the host, in the firmware's order
/// (interrupt, record, world), every line to `emit`; returns the loop at
/// the end.
pub fn run_retrofit(mut emit: impl FnMut(RetrofitLine)) -> Result<RetrofitLoop, it2fnn::Error> {
    let mut l = RetrofitLoop::new()?;
    let mut rec = RetrofitRecord::default();
    while l.k < RETROFIT_STEPS {
        l.interrupt()?;
        rec.add(&l, &mut emit);
        l.advance();
    }
    rec.finish(&l, emit);
    Ok(l)
}
