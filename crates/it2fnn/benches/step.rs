//! A full `Slit2fnn::step` (PD + forward pass + one learning step).
use criterion::{Criterion, criterion_group, criterion_main};
use it2fnn::{Config, Real, Slit2fnn};
use std::hint::black_box;

fn bench_one<F: Real, const I: usize, const J: usize>(c: &mut Criterion, name: &str) {
    let mut ctl = Slit2fnn::<F, I, J>::new(Config::default()).expect("default config is valid");
    let dt = F::lit(1e-3);
    // Precomputed slow sinusoidal inputs, cycled, so the timing holds no
    // trigonometry and the network sees varying inputs (and keeps learning).
    let inputs: Vec<(F, F)> = (0..1024)
        .map(|k| {
            let t = k as f64 * 2.0 * std::f64::consts::PI / 1024.0;
            (F::lit(0.02 * t.sin()), F::lit(0.02 * t.cos()))
        })
        .collect();
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            let (e, de) = inputs[k];
            black_box(ctl.step(black_box(e), black_box(de), dt))
        })
    });
}

fn benches(c: &mut Criterion) {
    bench_one::<f64, 2, 2>(c, "step/f64/2x2");
    bench_one::<f32, 2, 2>(c, "step/f32/2x2");
    bench_one::<f64, 3, 3>(c, "step/f64/3x3");
    bench_one::<f32, 3, 3>(c, "step/f32/3x3");
}

criterion_group!(step, benches);
criterion_main!(step);
