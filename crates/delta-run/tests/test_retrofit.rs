//! The retrofit study: SLIT2FNN beside an existing drive removes most of
//! the drive's error on the ideal actuator, the torque limit binds where
//! the study says, and `docs/RETROFIT.md` shows what the study computes.
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, NullSink, RunSpec};
use delta_run::retrofit::{RetrofitCase, RetrofitStudy, retrofit_markdown, retrofit_scenario};

#[test]
fn the_study_is_what_its_doc_shows_and_the_network_helps_the_drive() {
    let rows = RetrofitStudy::default()
        .run(&Cancel::new())
        .unwrap()
        .unwrap();
    assert_eq!(rows.len(), 4 * RetrofitCase::ALL.len());
    for r in &rows {
        match r.case {
            // Measured 55–74 %.
            RetrofitCase::Ideal => assert!(r.improvement > 0.5, "{r:?}"),
            RetrofitCase::TorqueLimit | RetrofitCase::All => {
                assert!(r.limited_periods > 0, "the limit binds: {r:?}");
                assert!(r.saturation_frozen > 0, "{r:?}");
                assert!(r.improvement > 0.1, "{r:?}");
            }
            RetrofitCase::TorqueLimitUnreported => assert_eq!(r.saturation_frozen, 0),
            _ => assert!(r.improvement > 0.4, "{r:?}"),
        }
    }
    // With a payload the limit first binds at or after the payload step.
    for r in rows.iter().filter(|r| r.case == RetrofitCase::TorqueLimit) {
        if r.scenario == "sim3" || r.scenario == "pick-place" {
            assert!(r.first_limited_s.unwrap() >= 4.0, "{r:?}");
        }
    }
    // The drive alone on the ideal actuator is the PD controller.
    for r in rows.iter().filter(|r| r.case == RetrofitCase::Ideal) {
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
    ] {
        let e = s.run(&Cancel::new()).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    assert!(retrofit_scenario("sim4").is_err());
}
