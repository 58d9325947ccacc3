//! The forward pass alone (layers 1–7), without learning.
use criterion::{Criterion, criterion_group, criterion_main};
use it2fnn::{Config, Params, Real};
use std::hint::black_box;

fn bench_one<F: Real, const I: usize, const J: usize>(c: &mut Criterion, name: &str) {
    let mut p = Params::<F, I, J>::initial(&Config::default());
    // Non-zero consequents so the products are not trivially zero.
    for (k, f) in p.f.iter_mut().flatten().enumerate() {
        *f = F::lit(0.1 * k as f64 - 0.2);
    }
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
            black_box(p.forward(black_box(e), black_box(de)).tau_nn)
        })
    });
}

fn benches(c: &mut Criterion) {
    bench_one::<f64, 2, 2>(c, "forward/f64/2x2");
    bench_one::<f32, 2, 2>(c, "forward/f32/2x2");
    bench_one::<f64, 3, 3>(c, "forward/f64/3x3");
    bench_one::<f32, 3, 3>(c, "forward/f32/3x3");
}

criterion_group!(forward, benches);
criterion_main!(forward);
