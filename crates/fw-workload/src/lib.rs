//! The workload of the firmware check: three `Slit2fnn<f32, 2, 2>` joint
//! controllers, each closing the loop on a gravity-loaded pendulum simulated
//! in `f32`, over a fixed number of 1 kHz control steps.
//!
//! Every operation is an IEEE-754 basic operation or a `libm` function
//! (the same Rust code on every target), so the firmware on a Cortex-M4F and
//! the host compute the same bits. The record ([`Line`]s) they both print is
//! compared line by line by `tests/test_qemu.rs`.
//!
//! [`RetrofitLoop`] is the second workload: the same plants under an existing
//! drive's PD with SLIT2FNN beside it, through an encoder, a measurement
//! latency, a torque and a slew limit, as a 1 kHz timer interrupt runs it.
#![no_std]

mod retrofit;
pub use retrofit::{
    DRIVE_KD, DRIVE_KP, DRIVE_LIMIT, DriveOut, ENCODER_COUNTS, MEASUREMENT_DELAY, RETROFIT_STEPS,
    RetrofitLine, RetrofitLoop, RetrofitRecord, SLEW_NM_PER_S, VELOCITY_FILTER_S, encoder,
    run_retrofit,
};

use it2fnn::{Config, Output, Slit2fnn};

/// Number of joint controllers.
pub const JOINTS: usize = 3;
/// Control steps of one run (5 s at 1 kHz).
pub const STEPS: u32 = 5000;
/// A sample of the torques is recorded every this many steps.
pub const SAMPLE_EVERY: u32 = 250;
/// Control period, s.
pub const DT: f32 = 1e-3;

/// One joint's controller type.
pub type Joint = Slit2fnn<f32, 2, 2>;

/// A 1-DOF gravity-loaded arm, `m l² θ̈ = τ − m g l sin θ − b θ̇`, stepped by
/// semi-implicit Euler in `f32` (SI units).
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    /// Mass, kg.
    pub m: f32,
    /// Length, m.
    pub l: f32,
    /// Viscous friction, N·m·s/rad.
    pub b: f32,
    /// Angle, rad.
    pub theta: f32,
    /// Rate, rad/s.
    pub omega: f32,
}

impl Plant {
    /// One step of `dt` seconds under the torque `tau` (N·m), held.
    pub fn step(&mut self, tau: f32, dt: f32) {
        let g = 9.81f32;
        let acc = (tau - self.m * g * self.l * libm::sinf(self.theta) - self.b * self.omega)
            / (self.m * self.l * self.l);
        self.omega += dt * acc;
        self.theta += dt * self.omega;
    }
}

/// Joint `j`'s reference at time `t` (s): `θ_d = a + b sin(ω t)` rad and its
/// rate, with different `a`, `b`, `ω` per joint.
pub fn reference(j: usize, t: f32) -> (f32, f32) {
    let (a, b, w) = [(0.5f32, 0.3f32, 3.0f32), (0.2, 0.4, 2.0), (-0.3, 0.25, 4.0)][j % JOINTS];
    (a + b * libm::sinf(w * t), b * w * libm::cosf(w * t))
}

/// The three loops.
#[derive(Debug, Clone)]
pub struct Workload {
    /// The joint controllers.
    pub joints: [Joint; JOINTS],
    /// The plants they control.
    pub plants: [Plant; JOINTS],
    /// Steps taken.
    pub k: u32,
}

impl Workload {
    /// All three loops at rest on their references, with the default
    /// controller configuration.
    pub fn new() -> Result<Self, it2fnn::Error> {
        let ctl = Joint::new(Config::default())?;
        let plant = |j: usize, m: f32, l: f32| Plant {
            m,
            l,
            b: 0.1,
            theta: reference(j, 0.0).0,
            omega: 0.0,
        };
        Ok(Self {
            joints: [ctl.clone(), ctl.clone(), ctl],
            plants: [plant(0, 1.0, 0.3), plant(1, 1.5, 0.25), plant(2, 0.8, 0.35)],
            k: 0,
        })
    }

