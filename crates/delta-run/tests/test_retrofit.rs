//! The retrofit study: SLIT2FNN beside an existing PD drive removes most
//! of the drive's error on the ideal actuator, the torque limit binds where
//! the study says, a PID drive's own anti-windup matters under a long
//! saturation, `--out` writes every run's log and the table, and
//! `docs/RETROFIT.md` shows what the study computes.
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, NullSink, RunSpec};
use delta_run::retrofit::{
    RETROFIT_SCENARIOS, RetrofitCase, RetrofitDrive, RetrofitStudy, TABLE_FILES, retrofit_markdown,
    retrofit_scenario,
};

fn mean(v: [f64; 3]) -> f64 {
    v.iter().sum::<f64>() / 3.0
}

#[test]
fn the_study_is_what_its_doc_shows_and_the_network_helps_the_drive() {
    let rows = RetrofitStudy::default()
        .run(None, "test", &Cancel::new())
        .unwrap()
        .unwrap();
    assert_eq!(
        rows.len(),
        RETROFIT_SCENARIOS.len() * RetrofitDrive::ALL.len() * RetrofitCase::ALL.len()
    );
    for r in rows.iter().filter(|r| r.drive == RetrofitDrive::Pd) {
        match r.case {
            // Measured 55–74 %.
            RetrofitCase::Ideal => assert!(r.improvement > 0.5, "{r:?}"),
            RetrofitCase::TorqueLimit | RetrofitCase::All => {
                assert!(r.limited_periods > 0, "the limit binds: {r:?}");
                assert!(r.saturation_frozen > 0, "{r:?}");
                assert!(r.improvement > 0.1, "{r:?}");
            }
            // Too little torque for any controller (sim 1: limited in
            // 7,961 of 8,000 periods): the network still does not harm.
            RetrofitCase::LongSaturation => {
                assert!(r.limited_periods > 0, "the limit binds: {r:?}");
                assert!(r.saturation_frozen > 0, "{r:?}");
                assert!(r.improvement > 0.0, "{r:?}");
            }
            RetrofitCase::TorqueLimitUnreported => assert_eq!(r.saturation_frozen, 0),
            _ => assert!(r.improvement > 0.4, "{r:?}"),
        }
    }
    // Every drive sees the same actuator: the PD drive's limits.
    for r in &rows {
        let pd = rows
            .iter()
            .find(|x| x.scenario == r.scenario && x.case == r.case && x.drive == RetrofitDrive::Pd)
            .unwrap();
        assert_eq!(r.torque_limit_nm, pd.torque_limit_nm);
    }
    // A PID drive's own anti-windup: the same as without it where nothing
    // limits the torque (bit for bit), and under sim 3's long saturation
    // (the lower limit, held after the payload step) the PID's error and
    // the periods limited fall (measured 62.56 -> 60.63 mrad, 3,337 ->
    // 2,766 periods with the network).
    let find = |scenario: &str, drive, case| {
        rows.iter()
            .find(|r| r.scenario == scenario && r.drive == drive && r.case == case)
            .unwrap()
    };
    for scenario in RETROFIT_SCENARIOS {
        let (plain, aw) = (
            find(scenario, RetrofitDrive::Pid, RetrofitCase::Ideal),
            find(scenario, RetrofitDrive::PidAntiWindup, RetrofitCase::Ideal),
        );
        assert_eq!(plain.drive_rmse_rad, aw.drive_rmse_rad, "{scenario}");
        assert_eq!(plain.retrofit_rmse_rad, aw.retrofit_rmse_rad, "{scenario}");
    }
    let (plain, aw) = (
        find("sim3", RetrofitDrive::Pid, RetrofitCase::LongSaturation),
        find(
            "sim3",
            RetrofitDrive::PidAntiWindup,
            RetrofitCase::LongSaturation,
        ),
    );
    assert!(
        mean(aw.drive_rmse_rad) < 0.99 * mean(plain.drive_rmse_rad),
        "{aw:?} against {plain:?}"
    );
    assert!(
        aw.limited_periods < plain.limited_periods,
        "{aw:?} against {plain:?}"
    );
    // Learning from the PID drive's P and D parts alone lets the network
    // take a share beside it (measured: sim 3 ideal 21 %, pick-and-place
    // with encoder, delay and limit 33 %), where learning from its whole
    // command gives 5 % and -0 %.
    let share = |scenario, drive, case| find(scenario, drive, case).improvement;
    assert!(
        share(
            "sim3",
            RetrofitDrive::PidAntiWindupLearnPd,
            RetrofitCase::Ideal
        ) > 0.15
    );
    assert!(share("sim3", RetrofitDrive::PidAntiWindup, RetrofitCase::Ideal) < 0.1);
    assert!(
        share(
            "pick-place",
            RetrofitDrive::PidAntiWindupLearnPd,
            RetrofitCase::All
        ) > 0.2
    );
    // With a payload the limit first binds at or after the payload step.
    for r in rows.iter().filter(|r| r.case == RetrofitCase::TorqueLimit) {
        if r.scenario == "sim3" || r.scenario == "pick-place" {
            assert!(r.first_limited_s.unwrap() >= 4.0, "{r:?}");
        }
    }
    // The PD drive alone on the ideal actuator is the PD controller.
    for r in rows
        .iter()
        .filter(|r| r.case == RetrofitCase::Ideal && r.drive == RetrofitDrive::Pd)
    {
        let pd = RunSpec {
            controller: ControllerKind::Pd.default_spec(),
            ..retrofit_scenario(&r.scenario).unwrap()
        };
        let rep = pd
            .validate()
            .unwrap()
            .run(&mut NullSink, &Cancel::new())
            .unwrap();
        assert_eq!(
            rep.window.rmse.joint_rad, r.drive_rmse_rad,
            "{}",
            r.scenario
        );
    }
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/RETROFIT.md"
    ))
    .unwrap();
    let table = retrofit_markdown(&rows);
    assert!(
        doc.contains(&table),
        "docs/RETROFIT.md does not show what `delta-cli retrofit` computes; regenerate its table:\n{table}"
    );
}

