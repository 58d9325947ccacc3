//! Runs: computed torque ties trajectory derivatives, IK and dynamics
//! together; the presets are the paper's; events happen when they should;
//! the learning controller beats PD; cancellation stops a run.

use delta_dyn::control::{
    ComputedTorqueConfig, ControlInput, ControlOutput, Controller, ControllerKind, ControllerSpec,
    Gain, NetworkConfig,
};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{
    Cancel, Event, Noise, NullSink, Preset, Recorder, Report, RunSpec, Sample, Sink, metrics_of,
};
use delta_dyn::{Error, Vector3};

fn run_with(spec: RunSpec, ctl: &mut dyn Controller, sink: &mut dyn Sink) -> Report {
    spec.validate()
        .unwrap()
        .run_with(ctl, None, sink, &Cancel::new())
        .unwrap()
}

fn run(spec: RunSpec, sink: &mut dyn Sink) -> Report {
    spec.validate().unwrap().run(sink, &Cancel::new()).unwrap()
}

fn with(kind: ControllerKind, preset: Preset) -> RunSpec {
    RunSpec {
        controller: kind.default_spec(),
        ..RunSpec::preset(preset)
    }
}

#[test]
fn exact_computed_torque_tracks_circle_and_helix() {
    for traj in [TrajectorySpec::Circle {}, TrajectorySpec::Helix {}] {
        let spec = RunSpec {
            trajectory: traj.clone(),
            controller: ControllerKind::ComputedTorque.default_spec(),
            ..RunSpec::default()
        };
        let mut rec = Recorder::new();
        let r = run(spec, &mut rec);
        let after = metrics_of(&rec.samples, 1.0, f64::INFINITY);
        for (j, e) in after.rmse.joint_rad.iter().enumerate() {
            // Measured ~2e-6 rad.
            assert!(
                *e < 1e-4,
                "{}: joint {} RMSE {e} after the first second",
                traj.name(),
                j + 1
            );
        }
        // The robot starts at rest while the reference moves: a visible
        // error in the first second.
        assert!(r.metrics.max_abs_error_joint_rad.iter().any(|&e| e > 1e-3));
    }
}

#[test]
fn presets_are_the_papers_experiments() {
    let home = Vector3::new(0.0, 0.0, -0.6769);
    for (p, dur) in [
        (Preset::Sim1, 8.0),
        (Preset::Sim2, 16.0),
        (Preset::Sim3, 8.0),
    ] {
        let spec = RunSpec::preset(p);
        assert_eq!(spec.duration_s, dur);
        assert_eq!(spec.dt_s, 1e-3);
        assert_eq!(spec.display_name(), p.name());
        let mut rec = Recorder::new();
        let r = run(spec, &mut rec);
        let first = rec.samples[0];
        assert!((first.x - home).norm() < 1e-12, "{p:?} starts at the home");
        assert_eq!(first.qd, Vector3::zeros(), "{p:?} starts at rest");
        assert_eq!(rec.samples.len(), (dur / 1e-3) as usize);
        match p {
            Preset::Sim2 => {
                assert_eq!(r.controller, "pd+slit2fnn");
                assert_eq!(r.window.from_s, 8.0, "the window starts at the switch");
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
            Preset::Sim3 => {
                assert_eq!(r.payload_kg, 2.0);
                for s in &rec.samples {
                    assert_eq!(
                        s.payload_kg,
                        if s.t >= 4.0 { 2.0 } else { 0.0 },
                        "payload at t = {}",
                        s.t
                    );
                }
            }
            Preset::Sim1 => assert!(
                rec.samples
                    .iter()
                    .all(|s| s.payload_kg == 0.0 && s.controller == 0)
            ),
        }
    }
}

#[test]
fn the_pd_before_a_switch_has_the_controllers_gains() {
    // Before the switch only PD runs: a SLIT2FNN with K_P 120 and a PD with
    // K_P 120 give the same first 3 s; after it they differ.
    let tuned = |kind: ControllerKind| {
        let mut c = kind.default_spec();
        c.set_gain(Gain::Kp, 120.0);
        RunSpec {
            controller: c,
            switch_at_s: Some(3.0),
            duration_s: 4.0,
            trajectory: TrajectorySpec::Circle {},
            ..RunSpec::default()
        }
    };
    let (mut a, mut b) = (Recorder::new(), Recorder::new());
    run(tuned(ControllerKind::Slit2fnn), &mut a);
    run(tuned(ControllerKind::Pd), &mut b);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        if x.t < 3.0 {
            assert_eq!(x.tau, y.tau, "t = {}", x.t);
        }
    }
    assert_ne!(a.samples.last().unwrap().tau, b.samples.last().unwrap().tau);
    // And differ from the default gains.
    let mut c = Recorder::new();
    run(
        RunSpec {
            controller: ControllerKind::Pd.default_spec(),
            ..tuned(ControllerKind::Pd)
        },
        &mut c,
    );
    assert_ne!(c.samples[100].tau, b.samples[100].tau);
}

