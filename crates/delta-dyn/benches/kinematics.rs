//! Inverse and forward kinematics and the Jacobian.
use criterion::{Criterion, criterion_group, criterion_main};
use delta_dyn::Vector3;
use delta_dyn::model::{Delta, DeltaParams};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let r = Delta::new(DeltaParams::default()).expect("default robot");
    let x = Vector3::new(0.05, -0.03, -0.69);
    let q = r.inverse_kinematics(&x).expect("reachable");
    c.bench_function("kinematics/ik", |b| {
        b.iter(|| r.inverse_kinematics(black_box(&x)))
    });
    c.bench_function("kinematics/fk", |b| {
        b.iter(|| r.forward_kinematics(black_box(&q)))
    });
    c.bench_function("kinematics/jacobian", |b| {
        b.iter(|| r.kin(black_box(&q)).map(|k| k.j))
    });
    c.bench_function("kinematics/jacobian_checked", |b| {
        b.iter(|| r.jacobian(black_box(&q)))
    });
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
