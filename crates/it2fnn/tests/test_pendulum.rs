//! Learning on a plant: a gravity-loaded 1-DOF arm (tests/common) tracking
//! a sinusoid. PD alone leaves a gravity offset; the network learns it.
mod common;

use common::{Pendulum, reference};
use it2fnn::{Config, Real, Slit2fnn};

struct Run {
    /// Tracking RMSE over the last `window` seconds, rad.
    rmse: f64,
    /// RMS of τ_PD and τ_NN over that window, N·m.
    rms_pd: f64,
    rms_nn: f64,
    /// θ at every step.
    theta: Vec<f64>,
}

/// Runs `duration` s at 1 kHz; `learn = None` is PD alone.
fn run<F: Real, const I: usize, const J: usize>(
    learn: Option<bool>,
    duration: f64,
    window: f64,
) -> Run {
    let dt = 1e-3;
    let cfg = Config::<F>::default();
    let mut ctl = match learn {
        Some(true) => Slit2fnn::<F, I, J>::new_type1(cfg).unwrap(),
        _ => Slit2fnn::<F, I, J>::new(cfg).unwrap(),
    };
    if learn.is_none() {
        ctl.freeze(); // all f = 0: τ_NN ≡ 0, PD alone
    }
    let (theta0, _) = reference(0.0);
    let mut plant = Pendulum::new(theta0);
    let steps = (duration / dt).round() as usize;
    let from = steps - (window / dt).round() as usize;
    let (mut se, mut spd, mut snn, mut n) = (0.0, 0.0, 0.0, 0.0);
    let mut theta = Vec::with_capacity(steps);
    for k in 0..steps {
        let (qd, wd) = reference(k as f64 * dt);
        let e = qd - plant.theta;
        let de = wd - plant.omega;
        let out = ctl.step(F::lit(e), F::lit(de), F::lit(dt)).unwrap();
        if k >= from {
            se += e * e;
            spd += out.tau_pd.to_f64().powi(2);
            snn += out.tau_nn.to_f64().powi(2);
            n += 1.0;
        }
        plant.step(out.tau.to_f64(), dt);
        theta.push(plant.theta);
    }
    Run {
        rmse: (se / n).sqrt(),
        rms_pd: (spd / n).sqrt(),
        rms_nn: (snn / n).sqrt(),
        theta,
    }
}

#[test]
fn it2fnn_learns_the_gravity_load() {
    let pd = run::<f64, 2, 2>(None, 10.0, 4.0);
    let sl = run::<f64, 2, 2>(Some(false), 10.0, 4.0);
    eprintln!(
        "PD {:.5} rad, SLIT2FNN {:.5} rad; tau_pd {:.4} tau_nn {:.4}",
        pd.rmse, sl.rmse, sl.rms_pd, sl.rms_nn
    );
    assert!(
        pd.rmse > 0.01,
        "PD alone leaves the gravity offset: {}",
        pd.rmse
    );
    assert!(
        sl.rmse < 0.4 * pd.rmse,
        "at least 60 % lower: {} vs {}",
        sl.rmse,
        pd.rmse
    );
    assert!(
        sl.rms_pd < 0.2 * sl.rms_nn,
        "τ_NN carries the load: {} vs {}",
        sl.rms_pd,
        sl.rms_nn
    );
}

#[test]
fn larger_networks_and_type1_learn_too() {
    let pd = run::<f64, 2, 2>(None, 10.0, 4.0);
    let s33 = run::<f64, 3, 3>(Some(false), 10.0, 4.0);
    let t1 = run::<f64, 2, 2>(Some(true), 10.0, 4.0);
    eprintln!("3x3 {:.5}, T1 {:.5}", s33.rmse, t1.rmse);
    assert!(s33.rmse < 0.4 * pd.rmse, "3x3: {} vs {}", s33.rmse, pd.rmse);
    assert!(
        t1.rmse < 0.4 * pd.rmse,
        "type-1: {} vs {}",
        t1.rmse,
        pd.rmse
    );
}

#[test]
fn f32_and_f64_give_the_same_trajectory() {
    let a = run::<f64, 2, 2>(Some(false), 10.0, 4.0);
    let b = run::<f32, 2, 2>(Some(false), 10.0, 4.0);
    let max = a
        .theta
        .iter()
        .zip(&b.theta)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "max |θ_f32 − θ_f64| = {max:e} rad; rmse {} vs {}",
        a.rmse, b.rmse
    );
    // Measured 4.6e-8 rad: the f32 controller drives the same motion.
    assert!(max < 1e-5, "{max}");
    assert!((a.rmse - b.rmse).abs() < 0.05 * a.rmse);
}