#[test]
fn slit2fnn_beats_pd_on_sim1_and_takes_over() {
    let pd = run(with(ControllerKind::Pd, Preset::Sim1), &mut NullSink);
    let s = run(RunSpec::preset(Preset::Sim1), &mut NullSink);
    for j in 0..3 {
        assert!(
            s.metrics.rmse.joint_rad[j] < 0.4 * pd.metrics.rmse.joint_rad[j],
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
fn report_metrics_equal_metrics_recomputed_from_the_samples() {
    let mut rec = Recorder::new();
    let s = run(RunSpec::preset(Preset::Sim3), &mut rec);
    let m = metrics_of(&rec.samples, 0.0, f64::INFINITY);
    assert_eq!(m.rmse, s.metrics.rmse);
    assert_eq!(s.metrics.samples, 8000);
    // Independent RMSE of joint 1.
    let n = rec.samples.len() as f64;
    let r1 = (rec
        .samples
        .iter()
        .map(|x| (x.q_ref[0] - x.q[0]).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!((r1 - s.metrics.rmse.joint_rad[0]).abs() < 1e-15);
    // τ = τ_PD − τ_NN at every step (no disturbance here).
    assert!(
        rec.samples
            .iter()
            .all(|x| (x.tau - (x.tau_pd - x.tau_nn)).norm() < 1e-12)
    );
}

#[test]
fn noise_is_seeded_and_disturbances_act() {
    let base = with(ControllerKind::Pd, Preset::Sim1);
    let noisy = RunSpec {
        noise: Some(Noise {
            q_std_rad: 1e-3,
            qd_std_rad_s: 1e-2,
        }),
        seed: 7,
        ..base.clone()
    };
    let strip = |mut r: Report| {
        r.wall_time_s = 0.0;
        r.real_time_factor = 0.0;
        r
    };
    let a = strip(run(noisy.clone(), &mut NullSink));
    let b = strip(run(noisy.clone(), &mut NullSink));
    let c = run(base.clone(), &mut NullSink);
    let d = run(RunSpec { seed: 8, ..noisy }, &mut NullSink);
    assert_eq!(a, b, "same seed, same run");
    assert_ne!(a.metrics, c.metrics);
    assert_ne!(a.metrics, d.metrics, "another seed, other noise");
    let kicked = RunSpec {
        events: vec![Event::Disturbance {
            from_s: 2.0,
            to_s: 2.2,
            torque_nm: [5.0, 0.0, 0.0],
        }],
        ..base
    };
    let mut rec = Recorder::new();
    run(kicked, &mut rec);
    let s = rec.samples.iter().find(|s| s.t >= 2.1).unwrap();
    assert!((s.tau - s.tau_pd - Vector3::new(5.0, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn every_controller_runs_pick_place() {
    let pick = |c: ControllerSpec| RunSpec {
        trajectory: TrajectorySpec::PickPlace(PickPlace::default()),
        duration_s: 4.0,
        controller: c,
        ..RunSpec::default()
    };
    let pd = run(pick(ControllerKind::Pd.default_spec()), &mut NullSink);
    let worst = |r: &Report| r.metrics.rmse.joint_rad.iter().cloned().fold(0.0, f64::max);
    let mut specs: Vec<ControllerSpec> = ControllerKind::ALL
        .iter()
        .map(|k| k.default_spec())
        .collect();
    specs.push(ControllerSpec::ComputedTorque(ComputedTorqueConfig {
        mass_scale: 1.2,
        ..Default::default()
    }));
    specs.push(ControllerSpec::Slit2fnn(NetworkConfig {
        mfs_e: 3,
        mfs_de: 3,
        ..Default::default()
    }));
    for c in specs {
        let r = run(pick(c), &mut NullSink);
        assert!(
            worst(&r).is_finite() && worst(&r) < 0.1,
            "{c:?}: {}",
            worst(&r)
        );
        if c.kind() != ControllerKind::Pd {
            assert!(worst(&r) < worst(&pd), "{} beats PD", r.controller);
        }
    }
}

#[test]
fn custom_controllers_run_through_run_with() {
    // A controller of one's own on the trait: here PD written again, which
    // must equal the built-in PD to the bit.
    struct MyPd;
    impl Controller for MyPd {
        fn name(&self) -> &str {
            "my-pd"
        }
        fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
            let tau = i.e() * 80.0 + i.de() * 5.0;
            Ok(ControlOutput {
                tau,
                tau_pd: tau,
                tau_nn: Vector3::zeros(),
            })
        }
        fn reset(&mut self) {}
    }
    let spec = with(ControllerKind::Pd, Preset::Sim3);
    let mine = run_with(spec.clone(), &mut MyPd, &mut NullSink);
    let builtin = run(spec, &mut NullSink);
    assert_eq!(mine.controller, "my-pd");
    assert_eq!(mine.metrics, builtin.metrics);
}

#[test]
fn a_cancelled_run_stops_at_the_next_step() {
    /// Cancels the token once the run reaches 1 s.
    struct CancelAt(Cancel, usize);
    impl Sink for CancelAt {
        fn record(&mut self, s: &Sample) -> Result<(), Error> {
            self.1 += 1;
            if s.t >= 1.0 {
                self.0.cancel();
            }
            Ok(())
        }
    }
    let token = Cancel::new();
    let mut sink = CancelAt(token.clone(), 0);
    let r = RunSpec::preset(Preset::Sim1)
        .validate()
        .unwrap()
        .run(&mut sink, &token);
    match r {
        Err(Error::Interrupted { time }) => assert!((time - 1.001).abs() < 1e-9, "{time}"),
        other => panic!("expected an interruption, got {other:?}"),
    }
    assert_eq!(sink.1, 1001);
}

/// A bounded recorder (the plots') keeps at most its bound however long
/// the run, evenly spaced from the first sample on.
#[test]
fn a_bounded_recorder_thins_evenly_and_stays_bounded() {
    let mut rec = Recorder::every(3).at_most(10);
    for k in 0..10_000 {
        let z = delta_dyn::Vector3::zeros();
        let s = Sample {
            t: k as f64,
            q: z,
            q_ref: z,
            qd: z,
            qd_ref: z,
            x: z,
            x_ref: z,
            tau: z,
            tau_pd: z,
            tau_nn: z,
            payload_kg: 0.0,
            controller: 0,
            learning: None,
            actuator: Default::default(),
        };
        rec.record(&s).unwrap();
    }
    let t: Vec<f64> = rec.samples.iter().map(|s| s.t).collect();
    assert!(t.len() <= 10 && t.len() >= 5, "{t:?}");
    assert_eq!(t[0], 0.0);
    let step = t[1] - t[0];
    assert!(t.windows(2).all(|w| w[1] - w[0] == step), "{t:?}");
    assert!(
        step % 3.0 == 0.0 && *t.last().unwrap() + 2.0 * step > 9_999.0 - step,
        "{t:?}"
    );
}
