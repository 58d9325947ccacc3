//! Scenarios: computed torque ties trajectory derivatives, IK and dynamics
//! together; the presets are the paper's; events happen when they should;
//! the learning controller beats PD; bad settings are errors.
use delta_dyn::*;
use std::sync::Arc;

fn robot() -> Delta {
    Delta::new(DeltaParams::default()).unwrap()
}

#[test]
fn exact_computed_torque_tracks_circle_and_helix() {
    for traj in [
        Arc::new(Circle::paper()) as Arc<dyn Trajectory>,
        Arc::new(Circle::helix()),
    ] {
        let sc = Scenario {
            window_from_s: 1.0,
            ..Scenario::new("ct", robot(), traj, 8.0)
        };
        let mut ct = ComputedTorque::new(40.0, robot().params(), 1.0).unwrap();
        let s = sc.run(&mut ct, None, &mut NullSink).unwrap();
        for (j, e) in s.window.rmse_joint_rad.iter().enumerate() {
            // Measured ~2e-6 rad.
            assert!(
                *e < 1e-4,
                "{}: joint {} RMSE {e} after the first second",
                sc.trajectory.name(),
                j + 1
            );
        }
        // The robot starts at rest while the reference moves: a visible
        // error in the first second.
        assert!(s.metrics.max_abs_error_joint_rad.iter().any(|&e| e > 1e-3));
    }
}

#[test]
fn presets_match_notes_section_7() {
    let home = Vector3::new(0.0, 0.0, -0.6769);
    for (sc, dur) in [
        (Scenario::sim1(robot()), 8.0),
        (Scenario::sim2(robot()), 16.0),
        (Scenario::sim3(robot()), 8.0),
    ] {
        assert_eq!(sc.duration_s, dur);
        assert_eq!(sc.dt_s, 1e-3);
        let mut rec = Recorder::new();
        let mut pd = Pd::default();
        let mut sl = LearningJoints::<2, 2>::type2(it2fnn::Config::default()).unwrap();
        sc.run(&mut pd, Some(&mut sl), &mut rec).unwrap();
        let first = rec.samples[0];
        assert!(
            (first.x - home).norm() < 1e-12,
            "{} starts at the home",
            sc.name
        );
        assert_eq!(first.qd, Vector3::zeros(), "{} starts at rest", sc.name);
        assert_eq!(rec.samples.len(), (dur / 1e-3) as usize);
        match sc.name.as_str() {
            "sim2" => {
                for s in &rec.samples {
                    assert_eq!(
                        s.controller,
                        usize::from(s.t >= 8.0 - 1e-9),
                        "switch at 8 s (t = {})",
                        s.t
                    );
                    assert_eq!(s.learning.is_some(), s.t >= 8.0 - 1e-9);
                }
            }
            "sim3" => {
                for s in &rec.samples {
                    assert_eq!(
                        s.payload_kg,
                        if s.t >= 4.0 { 2.0 } else { 0.0 },
                        "payload at t = {}",
                        s.t
                    );
                }
            }
            _ => assert!(
                rec.samples
                    .iter()
                    .all(|s| s.payload_kg == 0.0 && s.controller == 0)
            ),
        }
    }
}

#[test]
fn slit2fnn_beats_pd_on_sim1_and_takes_over() {
    let sc = Scenario::sim1(robot());
    let pd = sc.run(&mut Pd::default(), None, &mut NullSink).unwrap();
    let mut sl = LearningJoints::<2, 2>::type2(it2fnn::Config::default()).unwrap();
    let s = sc.run(&mut sl, None, &mut NullSink).unwrap();
    for j in 0..3 {
        assert!(
            s.metrics.rmse_joint_rad[j] < 0.4 * pd.metrics.rmse_joint_rad[j],
            "joint {}: {:?} vs {:?}",
            j + 1,
            s.metrics,
            pd.metrics
        );
    }
    let t = s.takeover_time_s.expect("the network takes over");
    assert!(t > 0.1 && t < 4.0, "takeover at {t} s");
    assert!(pd.takeover_time_s.is_none());
    assert!(s.guard_counts.is_some() && pd.guard_counts.is_none());
}

