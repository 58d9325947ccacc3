//! A full `Slit2fnn::step` (PD + forward pass + one learning step), one
//! network alone and three joints together, on the workloads of
//! `benches/workload` (a recorded closed loop, shared with `perf_probe`).
use criterion::{Criterion, criterion_group, criterion_main};
use it2fnn::Real;

mod workload;
use workload::{ManyJoints, OneNetwork};

fn bench_one<F: Real, const I: usize, const J: usize>(c: &mut Criterion, name: &str) {
    let mut w = OneNetwork::<F, I, J>::new();
    c.bench_function(name, |b| b.iter(|| w.step()));
}

/// `N` joints' steps: in lockstep, or (`apart`) each joint's own `step`
/// in turn.
fn bench_joints<F: Real, const I: usize, const J: usize, const N: usize>(
    c: &mut Criterion,
    name: &str,
    apart: bool,
) {
    let mut w = ManyJoints::<F, I, J, N>::new(apart);
    c.bench_function(name, |b| b.iter(|| w.step()));
}

fn benches(c: &mut Criterion) {
    bench_one::<f64, 2, 2>(c, "step/f64/2x2");
    bench_one::<f32, 2, 2>(c, "step/f32/2x2");
    bench_one::<f64, 3, 3>(c, "step/f64/3x3");
    bench_one::<f32, 3, 3>(c, "step/f32/3x3");
    bench_joints::<f64, 2, 2, 3>(c, "joints3/f64/2x2/lockstep", false);
    bench_joints::<f64, 2, 2, 3>(c, "joints3/f64/2x2/apart", true);
    bench_joints::<f32, 2, 2, 3>(c, "joints3/f32/2x2/lockstep", false);
    bench_joints::<f32, 2, 2, 3>(c, "joints3/f32/2x2/apart", true);
    // A 7-joint arm (chunks of 4 and 3): its time a joint against three
    // joints' time a joint.
    bench_joints::<f64, 2, 2, 7>(c, "joints7/f64/2x2/lockstep", false);
    bench_joints::<f64, 2, 2, 7>(c, "joints7/f64/2x2/apart", true);
}

criterion_group!(step, benches);
criterion_main!(step);