    /// The controllers' inputs `(e, ė)` at the current step.
    pub fn errors(&self) -> [(f32, f32); JOINTS] {
        let t = self.k as f32 * DT;
        core::array::from_fn(|j| {
            let (qd, wd) = reference(j, t);
            (qd - self.plants[j].theta, wd - self.plants[j].omega)
        })
    }

    /// Applies the controllers' torques to the plants and advances time.
    pub fn advance(&mut self, out: &[Output<f32>; JOINTS]) {
        for (p, o) in self.plants.iter_mut().zip(out) {
            p.step(o.tau, DT);
        }
        self.k += 1;
    }
}

/// One control step of all joints: the code the firmware times.
#[inline(never)]
pub fn step_joints(
    joints: &mut [Joint; JOINTS],
    x: &[(f32, f32); JOINTS],
) -> Result<[Output<f32>; JOINTS], it2fnn::Error> {
    let mut out = [Output::default(); JOINTS];
    for ((c, &(e, de)), o) in joints.iter_mut().zip(x).zip(out.iter_mut()) {
        *o = c.step(e, de, DT)?;
    }
    Ok(out)
}

/// FNV-1a, 64 bits: a running checksum of bit patterns.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Mixes in the bit pattern of `x`.
    pub fn add(&mut self, x: f32) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// A record line: what both sides print and compare.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Line {
    /// The torques τ of the three joints at step `k`, as bit patterns.
    Sample {
        /// Step number.
        k: u32,
        /// `τ` of each joint (`f32::to_bits`).
        tau: [u32; JOINTS],
    },
    /// The checksum of τ, τ_PD and τ_NN of every joint at every step.
    Outputs(u64),
    /// The checksum of every learned parameter of every joint at the end.
    Params(u64),
    /// The final angle of each joint (`f32::to_bits`).
    Theta([u32; JOINTS]),
}

/// The checksum of every learned parameter of the joints.
pub fn params_hash(joints: &[Joint; JOINTS]) -> u64 {
    let mut h = Fnv::default();
    for c in joints {
        let p = c.params();
        for m in p.mf_e.iter().chain(&p.mf_de) {
            for x in [m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper] {
                h.add(x);
            }
        }
        for &f in p.f.iter().flatten() {
            h.add(f);
        }
        h.add(p.q);
    }
    h.0
}

/// Runs the whole workload, handing every record line to `emit`, and
/// timing each `step_joints` call with `timer` (a free-running counter
/// read before and after; pass `|| 0` where nothing is timed). Returns the
/// sum of the timed intervals.
pub fn run(
    mut emit: impl FnMut(Line),
    mut timer: impl FnMut() -> u32,
    mut elapsed: impl FnMut(u32, u32) -> u32,
) -> Result<u64, it2fnn::Error> {
    let mut w = Workload::new()?;
    let mut h = Fnv::default();
    let mut total = 0u64;
    while w.k < STEPS {
        let x = w.errors();
        let t0 = timer();
        let out = step_joints(&mut w.joints, &x)?;
        let t1 = timer();
        total += u64::from(elapsed(t0, t1));
        for o in &out {
            h.add(o.tau);
            h.add(o.tau_pd);
            h.add(o.tau_nn);
        }
        if w.k % SAMPLE_EVERY == 0 {
            emit(Line::Sample {
                k: w.k,
                tau: out.map(|o| o.tau.to_bits()),
            });
        }
        w.advance(&out);
    }
    emit(Line::Outputs(h.0));
    emit(Line::Params(params_hash(&w.joints)));
    emit(Line::Theta(w.plants.map(|p| p.theta.to_bits())));
    Ok(total)
}

impl core::fmt::Display for Line {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Line::Sample { k, tau } => {
                write!(f, "sample {k} {:08x} {:08x} {:08x}", tau[0], tau[1], tau[2])
            }
            Line::Outputs(h) => write!(f, "outputs {h:016x}"),
            Line::Params(h) => write!(f, "params {h:016x}"),
            Line::Theta(t) => write!(f, "theta {:08x} {:08x} {:08x}", t[0], t[1], t[2]),
        }
    }
}
