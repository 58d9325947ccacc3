//! Sweeps and comparisons: the expansion into descriptions, the rows, and
//! that every run equals the same description run alone.
use delta_dyn::control::{ControllerKind, ControllerSpec, Gain};
use delta_dyn::sim::{Cancel, Noise, Preset, RunSpec};
use delta_run::compare::Comparison;
use delta_run::outputs::{Outputs, run};
use delta_run::overrides::RunOverrides;
use delta_run::sweep::{Axis, EmittedRun, Row, SweepAxes, SweepPlan, run_sweep};

/// The axes of `given` (column, values), the others not swept.
fn axes(given: &[(&str, Axis)]) -> SweepAxes {
    let mut a = SweepAxes::default();
    for (column, axis) in given {
        a.set(column, axis.clone()).unwrap();
    }
    a
}

fn base() -> RunSpec {
    RunSpec {
        duration_s: 0.3,
        ..RunSpec::preset(Preset::Sim1)
    }
}

#[test]
fn axes_parse_as_lists_or_ranges() {
    assert_eq!(
        "0, 2,5".parse::<Axis>(),
        Ok(Axis::Values(vec![0.0, 2.0, 5.0]))
    );
    assert_eq!("0.5..2".parse::<Axis>(), Ok(Axis::Range(0.5, 2.0)));
    for bad in ["", "a,b", "2..1", "0..inf", "1,,2"] {
        assert!(bad.parse::<Axis>().is_err(), "{bad}");
    }
}

#[test]
fn a_grid_is_every_combination_and_each_run_is_its_description() {
    let plan = SweepPlan {
        base: base(),
        controllers: vec![ControllerKind::Pd, ControllerKind::Slit2fnn],
        axes: axes(&[
            ("payload_kg", Axis::Values(vec![0.0, 2.0])),
            ("kp", Axis::Values(vec![60.0, 80.0, 100.0])),
            ("noise_std_rad", Axis::Values(vec![1e-4])),
        ]),
        ..SweepPlan::default()
    };
    let runs = plan.expand().unwrap();
    assert_eq!(runs.len(), 2 * 2 * 3);
    for (i, r) in runs.iter().enumerate() {
        assert_eq!(r.run, i);
        let point = i % 6;
        assert_eq!(
            r.spec.seed,
            base().seed + point as u64,
            "the noise follows the point"
        );
        assert_eq!(r.spec.payload_step().0, *r.point.get("payload_kg").unwrap());
        assert_eq!(
            r.spec.controller.pd_gains().unwrap().kp,
            *r.point.get("kp").unwrap()
        );
        assert_eq!(r.spec.noise, Some(Noise::from_q_std(1e-4)));
    }
    // The last axis varies fastest.
    let kps: Vec<f64> = runs[..3]
        .iter()
        .map(|r| *r.point.get("kp").unwrap())
        .collect();
    assert_eq!(kps, [60.0, 80.0, 100.0]);
    let ranged = SweepPlan {
        axes: axes(&[("beta", Axis::Range(1.0, 2.0))]),
        ..plan
    };
    assert!(ranged.expand().is_err(), "ranges need a Monte Carlo");
}

#[test]
fn monte_carlo_draws_are_seeded_and_in_range() {
    let plan = |seed| SweepPlan {
        base: RunSpec { seed, ..base() },
        controllers: vec![ControllerKind::Pd],
        axes: axes(&[
            ("payload_kg", Axis::Range(0.0, 5.0)),
            ("friction_scale", Axis::Values(vec![0.5, 2.0])),
        ]),
        monte_carlo: Some(50),
        ..SweepPlan::default()
    };
    let (a, b, c) = (
        plan(1).points().unwrap(),
        plan(1).points().unwrap(),
        plan(2).points().unwrap(),
    );
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert!(
        a.iter()
            .all(|p| (0.0..=5.0).contains(p.get("payload_kg").unwrap()))
    );
    assert!(
        a.iter()
            .all(|p| [0.5, 2.0].contains(p.get("friction_scale").unwrap()))
    );
    assert!(
        a.iter()
            .all(|p| p.get("kp").is_none() && p.get("beta").is_none())
    );
}

