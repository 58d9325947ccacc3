//! The controller's contract: errors, freezing, reset, save and restore.
use it2fnn::{Config, Error, Kind, Slit2fnn};

fn bits(ctl: &Slit2fnn<f64>) -> Vec<u64> {
    let s = ctl.snapshot();
    let p = s.params;
    let mut v: Vec<u64> = vec![];
    for m in p.mf_e.iter().chain(&p.mf_de) {
        v.extend([m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper].map(f64::to_bits));
    }
    v.extend(p.f.iter().flatten().map(|f| f.to_bits()));
    v.push(p.q.to_bits());
    v.push(s.prev_de.map_or(u64::MAX, f64::to_bits));
    v
}

fn trained() -> Slit2fnn<f64> {
    let mut ctl = Slit2fnn::<f64>::new(Config::default()).unwrap();
    for n in 0..500 {
        let t = n as f64 * 1e-3;
        ctl.step(0.02 * (3.0 * t).sin() + 0.01, 0.06 * (3.0 * t).cos(), 1e-3)
            .unwrap();
    }
    ctl
}

#[test]
fn pd_and_parallel_structure() {
    let cfg = Config::<f64>::default();
    let mut ctl = trained();
    let out = ctl.step(0.01, -0.2, 1e-3).unwrap();
    assert_eq!(out.tau_pd, cfg.kp * 0.01 + cfg.kd * -0.2, "Eq. (29)");
    assert_eq!(out.tau, out.tau_pd - out.tau_nn, "Eq. (30)");
    assert!(out.tau_nn != 0.0);
}

#[test]
fn bad_inputs_are_rejected_and_change_nothing() {
    let mut ctl = trained();
    let before = bits(&ctl);
    let stats = *ctl.stats();
    let cases: [(f64, f64, f64, &str); 7] = [
        (f64::NAN, 0.0, 1e-3, "e"),
        (f64::INFINITY, 0.0, 1e-3, "e"),
        (0.0, f64::NEG_INFINITY, 1e-3, "de"),
        (0.0, f64::NAN, 1e-3, "de"),
        (0.0, 0.0, 0.0, "dt"),
        (0.0, 0.0, -1e-3, "dt"),
        (0.0, 0.0, f64::NAN, "dt"),
    ];
    for (e, de, dt, name) in cases {
        match ctl.step(e, de, dt) {
            Err(Error::InvalidInput { input, .. }) => assert_eq!(input, name),
            other => panic!("{name}: expected InvalidInput, got {other:?}"),
        }
        assert_eq!(bits(&ctl), before, "state after rejected {name}");
        assert_eq!(ctl.stats(), &stats);
    }
    let msg = ctl.step(0.0, 0.0, -1.0).unwrap_err().to_string();
    assert_eq!(msg, "invalid input: `dt` = -1 is outside (0, 1] s");
    assert!(matches!(
        ctl.forward(f64::NAN, 0.0),
        Err(Error::InvalidInput { input: "e", .. })
    ));
}

/// The inputs are named in the order e, de, dt, τ_PD whatever the gains
/// (the step tests τ_PD first and names the inputs only when it fails,
/// which zero gains must not hide: 0 × ∞ is NaN).
#[test]
fn the_first_bad_input_is_named_whatever_the_gains() {
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for (kp, kd) in [(80.0, 5.0), (0.0, 5.0), (80.0, 0.0), (0.0, 0.0)] {
        let cfg = Config::<f64> {
            kp,
            kd,
            ..Config::default()
        };
        for dt in [1e-3, 0.0, f64::NAN] {
            let dt_name = if dt == 1e-3 { None } else { Some("dt") };
            let mut cases: Vec<(f64, f64, Option<&str>)> = Vec::new();
            for &x in &bad {
                cases.push((x, 0.01, Some("e")));
                cases.push((x, x, Some("e")));
                cases.push((0.01, x, Some("de")));
            }
            // τ_PD overflows only with a gain on the huge input.
            let overflow = if kp > 0.0 { Some("tau_pd") } else { None };
            cases.push((f64::MAX, 0.0, dt_name.or(overflow)));
            cases.push((0.01, 0.0, dt_name));
            for (e, de, want) in cases {
                let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
                let got = match ctl.step(e, de, dt) {
                    Ok(_) => None,
                    Err(Error::InvalidInput { input, .. }) => Some(input),
                    Err(other) => panic!("{other:?}"),
                };
                assert_eq!(got, want, "K_P {kp}, K_D {kd}, e {e}, de {de}, dt {dt}");
            }
        }
    }
}

