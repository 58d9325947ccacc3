//! The messages of a processor-in-the-loop run, each one frame's payload
//! (little-endian, `f32` as its bits):
//!
//! | kind | from | payload |
//! |---|---|---|
//! | [`Hello`] | host | the controllers' configuration and `dt` |
//! | [`Ready`] | board | its core clock and control period in timer ticks |
//! | [`Measure`] | host | one period's `e`, `ė`, saturation flags, the drive's command |
//! | [`Torque`] | board | the controllers' torques for that period |
//! | end (empty) | host | the run is over |
//! | [`JointState`] | board | at the end, each joint's learned parameters and guard counters |
//! | [`Stats`] | board | at the end, what the board measured |
//! | [`Fault`] | board | what it refused, and stopped at |
//!
//! Each message has one `encode` and one `decode`: a field added to one is
//! added to the other (the destructuring makes the compiler say so).

use crate::error::LinkError;
use crate::wire::MAX_PAYLOAD;
use it2fnn::{Config, GuardStats, Guards, Params, TrapezoidIt2};

/// Joints a board controls.
pub const JOINTS: usize = 3;
/// The network grid the board runs: MFs of `e` and of `ė`.
pub const MFS: usize = 2;

/// Kind byte of [`Hello`].
pub const KIND_HELLO: u8 = 1;
/// Kind byte of [`Ready`].
pub const KIND_READY: u8 = 2;
/// Kind byte of [`Measure`].
pub const KIND_MEASURE: u8 = 3;
/// Kind byte of [`Torque`].
pub const KIND_TORQUE: u8 = 4;
/// Kind byte of [`JointState`].
pub const KIND_JOINT: u8 = 5;
/// Kind byte of [`Stats`].
pub const KIND_STATS: u8 = 6;
/// Kind byte of [`Fault`].
pub const KIND_FAULT: u8 = 7;
/// Kind byte of the host's end of the run (an empty payload).
pub const KIND_END: u8 = 8;

/// The name of a kind byte, for messages.
pub fn kind_name(kind: u8) -> &'static str {
    match kind {
        KIND_HELLO => "hello",
        KIND_READY => "ready",
        KIND_MEASURE => "measure",
        KIND_TORQUE => "torque",
        KIND_JOINT => "joint state",
        KIND_STATS => "stats",
        KIND_FAULT => "fault",
        KIND_END => "end",
        _ => "unknown",
    }
}

/// A payload being written.
#[derive(Debug)]
pub struct Writer {
    buf: [u8; MAX_PAYLOAD],
    len: usize,
}

impl Default for Writer {
    fn default() -> Self {
        Self {
            buf: [0; MAX_PAYLOAD],
            len: 0,
        }
    }
}

impl Writer {
    fn bytes(&mut self, b: &[u8]) {
        // Every message is shorter than MAX_PAYLOAD (the tests encode
        // each); a longer one would be cut, and its decode would fail.
        let end = (self.len + b.len()).min(MAX_PAYLOAD);
        self.buf[self.len..end].copy_from_slice(&b[..end - self.len]);
        self.len = end;
    }
    fn u8(&mut self, x: u8) {
        self.bytes(&[x]);
    }
    fn u32(&mut self, x: u32) {
        self.bytes(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.u32(x.to_bits());
    }
    fn f32s(&mut self, xs: &[f32]) {
        for &x in xs {
            self.f32(x);
        }
    }
    /// The payload written.
    pub fn as_slice(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

/// A payload being read; every read checks the length.
struct Reader<'a> {
    kind: u8,
    rest: &'a [u8],
    len: usize,
}

impl<'a> Reader<'a> {
    fn new(kind: u8, payload: &'a [u8]) -> Self {
        Self {
            kind,
            rest: payload,
            len: payload.len(),
        }
    }
    fn short(&self) -> LinkError {
        LinkError::Payload {
            kind: self.kind,
            len: self.len as u32,
        }
    }
    fn take<const N: usize>(&mut self) -> Result<[u8; N], LinkError> {
        if self.rest.len() < N {
            return Err(self.short());
        }
        let (head, rest) = self.rest.split_at(N);
        self.rest = rest;
        let mut a = [0u8; N];
        a.copy_from_slice(head);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, LinkError> {
        Ok(self.take::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, LinkError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn u64(&mut self) -> Result<u64, LinkError> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    fn f32(&mut self) -> Result<f32, LinkError> {
        Ok(f32::from_bits(self.u32()?))
    }
    fn f32s<const N: usize>(&mut self) -> Result<[f32; N], LinkError> {
        let mut a = [0f32; N];
        for x in &mut a {
            *x = self.f32()?;
        }
        Ok(a)
    }
    /// The payload must end here.
    fn end(self) -> Result<(), LinkError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(self.short())
        }
    }
}

/// Host to board, first: the controllers to build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hello {
    /// Every joint's configuration (`f32`, as the board computes).
    pub config: Config<f32>,
    /// The type-1 network instead of the type-2 one.
    pub type1: bool,
    /// The control period, s.
    pub dt: f32,
}

impl Hello {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.f32s(&config_values(&self.config));
        w.u8(u8::from(self.type1));
        w.f32(self.dt);
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_HELLO, payload);
        let config = config_of(r.f32s()?);
        let type1 = r.u8()? != 0;
        let dt = r.f32()?;
        r.end()?;
        Ok(Self { config, type1, dt })
    }
}

