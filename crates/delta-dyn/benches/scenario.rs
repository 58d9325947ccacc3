//! Whole closed-loop runs: sim 1 (8 s at 1 kHz) with PD and with SLIT2FNN,
//! and the one validation of a run description alone.
use criterion::{Criterion, criterion_group, criterion_main};
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, NullSink, Preset, RunSpec};

fn benches(c: &mut Criterion) {
    let slit = RunSpec::preset(Preset::Sim1);
    let pd = RunSpec {
        controller: ControllerKind::Pd.default_spec(),
        ..slit.clone()
    };
    let (slit_run, pd_run) = (
        slit.clone().validate().expect("sim1 is valid"),
        pd.validate().expect("sim1 is valid"),
    );
    let cancel = Cancel::new();
    let mut g = c.benchmark_group("scenario");
    g.sample_size(20);
    g.bench_function("sim1/slit2fnn", |b| {
        b.iter(|| slit_run.run(&mut NullSink, &cancel).expect("sim1 runs"))
    });
    g.bench_function("sim1/pd", |b| {
        b.iter(|| pd_run.run(&mut NullSink, &cancel).expect("sim1 runs"))
    });
    g.bench_function("sim1/validate_only", |b| {
        b.iter(|| slit.clone().validate().expect("valid"))
    });
    g.finish();
}

criterion_group!(scenario, benches);
criterion_main!(scenario);