#[test]
fn invalid_configuration_names_the_field() {
    type Edit = Box<dyn Fn(&mut Config<f64>)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("kp", Box::new(|c| c.kp = -1.0)),
        ("kd", Box::new(|c| c.kd = f64::NAN)),
        ("beta", Box::new(|c| c.beta = 0.0)),
        ("delta", Box::new(|c| c.delta = -0.05)),
        ("c0_e", Box::new(|c| c.c0_e = 0.0)),
        ("c0_de", Box::new(|c| c.c0_de = f64::INFINITY)),
        ("f0", Box::new(|c| c.f0 = f64::NAN)),
        ("q0", Box::new(|c| c.q0 = 1.5)),
        ("alpha0_ratio", Box::new(|c| c.alpha0_ratio = 0.95)),
        ("guards.q_epsilon", Box::new(|c| c.guards.q_epsilon = 0.0)),
        (
            "guards.alpha_max_ratio",
            Box::new(|c| c.guards.alpha_max_ratio = 1.0),
        ),
        (
            "guards.c_min_ratio",
            Box::new(|c| c.guards.c_min_ratio = 0.0),
        ),
        (
            "guards.c_max_ratio",
            Box::new(|c| c.guards.c_max_ratio = 0.5),
        ),
        (
            "guards.breakpoint_tol",
            Box::new(|c| c.guards.breakpoint_tol = -1.0),
        ),
    ];
    for (name, set) in cases {
        let mut cfg = Config::default();
        set(&mut cfg);
        match Slit2fnn::<f64>::new(cfg) {
            Err(Error::InvalidConfig { field, .. }) => assert_eq!(field, name),
            other => panic!("{name}: expected InvalidConfig, got {other:?}"),
        }
        assert!(Slit2fnn::<f64>::new_type1(cfg).is_err());
    }
}

#[test]
fn invalid_parameters_are_rejected() {
    let mut ctl = trained();
    let before = bits(&ctl);
    let good = *ctl.params();
    let mut p = good;
    p.q = 1.5;
    assert!(matches!(
        ctl.set_params(p),
        Err(Error::InvalidParams { field: "q", .. })
    ));
    let mut p = good;
    p.mf_de[1].alpha_upper = -0.1;
    match ctl.set_params(p) {
        Err(Error::InvalidParams {
            field, input, mf, ..
        }) => {
            assert_eq!((field, input, mf), ("alpha_upper", 2, 2))
        }
        other => panic!("{other:?}"),
    }
    let mut p = good;
    p.mf_e[0].c_lower = 0.0;
    assert!(ctl.set_params(p).is_err());
    let mut p = good;
    p.f[1][0] = f64::INFINITY;
    assert!(matches!(
        ctl.set_params(p),
        Err(Error::InvalidParams { field: "f", .. })
    ));
    assert_eq!(bits(&ctl), before);
}

#[test]
fn freeze_stops_learning_and_unfreeze_resumes_it() {
    let mut ctl = trained();
    ctl.freeze();
    assert!(ctl.is_frozen());
    let p = *ctl.params();
    let a = ctl.step(0.01, 0.1, 1e-3).unwrap();
    let b = ctl.step(0.01, 0.1, 1e-3).unwrap();
    assert_eq!(ctl.params(), &p);
    assert_eq!(a, b, "a frozen network is a static map");
    ctl.unfreeze();
    ctl.step(0.01, 0.1, 1e-3).unwrap();
    assert_ne!(ctl.params(), &p);
}

#[test]
fn reset_returns_to_the_initial_state() {
    let fresh = Slit2fnn::<f64>::new(Config::default()).unwrap();
    let mut ctl = trained();
    assert!(ctl.stats().total() > 0);
    ctl.reset();
    assert_eq!(ctl, fresh);
}

#[test]
fn snapshot_restores_a_run_exactly() {
    let mut a = trained();
    let snap = a.snapshot();
    let mut b = Slit2fnn::<f64>::new(Config::default()).unwrap();
    b.restore(&snap).unwrap();
    for n in 0..300 {
        let (e, de) = (0.01 * (n as f64 * 0.01).cos(), 0.05);
        assert_eq!(a.step(e, de, 1e-3).unwrap(), b.step(e, de, 1e-3).unwrap());
    }
    assert_eq!(bits(&a), bits(&b));
    let mut t1 = Slit2fnn::<f64>::new_type1(Config::default()).unwrap();
    assert!(matches!(
        t1.restore(&snap),
        Err(Error::KindMismatch {
            expected: Kind::Type1,
            found: Kind::Type2
        })
    ));
}

