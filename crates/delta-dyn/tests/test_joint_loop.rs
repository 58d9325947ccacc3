//! `JointLoop`: the control periods of any robot's joints against a plant
//! the test steps itself (a double integrator per joint).

use delta_dyn::Error;
use delta_dyn::control::{FeedbackBank, JointBank, PidGains};
use delta_dyn::sim::{Gears, JointLoop, MAX_COMMAND};
use it2fnn::{Config, Slit2fnn};

/// `n` unit inertias, `q̈ = τ`, one Euler step of `dt`.
fn plant(q: &mut [f64], qd: &mut [f64], tau: &[f64], dt: f64) {
    for j in 0..q.len() {
        qd[j] += tau[j] * dt;
        q[j] += qd[j] * dt;
    }
}

fn pd(n: usize, kp: f64, kd: f64) -> FeedbackBank {
    FeedbackBank::new(vec![
        PidGains {
            kp,
            kd,
            ki: 0.0,
            integral_limit_nm: 0.0,
            conditional_integration: false,
        };
        n
    ])
    .unwrap()
}

#[test]
fn commands_are_torque_over_gear_clipped_and_the_clipping_is_reported_next_period() {
    let (n, steps, dt) = (2, 50, 1e-2);
    let q_ref = vec![1.0; steps * n];
    let qd_ref = vec![0.0; steps * n];
    let gears = Gears {
        gear: vec![2.0, -4.0],
        lo: vec![-1.0, f64::NEG_INFINITY],
        hi: vec![1.0, f64::INFINITY],
    };
    let mut l = JointLoop::new(pd(n, 10.0, 1.0), gears, dt, q_ref, qd_ref).unwrap();
    let (mut q, mut qd, mut ctrl) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    while l.step(&q, &qd, &mut ctrl).unwrap().is_some() {
        let tau: Vec<f64> = ctrl.iter().zip([2.0, -4.0]).map(|(c, g)| c * g).collect();
        plant(&mut q, &mut qd, &tau, dt);
    }
    assert_eq!(l.taken(), steps);
    assert!(l.step(&q, &qd, &mut ctrl).unwrap().is_none());
    let (r, _) = l.finish();
    for k in 0..steps {
        // Joint 0: τ = 10 e + ė over gear 2, within ±1.
        let e = 1.0 - r.q[2 * k];
        let u = (10.0 * e - r.qd[2 * k]) / 2.0;
        assert_eq!(r.ctrl[2 * k], u.clamp(-1.0, 1.0));
        assert_eq!(r.saturated[2 * k], u.abs() > 1.0);
        // Joint 1: unlimited, the sign of its gear carried.
        assert_eq!(r.ctrl[2 * k + 1], r.tau[2 * k + 1] / -4.0);
        assert!(!r.saturated[2 * k + 1]);
    }
    assert!(r.saturated[0], "the first command (e = 1) is clipped");
    assert_eq!(r.takeover_s, vec![None, None], "PD does not learn");
}

#[test]
fn a_learning_bank_takes_over_and_matches_its_joints_stepped_alone() {
    let (n, steps, dt) = (3, 4000, 1e-3);
    // A constant load each PD alone would hold with an offset: the
    // network learns it.
    let q_ref: Vec<f64> = (0..steps * n)
        .map(|i| 0.1 * ((i / n) as f64 * dt).sin())
        .collect();
    let qd_ref: Vec<f64> = (0..steps * n)
        .map(|i| 0.1 * ((i / n) as f64 * dt).cos())
        .collect();
    let one = Slit2fnn::<f64>::new(Config::default()).unwrap();
    let bank = JointBank::new(vec![one.clone(); n]).unwrap();
    let gears = Gears {
        gear: vec![1.0; n],
        lo: vec![f64::NEG_INFINITY; n],
        hi: vec![f64::INFINITY; n],
    };
    let mut l = JointLoop::new(bank, gears, dt, q_ref.clone(), qd_ref.clone()).unwrap();
    let mut alone = vec![one; n];
    let (mut q, mut qd, mut ctrl) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let load = [3.0, -2.0, 5.0];
    let mut k = 0;
    while l.step(&q, &qd, &mut ctrl).unwrap().is_some() {
        for j in 0..n {
            let o = alone[j]
                .step(q_ref[k * n + j] - q[j], qd_ref[k * n + j] - qd[j], dt)
                .unwrap();
            assert_eq!(o.tau.to_bits(), ctrl[j].to_bits(), "period {k} joint {j}");
        }
        let tau: Vec<f64> = (0..n).map(|j| ctrl[j] - load[j]).collect();
        plant(&mut q, &mut qd, &tau, dt);
        k += 1;
    }
    let (r, _) = l.finish();
    assert!(
        r.takeover_s.iter().all(|t| t.is_some_and(|t| t < 3.0)),
        "{:?}",
        r.takeover_s
    );
}

#[test]
fn a_command_no_simulator_takes_ends_the_run_with_the_joint_and_time() {
    let (n, steps, dt) = (2, 10, 1e-2);
    let gears = Gears {
        gear: vec![1.0; n],
        lo: vec![f64::NEG_INFINITY; n],
        hi: vec![f64::INFINITY; n],
    };
    let mut l = JointLoop::new(
        pd(n, 1e12, 0.0),
        gears,
        dt,
        vec![1.0; steps * n],
        vec![0.0; steps * n],
    )
    .unwrap();
    let mut ctrl = vec![0.0; n];
    let q = [1.0, 1.0];
    l.step(&q, &[0.0; 2], &mut ctrl).unwrap();
    let err = l.step(&[1.0, 0.5], &[0.0; 2], &mut ctrl).unwrap_err();
    // Joint 1's 1e12 × 0.5 is past the bound; joint 0's 0 is not.
    assert!(
        matches!(err, Error::BadCommand { joint: 1, value, time }
            if value == 5e11 && value > MAX_COMMAND && time == dt),
        "{err}"
    );
    let (r, _) = l.finish();
    assert_eq!(r.q.len(), n, "the record keeps the whole periods before");
    assert_eq!(r.ctrl.len(), n);
}

#[test]
fn bad_arguments_are_refused_with_their_name() {
    let g = |gear: f64, lo: f64, hi: f64| Gears {
        gear: vec![gear],
        lo: vec![lo],
        hi: vec![hi],
    };
    let new = |gears, dt| JointLoop::new(pd(1, 1.0, 0.0), gears, dt, vec![0.0; 4], vec![0.0; 4]);
    assert!(new(g(0.0, -1.0, 1.0), 1e-3).is_err());
    assert!(new(g(1.0, 1.0, -1.0), 1e-3).is_err());
    assert!(new(g(1.0, f64::NAN, 1.0), 1e-3).is_err());
    assert!(new(g(1.0, -1.0, 1.0), 0.0).is_err());
    let mut l = new(g(1.0, -1.0, 1.0), 1e-3).unwrap();
    let err = l.step(&[0.0, 0.0], &[0.0], &mut [0.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "`q` has 2 values, one per joint expected (1)"
    );
    assert!(
        JointLoop::new(
            pd(1, 1.0, 0.0),
            g(1.0, -1.0, 1.0),
            1e-3,
            vec![0.0; 3],
            vec![0.0; 2]
        )
        .is_err()
    );
}
