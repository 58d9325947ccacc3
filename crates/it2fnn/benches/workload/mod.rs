//! The learning step's benchmark workloads, one description for the
//! criterion bench (`benches/step.rs`) and for `perf_probe`'s instruction
//! counts and timing rounds (`crates/delta-run/examples/perf_probe.rs`,
//! which includes this file by path), so that the two time the same loop.
//!
//! The inputs are a recorded closed-loop run (a gravity-loaded arm
//! tracking a sinusoid, as in `tests/test_pendulum.rs`), replayed from the
//! initial network every 10 s of simulated time, so the workloads time the
//! states a controller really visits (learning, then carrying the load)
//! instead of an open-loop drift.
// Each includer uses some of the workloads.
#![allow(dead_code)]

use it2fnn::{Config, Joints, Real, Slit2fnn};
use std::hint::black_box;

/// The control period, s.
pub(crate) const DT: f64 = 1e-3;

/// (e, ė) of 10 s of closed-loop control of `m l² θ̈ = τ − m g l sin θ − b θ̇`
/// (semi-implicit Euler is enough for a benchmark input).
pub(crate) fn record<F: Real, const I: usize, const J: usize>() -> Vec<(F, F)> {
    let (m, l, g, b) = (1.0, 0.3, 9.81, 0.1);
    let mut ctl = Slit2fnn::<F, I, J>::new(Config::default()).expect("valid default");
    let (mut th, mut om) = (0.5f64, 0.0f64);
    let w = std::f64::consts::PI;
    (0..10_000)
        .map(|k| {
            let t = k as f64 * DT;
            let (e, de) = (
                F::lit(0.5 + 0.3 * (w * t).sin() - th),
                F::lit(0.3 * w * (w * t).cos() - om),
            );
            let tau = ctl
                .step(e, de, F::lit(DT))
                .expect("finite inputs")
                .tau
                .to_f64();
            om += DT * (tau - m * g * l * th.sin() - b * om) / (m * l * l);
            th += DT * om;
            (e, de)
        })
        .collect()
}

/// The recording replayed in a loop: the cursor of the workloads below.
pub(crate) struct Replay<F> {
    inputs: Vec<(F, F)>,
    k: usize,
}

impl<F: Real> Replay<F> {
    /// [`record`]'s inputs, at their start.
    pub(crate) fn new<const I: usize, const J: usize>() -> Self {
        Self {
            inputs: record::<F, I, J>(),
            k: 0,
        }
    }

    /// Moves on to the next input; `true` where the recording starts
    /// again, and the networks are to be reset with it.
    #[inline(always)]
    pub(crate) fn advance(&mut self) -> bool {
        self.k += 1;
        let wrapped = self.k == self.inputs.len();
        if wrapped {
            self.k = 0;
        }
        wrapped
    }

    /// The current input.
    #[inline(always)]
    pub(crate) fn current(&self) -> (F, F) {
        self.inputs[self.k]
    }

    /// The input `n` parts in `parts` of the recording ahead of the current
    /// one (the joints' offsets).
    #[inline(always)]
    pub(crate) fn ahead(&self, n: usize, parts: usize) -> (F, F) {
        let len = self.inputs.len();
        self.inputs[(self.k + n * len / parts) % len]
    }
}

/// One network replaying the recording: [`step`](Self::step) is one
/// `Slit2fnn::step` (PD, forward pass and one learning step).
pub(crate) struct OneNetwork<F: Real, const I: usize, const J: usize> {
    replay: Replay<F>,
    ctl: Slit2fnn<F, I, J>,
}

impl<F: Real, const I: usize, const J: usize> OneNetwork<F, I, J> {
    /// The default network at the recording's start.
    pub(crate) fn new() -> Self {
        Self {
            replay: Replay::new::<I, J>(),
            ctl: Slit2fnn::new(Config::default()).expect("valid default"),
        }
    }

    /// The next input, the network reset where the recording starts
    /// again.
    #[inline(always)]
    fn next(&mut self) -> (F, F) {
        if self.replay.advance() {
            self.ctl.reset();
        }
        self.replay.current()
    }

    /// One learning step on the next input.
    #[inline(always)]
    pub(crate) fn step(&mut self) {
        let (e, de) = self.next();
        black_box(self.ctl.step(black_box(e), black_box(de), F::lit(DT)).ok());
    }

    /// One forward pass on the next input (what a step costs without its
    /// learning; the network does not change).
    #[inline(always)]
    pub(crate) fn forward(&mut self) {
        let (e, de) = self.next();
        black_box(self.ctl.forward(black_box(e), black_box(de)).ok());
    }
}

/// `N` joints replaying the recording at `N` offsets (an `N`th of it
/// apart): [`step`](Self::step) is their steps in lockstep
/// (`it2fnn::Joints`) or, `apart`, each joint's own `Slit2fnn::step` in
/// turn, the same-run baseline.
pub(crate) struct ManyJoints<F: Real, const I: usize, const J: usize, const N: usize> {
    replay: Replay<F>,
    joints: Joints<F, I, J, N>,
    apart: bool,
}

impl<F: Real, const I: usize, const J: usize, const N: usize> ManyJoints<F, I, J, N> {
    /// `N` default networks at the recording's start.
    pub(crate) fn new(apart: bool) -> Self {
        let one = Slit2fnn::<F, I, J>::new(Config::default()).expect("valid default");
        Self {
            replay: Replay::new::<I, J>(),
            joints: Joints::new(core::array::from_fn(|_| one.clone())),
            apart,
        }
    }

    /// The joints' steps on their next inputs.
    #[inline(always)]
    pub(crate) fn step(&mut self) {
        if self.replay.advance() {
            self.joints
                .joints_mut()
                .iter_mut()
                .for_each(Slit2fnn::reset);
        }
        let x: [(F, F); N] = core::array::from_fn(|k| self.replay.ahead(k, N));
        let dt = F::lit(DT);
        if self.apart {
            for (c, (e, de)) in self.joints.joints_mut().iter_mut().zip(x) {
                black_box(c.step(black_box(e), black_box(de), dt).ok());
            }
        } else {
            let (e, de) = (x.map(|x| x.0), x.map(|x| x.1));
            black_box(
                self.joints
                    .step(black_box(e), black_box(de), dt, [false; N])
                    .ok(),
            );
        }
    }
}