#[cfg(feature = "serde")]
#[test]
fn snapshot_survives_json_bit_for_bit() {
    let mut a = trained();
    let json = serde_json::to_string(&a.snapshot()).unwrap();
    let snap: it2fnn::Snapshot<f64, 2, 2> = serde_json::from_str(&json).unwrap();
    assert_eq!(snap, a.snapshot());
    let mut b = Slit2fnn::<f64>::new(Config::default()).unwrap();
    b.restore(&snap).unwrap();
    assert_eq!(bits(&a), bits(&b));
    for _ in 0..100 {
        assert_eq!(
            a.step(0.01, 0.02, 1e-3).unwrap(),
            b.step(0.01, 0.02, 1e-3).unwrap()
        );
    }
    // f32 too, and a config round trip with defaults filled in.
    let c32: Config<f32> =
        serde_json::from_str(r#"{"beta": 3.0, "guards": {"q_epsilon": 0.2}}"#).unwrap();
    assert_eq!((c32.beta, c32.guards.q_epsilon, c32.kp), (3.0, 0.2, 80.0));
    assert!(
        serde_json::from_str::<Config<f64>>(r#"{"betta": 3.0}"#).is_err(),
        "unknown fields are errors"
    );
    // A corrupted snapshot is rejected by restore, not accepted.
    let bad = json.replacen("\"q\":", "\"q\":7.0,\"x\":", 1);
    if let Ok(s) = serde_json::from_str::<it2fnn::Snapshot<f64, 2, 2>>(&bad) {
        assert!(b.restore(&s).is_err());
    }
}

#[test]
fn type1_has_a_collapsed_fou_and_learns() {
    let mut t1 = Slit2fnn::<f64>::new_type1(Config::default()).unwrap();
    assert_eq!(t1.kind(), Kind::Type1);
    for _ in 0..200 {
        t1.step(0.02, 0.0, 1e-3).unwrap();
    }
    let l = t1.forward(0.01, 0.1).unwrap();
    assert_eq!(l.mu_e_lower, l.mu_e_upper);
    assert_eq!(l.y_l, l.y_r);
    assert!(
        l.tau_nn < 0.0,
        "it learned against the positive τ_PD: {}",
        l.tau_nn
    );
    let mut p = *t1.params();
    p.mf_e[0].alpha_lower = 0.001;
    assert!(t1.set_params(p).is_err(), "a type-1 network keeps α = 0");
}

/// Every allowed run-time grid reaches the controller with those const
/// generics; other counts name the input that is wrong.
#[test]
fn run_time_mf_counts_reach_the_const_generics() {
    use it2fnn::{MF_COUNTS, MfGrid, Params, with_mf_grid};
    struct Shape;
    impl MfGrid for Shape {
        type Output = (usize, usize, usize);
        fn build<const I: usize, const J: usize>(self) -> Self::Output {
            let p = Params::<f64, I, J>::initial(&Config::default());
            (p.mf_e.len(), p.mf_de.len(), p.f.len() * p.f[0].len())
        }
    }
    for i in MF_COUNTS {
        for j in MF_COUNTS {
            assert_eq!(with_mf_grid(i, j, Shape).unwrap(), (i, j, i * j));
        }
    }
    for (i, j, field) in [
        (1, 2, "mfs_e"),
        (6, 2, "mfs_e"),
        (2, 0, "mfs_de"),
        (3, 6, "mfs_de"),
    ] {
        match with_mf_grid(i, j, Shape) {
            Err(Error::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("({i}, {j}): {other:?}"),
        }
    }
}

// A learning step computes its memberships together with the base points'
// rates (one region test per ramp); its τ_NN must be the plain forward
// pass's, bit for bit, for states in every region of every ramp: inside,
// at zero, saturated at one, and on the breakpoints themselves.
#[test]
fn a_learning_step_outputs_the_forward_pass_of_the_state_before_it() {
    for ctl in [Slit2fnn::<f64>::new(Config::default()).unwrap(), trained()] {
        let c = ctl.params().mf_e[0].c_lower;
        let a = ctl.params().mf_e[0].alpha_lower;
        let cd = ctl.params().mf_de[0].c_lower;
        // Errors across and beyond the ramps, including where a numerator
        // c − α ± e is exactly 0 or 2c.
        let es = [
            0.0,
            0.3 * c,
            c - a,
            -(c - a),
            c + a,
            3.0 * c,
            -3.0 * c,
            1e-300,
            -1e30,
        ];
        let des = [0.0, 0.5 * cd, -2.0 * cd, 5.0 * cd, 1e-30];
        for &e in &es {
            for &de in &des {
                let mut c2 = ctl.clone();
                let expect = c2.forward(e, de).unwrap().tau_nn;
                let got = c2.step(e, de, 1e-3).map(|o| o.tau_nn);
                assert_eq!(
                    got.map(f64::to_bits),
                    Ok(expect.to_bits()),
                    "e {e}, de {de}"
                );
            }
        }
    }
    // ... and along a closed loop whose errors sweep the ramps.
    let mut ctl = Slit2fnn::<f32>::new(Config::default()).unwrap();
    for n in 0..3000 {
        let t = n as f32 * 1e-3;
        let (e, de) = (0.2 * (5.0 * t).sin(), 1.0 * (5.0 * t).cos());
        let expect = ctl.forward(e, de).unwrap().tau_nn;
        assert_eq!(
            ctl.step(e, de, 1e-3).unwrap().tau_nn.to_bits(),
            expect.to_bits(),
            "step {n}"
        );
    }
}