#[test]
fn written_runs_are_the_plans_runs_line_by_line() {
    let d = std::env::temp_dir().join(format!("delta-run-emit-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let plan = SweepPlan {
        base: base(),
        controllers: vec![ControllerKind::Pd, ControllerKind::Slit2fnn],
        axes: axes(&[("payload_kg", Axis::Values(vec![0.0, 2.0, 5.0]))]),
        ..SweepPlan::default()
    };
    let out = d.join("runs.jsonl");
    assert_eq!(plan.write_runs(&out, &Cancel::new()).unwrap(), Some(6));
    let written: Vec<EmittedRun> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let expanded: Vec<EmittedRun> = plan
        .expand()
        .unwrap()
        .iter()
        .map(EmittedRun::from)
        .collect();
    assert_eq!(written, expanded);
    // A plan its axes refuse leaves no file (and none half-written).
    let bad = SweepPlan {
        axes: axes(&[("beta", Axis::Range(1.0, 2.0))]),
        ..plan
    };
    let none = d.join("none.jsonl");
    assert!(bad.write_runs(&none, &Cancel::new()).is_err());
    assert!(!none.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sweep_rows_equal_single_runs_and_failures_are_rows() {
    let d = std::env::temp_dir().join(format!("delta-run-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let plan = SweepPlan {
        base: base(),
        controllers: vec![ControllerKind::Slit2fnn],
        // Allowed (≥ 0), and the run fails.
        axes: axes(&[("kd", Axis::Values(vec![5.0, 1e308]))]),
        ..SweepPlan::default()
    };
    let runs = plan.expand().unwrap();
    let out = d.join("rows.jsonl");
    let s = run_sweep(&runs, &out, &Cancel::new(), &|_| {}).unwrap();
    assert_eq!((s.done, s.failed, s.interrupted), (2, 1, false));
    let mut rows: Vec<Row> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    rows.sort_by_key(|r| r.run);
    let alone = run(runs[0].spec.clone(), &Outputs::default(), &Cancel::new()).unwrap();
    assert_eq!(
        rows[0].rmse_joint1_rad,
        Some(alone.report().unwrap().metrics.rmse.joint_rad[0])
    );
    assert!(
        rows[1]
            .error
            .as_deref()
            .unwrap()
            .contains("the simulation failed"),
        "{:?}",
        rows[1]
    );
    // CSV: a header and a row per run.
    let csv = d.join("rows.csv");
    run_sweep(&runs, &csv, &Cancel::new(), &|_| {}).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.starts_with("run,controller,payload_kg,"), "{text}");
    // A cancelled sweep writes no row but leaves a complete (empty) file.
    let cancel = Cancel::new();
    cancel.cancel();
    let s = run_sweep(&runs, &d.join("none.csv"), &cancel, &|_| {}).unwrap();
    assert!(s.interrupted && s.done == 0);
    assert!(d.join("none.csv").exists());
}

#[test]
fn compare_equals_each_run_alone() {
    let kinds = [
        ControllerKind::Pd,
        ControllerKind::ComputedTorque,
        ControllerKind::Slit2fnn,
    ];
    let over = RunOverrides::default()
        .with("spec", base())
        .and_then(|o| o.with("beta", 3.0))
        .unwrap();
    let c = Comparison::new(&over, &kinds).unwrap();
    c.validate().unwrap();
    let reports = c.run(&Cancel::new()).unwrap().unwrap();
    assert_eq!(reports.len(), 3);
    assert_eq!(
        c.unused_tuning,
        [
            (ControllerKind::Pd, vec!["beta"]),
            (ControllerKind::ComputedTorque, vec!["beta"])
        ]
    );
    let mut tuned = ControllerKind::Slit2fnn.default_spec();
    tuned.set_gain(Gain::Beta, 3.0);
    assert!(matches!(tuned, ControllerSpec::Slit2fnn(n) if n.it2fnn.beta == 3.0));
    let alone = run(
        RunSpec {
            controller: tuned,
            ..base()
        },
        &Outputs::default(),
        &Cancel::new(),
    )
    .unwrap();
    assert_eq!(reports[2].metrics, alone.report().unwrap().metrics);
}

#[test]
fn any_run_is_computed_without_the_runs_before_it() {
    let mc_axes = axes(&[
        ("payload_kg", Axis::Range(0.0, 5.0)),
        ("mass_scale", Axis::Values(vec![0.8, 1.0, 1.2])),
        ("kd", Axis::Range(4.0, 6.0)),
    ]);
    let mc = SweepPlan {
        base: RunSpec { seed: 17, ..base() },
        controllers: vec![ControllerKind::Pd, ControllerKind::T1fnn],
        axes: mc_axes.clone(),
        monte_carlo: Some(40),
        ..SweepPlan::default()
    };
    // The draws written out sequentially: seven per point, one per axis in
    // order (payload, friction, mass, noise, beta, kp, kd).
    let mut g = delta_dyn::sim::Gaussian::new(17);
    for pi in 0..40 {
        let u: Vec<f64> = (0..7).map(|_| g.uniform()).collect();
        let p = mc.point(pi);
        assert_eq!(p.get("payload_kg").copied(), Some(5.0 * u[0]));
        assert_eq!(
            p.get("mass_scale").copied(),
            Some([0.8, 1.0, 1.2][((u[2] * 3.0) as usize).min(2)])
        );
        assert_eq!(p.get("kd").copied(), Some(4.0 + 2.0 * u[6]));
        assert_eq!(
            (
                p.get("friction_scale").copied(),
                p.get("noise_std_rad").copied(),
                p.get("beta").copied(),
                p.get("kp").copied()
            ),
            (None, None, None, None)
        );
    }
    assert_eq!(mc.len().unwrap(), 80);
    let all = mc.expand().unwrap();
    assert_eq!(mc.run_at(57).unwrap(), all[57]);
    assert_eq!(all[57].controller, ControllerKind::T1fnn);
    assert_eq!(all[57].point, mc.point(17));
    // A grid: the last axis fastest.
    let grid = SweepPlan {
        axes: axes(&[
            ("payload_kg", Axis::Values(vec![0.0, 1.0])),
            ("friction_scale", Axis::Values(vec![0.5, 1.0, 2.0])),
            ("kp", Axis::Values(vec![70.0, 90.0])),
        ]),
        monte_carlo: None,
        ..mc
    };
    let mut want = Vec::new();
    for p in [0.0, 1.0] {
        for f in [0.5, 1.0, 2.0] {
            for k in [70.0, 90.0] {
                want.push((p, f, k));
            }
        }
    }
    let got: Vec<_> = grid
        .points()
        .unwrap()
        .iter()
        .map(|p| {
            (
                *p.get("payload_kg").unwrap(),
                *p.get("friction_scale").unwrap(),
                *p.get("kp").unwrap(),
            )
        })
        .collect();
    assert_eq!(got, want);
    assert_eq!(grid.len().unwrap(), 24);
    assert!(grid.run_at(24).is_err());
    // Absurd sizes are refused before anything is expanded.
    let huge = SweepPlan {
        monte_carlo: Some(1_000_000_000),
        ..grid
    };
    assert!(huge.len().is_err());
}

#[test]
fn a_plan_travels_as_json() {
    let plan = SweepPlan {
        base: base(),
        controllers: vec![ControllerKind::Pid],
        axes: axes(&[
            ("beta", Axis::Range(1.0, 3.0)),
            ("kp", Axis::Values(vec![80.0, 90.0])),
        ]),
        monte_carlo: Some(3),
        ..SweepPlan::default()
    };
    let text = serde_json::to_string(&plan).unwrap();
    let back: SweepPlan = serde_json::from_str(&text).unwrap();
    assert_eq!(back, plan);
    assert_eq!(back.expand().unwrap(), plan.expand().unwrap());
}

#[test]
fn an_axis_value_its_runs_would_refuse_is_refused_before_any_run() {
    let plan = |axes: SweepAxes| SweepPlan {
        base: base(),
        controllers: vec![ControllerKind::Pd, ControllerKind::Slit2fnn],
        axes,
        monte_carlo: Some(3),
        ..SweepPlan::default()
    };
    // A range's end, a grid's smallest or largest value: the error names
    // the axis and the value, and holds why a run would be refused.
    for (axes, axis, value) in [
        (
            axes(&[("noise_std_rad", Axis::Range(-1e-3, 1e-3))]),
            "noise_std_rad",
            -1e-3,
        ),
        (
            axes(&[("payload_kg", Axis::Values(vec![1.0, -2.0, 3.0]))]),
            "payload_kg",
            -2.0,
        ),
        (axes(&[("kd", Axis::Values(vec![5.0, -0.5]))]), "kd", -0.5),
    ] {
        match plan(axes).expand() {
            Err(delta_dyn::Error::InAxis {
                axis: a, value: v, ..
            }) => assert_eq!((a, v), (axis, value)),
            other => panic!("{axis}: {other:?}"),
        }
    }
    // A base no run could take is the base's error, not the axis'.
    let mut bad_base = plan(axes(&[("payload_kg", Axis::Values(vec![0.0, 1.0]))]));
    bad_base.base.dt_s = 0.0;
    match bad_base.expand() {
        Err(delta_dyn::Error::InvalidParam { field, .. }) => assert_eq!(field, "dt_s"),
        other => panic!("{other:?}"),
    }
    // Values inside every range pass, and the runs are the same as without
    // the check.
    let ok = plan(axes(&[("noise_std_rad", Axis::Range(0.0, 1e-3))]));
    assert_eq!(ok.expand().unwrap().len(), 6);
}
