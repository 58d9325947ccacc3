//! Inverse and forward dynamics and one integration step.
use criterion::{Criterion, criterion_group, criterion_main};
use delta_dyn::Vector3;
use delta_dyn::model::{Delta, DeltaParams, Integrator, State};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let r = Delta::new(DeltaParams::default()).expect("default robot");
    let q = r
        .inverse_kinematics(&Vector3::new(0.05, -0.03, -0.69))
        .expect("reachable");
    let qd = Vector3::new(0.4, -0.2, 0.1);
    let tau = Vector3::new(-2.0, -3.0, -2.5);
    let qdd = r.forward_dynamics(&q, &qd, &tau, 2.0).expect("regular");
    c.bench_function("dynamics/inverse", |b| {
        b.iter(|| r.inverse_dynamics(black_box(&q), &qd, &qdd, 2.0))
    });
    c.bench_function("dynamics/forward", |b| {
        b.iter(|| r.forward_dynamics(black_box(&q), &qd, &tau, 2.0))
    });
    let s = State { q, qd };
    c.bench_function("dynamics/rk4_step_1ms", |b| {
        b.iter(|| Integrator::Rk4.step(&r, black_box(&s), &tau, 2.0, 1e-3))
    });
    c.bench_function("dynamics/semi_implicit_euler_step_1ms", |b| {
        b.iter(|| Integrator::SemiImplicitEuler.step(&r, black_box(&s), &tau, 2.0, 1e-3))
    });
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