/// A configuration's fields in [`Hello`]'s order: `kp`, `kd`, `beta`,
/// `delta`, `c0_e`, `c0_de`, `alpha0_ratio`, `f0`, `q0`, then the guards'
/// `q_epsilon`, `alpha_max_ratio`, `c_min_ratio`, `c_max_ratio`,
/// `breakpoint_tol`, `f_max`.
pub fn config_values<F: Copy>(c: &Config<F>) -> [F; 15] {
    let &Config {
        kp,
        kd,
        beta,
        delta,
        c0_e,
        c0_de,
        alpha0_ratio,
        f0,
        q0,
        guards:
            Guards {
                q_epsilon,
                alpha_max_ratio,
                c_min_ratio,
                c_max_ratio,
                breakpoint_tol,
                f_max,
            },
    } = c;
    [
        kp,
        kd,
        beta,
        delta,
        c0_e,
        c0_de,
        alpha0_ratio,
        f0,
        q0,
        q_epsilon,
        alpha_max_ratio,
        c_min_ratio,
        c_max_ratio,
        breakpoint_tol,
        f_max,
    ]
}

/// The configuration of [`config_values`]' fields.
pub fn config_of<F>(values: [F; 15]) -> Config<F> {
    let [
        kp,
        kd,
        beta,
        delta,
        c0_e,
        c0_de,
        alpha0_ratio,
        f0,
        q0,
        q_epsilon,
        alpha_max_ratio,
        c_min_ratio,
        c_max_ratio,
        breakpoint_tol,
        f_max,
    ] = values;
    Config {
        kp,
        kd,
        beta,
        delta,
        c0_e,
        c0_de,
        alpha0_ratio,
        f0,
        q0,
        guards: Guards {
            q_epsilon,
            alpha_max_ratio,
            c_min_ratio,
            c_max_ratio,
            breakpoint_tol,
            f_max,
        },
    }
}

/// Board to host, after [`Hello`]: the board's timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Ready {
    /// The core clock, Hz.
    pub core_hz: u32,
    /// Timer ticks per control period.
    pub period_ticks: u32,
}

impl Ready {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.u32(self.core_hz);
        w.u32(self.period_ticks);
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_READY, payload);
        let s = Self {
            core_hz: r.u32()?,
            period_ticks: r.u32()?,
        };
        r.end()?;
        Ok(s)
    }
}

/// Host to board, every period: what the controllers see.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measure {
    /// `e = q_d − q` per joint, rad.
    pub e: [f32; JOINTS],
    /// `ė`, rad/s.
    pub de: [f32; JOINTS],
    /// Per joint, whether the actuator limited the torque last period.
    pub saturated: [bool; JOINTS],
    /// The existing drive's command, N·m, when the controllers work beside
    /// one (they then learn from it and send only the network's torque).
    pub tau_fb: Option<[f32; JOINTS]>,
}

impl Measure {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.f32s(&self.e);
        w.f32s(&self.de);
        let mut flags = 0u8;
        for (j, &s) in self.saturated.iter().enumerate() {
            flags |= u8::from(s) << j;
        }
        flags |= u8::from(self.tau_fb.is_some()) << JOINTS;
        w.u8(flags);
        if let Some(fb) = &self.tau_fb {
            w.f32s(fb);
        }
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_MEASURE, payload);
        let e = r.f32s()?;
        let de = r.f32s()?;
        let flags = r.u8()?;
        let tau_fb = if flags & (1 << JOINTS) != 0 {
            Some(r.f32s()?)
        } else {
            None
        };
        r.end()?;
        Ok(Self {
            e,
            de,
            saturated: core::array::from_fn(|j| flags & (1 << j) != 0),
            tau_fb,
        })
    }
}

/// Board to host, every period: the controllers' torques, N·m, with
/// `tau = tau_pd − tau_nn` (Eq. 30; beside a drive `tau_pd` is 0 and
/// `tau = −tau_nn`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Torque {
    /// The torque to apply.
    pub tau: [f32; JOINTS],
    /// The PD part.
    pub tau_pd: [f32; JOINTS],
    /// The network's part.
    pub tau_nn: [f32; JOINTS],
}

impl Torque {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.f32s(&self.tau);
        w.f32s(&self.tau_pd);
        w.f32s(&self.tau_nn);
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_TORQUE, payload);
        let s = Self {
            tau: r.f32s()?,
            tau_pd: r.f32s()?,
            tau_nn: r.f32s()?,
        };
        r.end()?;
        Ok(s)
    }
}

