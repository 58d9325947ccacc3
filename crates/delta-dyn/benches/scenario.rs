//! Whole closed-loop runs: sim 1 (8 s at 1 kHz) with PD and with SLIT2FNN.
use criterion::{Criterion, criterion_group, criterion_main};
use delta_dyn::{Delta, DeltaParams, LearningJoints, NullSink, Pd, Scenario};

fn benches(c: &mut Criterion) {
    let sc = Scenario::sim1(Delta::new(DeltaParams::default()).expect("default robot"));
    let mut g = c.benchmark_group("scenario");
    g.sample_size(20);
    g.bench_function("sim1/slit2fnn", |b| {
        b.iter(|| {
            let mut ctl =
                LearningJoints::<2, 2>::type2(it2fnn::Config::default()).expect("default config");
            sc.run(&mut ctl, None, &mut NullSink).expect("sim1 runs")
        })
    });
    g.bench_function("sim1/pd", |b| {
        b.iter(|| {
            sc.run(&mut Pd::default(), None, &mut NullSink)
                .expect("sim1 runs")
        })
    });
    g.bench_function("sim1/validate_only", |b| {
        b.iter(|| sc.validate().expect("valid"))
    });
    g.finish();
}

criterion_group!(scenario, benches);
criterion_main!(scenario);
