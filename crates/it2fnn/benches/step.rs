//! A full `Slit2fnn::step` (PD + forward pass + one learning step).
//!
//! The inputs are a recorded closed-loop run (a gravity-loaded arm tracking
//! a sinusoid, as in `tests/test_pendulum.rs`), replayed from the initial
//! network every 10 s of simulated time, so the benchmark times the states
//! a controller really visits (learning, then carrying the load) instead of
//! an open-loop drift.
use criterion::{Criterion, criterion_group, criterion_main};
use it2fnn::{Config, Joints, Real, Slit2fnn};
use std::hint::black_box;

const DT: f64 = 1e-3;

/// (e, ė) of 10 s of closed-loop control of `m l² θ̈ = τ − m g l sin θ − b θ̇`
/// (semi-implicit Euler is enough for a benchmark input).
fn record<F: Real, const I: usize, const J: usize>() -> Vec<(F, F)> {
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

fn bench_one<F: Real, const I: usize, const J: usize>(c: &mut Criterion, name: &str) {
    let inputs = record::<F, I, J>();
    let mut ctl = Slit2fnn::<F, I, J>::new(Config::default()).expect("valid default");
    let dt = F::lit(DT);
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            if k == inputs.len() {
                k = 0;
                ctl.reset();
            }
            let (e, de) = inputs[k];
            black_box(ctl.step(black_box(e), black_box(de), dt))
        })
    });
}

/// Three joints' steps on the recording at three offsets (a third of it
/// apart): `it2fnn::Joints` in lockstep, or (`apart`) each joint's own
/// `step` in turn, the same-run baseline.
fn bench_joints<F: Real, const I: usize, const J: usize>(
    c: &mut Criterion,
    name: &str,
    apart: bool,
) {
    let inputs = record::<F, I, J>();
    let one = Slit2fnn::<F, I, J>::new(Config::default()).expect("valid default");
    let mut joints = Joints::new([one.clone(), one.clone(), one]);
    let dt = F::lit(DT);
    let len = inputs.len();
    let mut i = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            i += 1;
            if i == len {
                i = 0;
                joints.joints_mut().iter_mut().for_each(Slit2fnn::reset);
            }
            let x: [(F, F); 3] = core::array::from_fn(|k| inputs[(i + k * len / 3) % len]);
            if apart {
                for (c, (e, de)) in joints.joints_mut().iter_mut().zip(x) {
                    black_box(c.step(black_box(e), black_box(de), dt).ok());
                }
            } else {
                let (e, de) = (x.map(|x| x.0), x.map(|x| x.1));
                black_box(
                    joints
                        .step(black_box(e), black_box(de), dt, [false; 3])
                        .ok(),
                );
            }
        })
    });
}

fn benches(c: &mut Criterion) {
    bench_one::<f64, 2, 2>(c, "step/f64/2x2");
    bench_one::<f32, 2, 2>(c, "step/f32/2x2");
    bench_one::<f64, 3, 3>(c, "step/f64/3x3");
    bench_one::<f32, 3, 3>(c, "step/f32/3x3");
    bench_joints::<f64, 2, 2>(c, "joints3/f64/2x2/lockstep", false);
    bench_joints::<f64, 2, 2>(c, "joints3/f64/2x2/apart", true);
    bench_joints::<f32, 2, 2>(c, "joints3/f32/2x2/lockstep", false);
    bench_joints::<f32, 2, 2>(c, "joints3/f32/2x2/apart", true);
}

criterion_group!(step, benches);
criterion_main!(step);