#[test]
fn bad_study_settings_are_refused_before_any_run() {
    for (s, field) in [
        (
            RetrofitStudy {
                limit_fraction: 0.0,
                ..RetrofitStudy::default()
            },
            "limit_fraction",
        ),
        (
            RetrofitStudy {
                limit_fraction: f64::NAN,
                ..RetrofitStudy::default()
            },
            "limit_fraction",
        ),
        (
            RetrofitStudy {
                encoder_counts: 1,
                ..RetrofitStudy::default()
            },
            "encoder_counts",
        ),
        (
            RetrofitStudy {
                delay_periods: 5000,
                ..RetrofitStudy::default()
            },
            "delay_periods",
        ),
        (
            RetrofitStudy {
                long_limit_fraction: 1.5,
                ..RetrofitStudy::default()
            },
            "long_limit_fraction",
        ),
        (
            RetrofitStudy {
                slew_nm_per_s: -1.0,
                ..RetrofitStudy::default()
            },
            "slew_nm_per_s",
        ),
        (
            RetrofitStudy {
                log_rate_hz: Some(5000.0),
                ..RetrofitStudy::default()
            },
            "log_rate_hz",
        ),
    ] {
        let e = s.run(None, "test", &Cancel::new()).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    assert!(retrofit_scenario("sim4").is_err());
}

/// `--out`: every run's log, readable, and the table beside them; a file
/// where the folder should be is refused before any run.
#[test]
fn the_study_writes_every_runs_log_and_its_table() {
    let dir = std::env::temp_dir().join(format!("delta-run-retrofit-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("study");
    let rows = RetrofitStudy::default()
        .run(Some(&out), "test", &Cancel::new())
        .unwrap()
        .unwrap();
    let logs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".mcap"))
        .collect();
    assert_eq!(logs.len(), 2 * rows.len());
    // Each log's own metrics are its row's.
    for r in rows.iter().filter(|r| r.scenario == "sim3") {
        for (who, rmse) in [
            ("alone", r.drive_rmse_rad),
            ("slit2fnn", r.retrofit_rmse_rad),
        ] {
            let name = format!("sim3-{}-{}-{who}.mcap", r.drive.name(), r.case.slug());
            let i = delta_log::inspect(&out.join(&name)).unwrap();
            let logged = i.rmse_joint_rad.unwrap();
            for j in 0..3 {
                assert!(
                    (logged[j] - rmse[j]).abs() < 1e-12,
                    "{name}: {logged:?} against {rmse:?}"
                );
            }
            // The drive's channels are there.
            for topic in ["/measured", "/actuator"] {
                assert!(i.channels.contains_key(topic), "{name} {topic}");
            }
        }
    }
    let md = std::fs::read_to_string(out.join(TABLE_FILES[0])).unwrap();
    assert_eq!(md, retrofit_markdown(&rows));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(TABLE_FILES[1])).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), rows.len());

    // A file where the folder goes: refused, nothing run.
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let e = RetrofitStudy::default()
        .run(Some(&file), "test", &Cancel::new())
        .unwrap_err();
    assert!(e.to_string().contains("a-file"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