/// Board to host, at the end: one joint's learned parameters and guard
/// counters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// The joint, from 0.
    pub joint: u8,
    /// Its learned parameters.
    pub params: Params<f32, MFS, MFS>,
    /// Its guard counters.
    pub stats: GuardStats,
}

impl JointState {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.u8(self.joint);
        for m in self.params.mf_e.iter().chain(&self.params.mf_de) {
            w.f32s(&[m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper]);
        }
        for row in &self.params.f {
            w.f32s(row);
        }
        w.f32(self.params.q);
        let GuardStats {
            q_regularized,
            q_clamped,
            alpha_projected,
            c_bounded,
            fou_repaired,
            breakpoint,
            f_bounded,
            saturation_frozen,
        } = self.stats;
        for x in [
            q_regularized,
            q_clamped,
            alpha_projected,
            c_bounded,
            fou_repaired,
            breakpoint,
            f_bounded,
            saturation_frozen,
        ] {
            w.u64(x);
        }
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_JOINT, payload);
        let joint = r.u8()?;
        let mut mf = || -> Result<TrapezoidIt2<f32>, LinkError> {
            let [c_lower, c_upper, alpha_lower, alpha_upper] = r.f32s()?;
            Ok(TrapezoidIt2 {
                c_lower,
                c_upper,
                alpha_lower,
                alpha_upper,
            })
        };
        let mf_e = [mf()?, mf()?];
        let mf_de = [mf()?, mf()?];
        let f = [r.f32s()?, r.f32s()?];
        let q = r.f32()?;
        let stats = GuardStats {
            q_regularized: r.u64()?,
            q_clamped: r.u64()?,
            alpha_projected: r.u64()?,
            c_bounded: r.u64()?,
            fou_repaired: r.u64()?,
            breakpoint: r.u64()?,
            f_bounded: r.u64()?,
            saturation_frozen: r.u64()?,
        };
        r.end()?;
        Ok(Self {
            joint,
            params: Params { mf_e, mf_de, f, q },
            stats,
        })
    }
}

/// Board to host, at the end: what the board measured of its control
/// interrupt, in timer ticks (the host turns them into instructions with
/// the calibration).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Control interrupts run.
    pub interrupts: u32,
    /// Ticks from each interrupt's entry to the end of its step, summed.
    pub isr_ticks_sum: u64,
    /// The same, the largest.
    pub isr_ticks_max: u32,
    /// The largest ticks from the timer's deadline to the interrupt's
    /// first instruction: its worst start latency.
    pub latency_ticks_max: u32,
    /// Ticks of the calibration loop.
    pub calib_ticks: u32,
    /// Instructions of the calibration loop.
    pub calib_instructions: u32,
    /// The interrupt's stack high-water mark, bytes.
    pub stack_bytes: u32,
    /// Bytes received, frames included whole.
    pub rx_bytes: u64,
    /// Bytes sent before this message.
    pub tx_bytes: u64,
}

impl Stats {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let Self {
            interrupts,
            isr_ticks_sum,
            isr_ticks_max,
            latency_ticks_max,
            calib_ticks,
            calib_instructions,
            stack_bytes,
            rx_bytes,
            tx_bytes,
        } = *self;
        let mut w = Writer::default();
        w.u32(interrupts);
        w.u64(isr_ticks_sum);
        w.u32(isr_ticks_max);
        w.u32(latency_ticks_max);
        w.u32(calib_ticks);
        w.u32(calib_instructions);
        w.u32(stack_bytes);
        w.u64(rx_bytes);
        w.u64(tx_bytes);
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_STATS, payload);
        let s = Self {
            interrupts: r.u32()?,
            isr_ticks_sum: r.u64()?,
            isr_ticks_max: r.u32()?,
            latency_ticks_max: r.u32()?,
            calib_ticks: r.u32()?,
            calib_instructions: r.u32()?,
            stack_bytes: r.u32()?,
            rx_bytes: r.u64()?,
            tx_bytes: r.u64()?,
        };
        r.end()?;
        Ok(s)
    }
}

/// Board to host: the frame the board refused and why; it stops after
/// sending it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// The sequence number the board expected next.
    pub expected_seq: u32,
    /// What was wrong.
    pub error: LinkError,
}

impl Fault {
    /// The payload.
    pub fn encode(&self) -> Writer {
        let mut w = Writer::default();
        w.u32(self.expected_seq);
        let (code, a, b) = self.error.to_code();
        w.u8(code);
        w.u32(a);
        w.u32(b);
        w
    }

    /// From a payload.
    pub fn decode(payload: &[u8]) -> Result<Self, LinkError> {
        let mut r = Reader::new(KIND_FAULT, payload);
        let expected_seq = r.u32()?;
        let (code, a, b) = (r.u8()?, r.u32()?, r.u32()?);
        r.end()?;
        Ok(Self {
            expected_seq,
            error: LinkError::from_code(code, a, b),
        })
    }
}