#[test]
fn summary_metrics_equal_metrics_recomputed_from_the_samples() {
    let sc = Scenario::sim3(robot());
    let mut rec = Recorder::new();
    let mut sl = LearningJoints::<2, 2>::type2(it2fnn::Config::default()).unwrap();
    let s = sc.run(&mut sl, None, &mut rec).unwrap();
    let m = metrics_of(&rec.samples, 0.0, f64::INFINITY);
    assert_eq!(m.rmse_joint_rad, s.metrics.rmse_joint_rad);
    assert_eq!(m.rmse_position_m, s.metrics.rmse_position_m);
    // Independent RMSE of joint 1.
    let n = rec.samples.len() as f64;
    let r1 = (rec
        .samples
        .iter()
        .map(|x| (x.q_ref[0] - x.q[0]).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!((r1 - s.metrics.rmse_joint_rad[0]).abs() < 1e-15);
    // τ = τ_PD − τ_NN at every step (no disturbance here).
    assert!(
        rec.samples
            .iter()
            .all(|x| (x.tau - (x.tau_pd - x.tau_nn)).norm() < 1e-12)
    );
}

#[test]
fn noise_is_seeded_and_disturbances_act() {
    let base = Scenario::sim1(robot());
    let noisy = Scenario {
        noise: Some(Noise {
            q_std_rad: 1e-3,
            qd_std_rad_s: 1e-2,
            seed: 7,
        }),
        ..base.clone()
    };
    let a = noisy.run(&mut Pd::default(), None, &mut NullSink).unwrap();
    let b = noisy.run(&mut Pd::default(), None, &mut NullSink).unwrap();
    let c = base.run(&mut Pd::default(), None, &mut NullSink).unwrap();
    assert_eq!(a, b, "same seed, same run");
    assert_ne!(a.metrics, c.metrics);
    let kicked = Scenario {
        events: vec![Event::Disturbance {
            from_s: 2.0,
            to_s: 2.2,
            torque_nm: [5.0, 0.0, 0.0],
        }],
        ..base.clone()
    };
    let mut rec = Recorder::new();
    kicked.run(&mut Pd::default(), None, &mut rec).unwrap();
    let s = rec.samples.iter().find(|s| s.t >= 2.1).unwrap();
    assert!((s.tau - s.tau_pd - Vector3::new(5.0, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn bad_settings_are_errors() {
    let sc = Scenario::sim1(robot());
    let bad = [
        Scenario {
            duration_s: 0.0,
            ..sc.clone()
        },
        Scenario {
            dt_s: -1e-3,
            ..sc.clone()
        },
        Scenario {
            substeps: 0,
            ..sc.clone()
        },
        Scenario {
            payload_kg: -1.0,
            ..sc.clone()
        },
        Scenario {
            events: vec![Event::Payload {
                at_s: 1.0,
                kg: f64::NAN,
            }],
            ..sc.clone()
        },
    ];
    let fields = [
        "duration_s",
        "dt_s",
        "substeps",
        "payload_kg",
        "payload event kg",
    ];
    for (s, f) in bad.iter().zip(fields) {
        match s.run(&mut Pd::default(), None, &mut NullSink) {
            Err(Error::InvalidParam { field, .. }) => assert_eq!(field, f),
            other => panic!("{f}: expected InvalidParam, got {other:?}"),
        }
    }
    let far = Scenario::new(
        "far",
        robot(),
        Arc::new(Circle {
            center: [0.4, 0.0],
            radius: 0.4,
            ..Circle::paper()
        }),
        8.0,
    );
    assert!(matches!(
        far.run(&mut Pd::default(), None, &mut NullSink),
        Err(Error::LeavesWorkspace { .. })
    ));
    assert!(matches!(
        Pd::new(-1.0, 5.0),
        Err(Error::InvalidParam { field: "kp", .. })
    ));
    assert!(matches!(
        ComputedTorque::new(40.0, robot().params(), 0.0),
        Err(Error::InvalidParam {
            field: "mass_scale",
            ..
        })
    ));
    assert!(learning_controller(it2fnn::Kind::Type2, 6, 2, it2fnn::Config::default()).is_err());
}

#[test]
fn every_controller_runs_pick_place() {
    let sc = Scenario::new("pick-place", robot(), Arc::new(PickPlace::default()), 4.0);
    let p = robot().params().clone();
    let mut ctls: Vec<Box<dyn Controller>> = vec![
        Box::new(Pd::default()),
        Box::new(Pid::default()),
        Box::new(PdGravity::new(Pd::default(), &p, 1.0).unwrap()),
        Box::new(ComputedTorque::new(40.0, &p, 1.2).unwrap()),
        learning_controller(it2fnn::Kind::Type2, 3, 3, it2fnn::Config::default()).unwrap(),
        learning_controller(it2fnn::Kind::Type1, 2, 2, it2fnn::Config::default()).unwrap(),
    ];
    let pd = sc.run(&mut Pd::default(), None, &mut NullSink).unwrap();
    for c in ctls.iter_mut() {
        let s = sc.run(c.as_mut(), None, &mut NullSink).unwrap();
        let worst = s.metrics.rmse_joint_rad.iter().cloned().fold(0.0, f64::max);
        assert!(worst.is_finite() && worst < 0.1, "{}: {worst}", c.name());
        if c.name() != "pd" {
            assert!(
                worst
                    < pd.metrics
                        .rmse_joint_rad
                        .iter()
                        .cloned()
                        .fold(0.0, f64::max),
                "{} beats PD",
                c.name()
            );
        }
    }
}

#[test]
fn run_settings_switch_and_window() {
    let s = RunSettings {
        switch_at_s: Some(3.0),
        duration_s: 4.0,
        trajectory: "circle".into(),
        payload_kg: 0.0,
        ..RunSettings::default()
    };
    let r = s.run(&mut NullSink).unwrap();
    assert_eq!(r.window.from_s, 3.0, "the window starts at the switch");
    assert_eq!(r.controller, "pd+slit2fnn");
    assert!(r.takeover_time_s.is_none_or(|t| t >= 3.0));
    // The presets are recognized by name.
    assert_eq!(
        RunSettings::preset("sim2", ControllerKind::Slit2fnn)
            .unwrap()
            .preset_name(),
        Some("sim2")
    );
    assert_eq!(RunSettings::default().preset_name(), Some("sim3"));
    assert_eq!(s.preset_name(), None);
    assert!(RunSettings::preset("sim4", ControllerKind::Pd).is_err());
}
