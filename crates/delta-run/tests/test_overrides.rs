//! Filling a description from a base and options: what the CLI's flags
//! and Python's keywords do.
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, ControllerSpec, PdGains, Tuning};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Preset, RunSpec};
use delta_run::{Base, RunOverrides, controller_for, load_spec, parse_trajectory};

fn over(base: Base) -> RunOverrides {
    RunOverrides {
        base,
        ..RunOverrides::default()
    }
}

#[test]
fn a_preset_stays_named_until_its_scenario_changes() {
    let sim3 = over(Base::Preset(Preset::Sim3));
    assert_eq!(sim3.spec().unwrap(), RunSpec::preset(Preset::Sim3));
    let pd = RunOverrides {
        controller: Some(ControllerKind::Pd),
        ..sim3.clone()
    }
    .spec()
    .unwrap();
    assert_eq!(pd.display_name(), "sim3", "another controller: still sim 3");
    let heavy = RunOverrides {
        payload_kg: Some(5.0),
        ..sim3.clone()
    }
    .spec()
    .unwrap();
    assert_eq!(heavy.display_name(), "helix");
    assert_eq!(heavy.payload_step(), (5.0, 4.0), "the step time is kept");
    let named = RunOverrides {
        payload_kg: Some(5.0),
        name: Some("heavy".into()),
        ..sim3
    }
    .spec()
    .unwrap();
    assert_eq!(named.display_name(), "heavy");
}

#[test]
fn flags_equal_to_a_preset_give_the_preset_run() {
    // `--trajectory helix --payload 2kg --payload-at 4s` is sim 3 but for
    // its name.
    let flags = RunOverrides {
        trajectory: Some(TrajectorySpec::Helix {}),
        payload_kg: Some(2.0),
        payload_at_s: Some(4.0),
        ..RunOverrides::default()
    }
    .spec()
    .unwrap();
    assert_eq!(
        flags,
        RunSpec {
            name: None,
            ..RunSpec::preset(Preset::Sim3)
        }
    );
    // The default payload is none, from the start.
    let d = over(Base::Default).spec().unwrap();
    assert_eq!(d.payload_step(), (0.0, 0.0));
    let from_start = RunOverrides {
        payload_kg: Some(2.0),
        ..RunOverrides::default()
    }
    .spec()
    .unwrap();
    assert_eq!((from_start.payload_kg, from_start.events.len()), (2.0, 0));
}

#[test]
fn the_controller_keeps_its_base_settings_unless_told() {
    let tuned = ControllerSpec::Pd(PdGains { kp: 120.0, kd: 6.0 });
    assert_eq!(controller_for(ControllerKind::Pd, &tuned, None), tuned);
    assert_eq!(
        controller_for(ControllerKind::Pid, &tuned, None),
        ControllerKind::Pid.default_spec()
    );
    let cfg = ControllerConfig {
        pd: PdGains { kp: 90.0, kd: 5.0 },
        ..ControllerConfig::default()
    };
    assert_eq!(
        controller_for(ControllerKind::Pd, &tuned, Some(&cfg)),
        ControllerSpec::Pd(PdGains { kp: 90.0, kd: 5.0 })
    );
}

#[test]
fn a_gain_the_controller_lacks_is_an_error_for_one_run() {
    let o = RunOverrides {
        controller: Some(ControllerKind::Pd),
        tuning: Tuning {
            beta: Some(3.0),
            ..Tuning::default()
        },
        ..RunOverrides::default()
    };
    let (_, unused) = o.apply().unwrap();
    assert_eq!(unused, ["beta"]);
    let e = o.spec().unwrap_err().to_string();
    assert!(e.contains("beta") && e.contains("pd"), "{e}");
}

#[test]
fn the_trajectory_syntax() {
    assert_eq!(
        parse_trajectory("circle").unwrap(),
        TrajectorySpec::Circle {}
    );
    assert_eq!(
        parse_trajectory("pick-place:1.5s").unwrap(),
        TrajectorySpec::PickPlace(PickPlace {
            cycle_s: 1.5,
            ..PickPlace::default()
        })
    );
    for bad in ["square", "pick-place:x", "orbit:3"] {
        assert!(matches!(
            parse_trajectory(bad),
            Err(Error::UnknownName { .. })
        ));
    }
    let d = std::env::temp_dir().join(format!("delta-run-wp-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let f = d.join("wp.csv");
    std::fs::write(&f, "t,x,y,z\n0,0,0,-0.6769\n1,0.03,0,-0.68\n").unwrap();
    let t = parse_trajectory(&format!("waypoints:{}", f.display())).unwrap();
    // The description holds the points, not the file.
    std::fs::remove_file(&f).unwrap();
    assert_eq!(
        t,
        TrajectorySpec::Waypoints {
            points: vec![[0.0, 0.0, 0.0, -0.6769], [1.0, 0.03, 0.0, -0.68]]
        }
    );
}

#[test]
fn run_files_load_as_toml_or_json() {
    let d = std::env::temp_dir().join(format!("delta-run-files-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let s = RunSpec::preset(Preset::Sim2);
    std::fs::write(d.join("r.toml"), s.to_toml().unwrap()).unwrap();
    std::fs::write(d.join("r.json"), s.to_json()).unwrap();
    assert_eq!(load_spec(&d.join("r.toml")).unwrap(), s);
    assert_eq!(load_spec(&d.join("r.json")).unwrap(), s);
    std::fs::write(d.join("bad.toml"), "dt_s = \"fast\"\n").unwrap();
    let e = load_spec(&d.join("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
}

/// Every input a user names, given alone out of its range, is refused by
/// the description's checks with a field that `set_by` traces back to that
/// input and no other: the CLI's "(set by --flag)" and Python's "(set by
/// `keyword`)" name what the user typed, whatever field names the checks
/// use.
#[test]
fn each_input_out_of_range_is_traced_back_to_it() {
    use delta_run::{RunInput, set_by};
    let bad: Vec<(RunInput, RunOverrides)> = vec![
        (
            RunInput::Payload,
            RunOverrides {
                payload_kg: Some(-1.0),
                ..Default::default()
            },
        ),
        (
            RunInput::PayloadAt,
            RunOverrides {
                payload_kg: Some(1.0),
                payload_at_s: Some(-1.0),
                ..Default::default()
            },
        ),
        (
            RunInput::Duration,
            RunOverrides {
                duration_s: Some(f64::NAN),
                ..Default::default()
            },
        ),
        (
            RunInput::Dt,
            RunOverrides {
                dt_s: Some(0.0),
                ..Default::default()
            },
        ),
        (
            RunInput::Substeps,
            RunOverrides {
                substeps: Some(0),
                ..Default::default()
            },
        ),
        (
            RunInput::SwitchAt,
            RunOverrides {
                switch_at_s: Some(-1.0),
                ..Default::default()
            },
        ),
        (
            RunInput::Trajectory,
            RunOverrides {
                trajectory: Some(parse_trajectory("pick-place:0.0001").unwrap()),
                ..Default::default()
            },
        ),
        (
            RunInput::Noise,
            RunOverrides {
                noise_q_std_rad: Some(-1.0),
                ..Default::default()
            },
        ),
        (RunInput::TorqueLimit, {
            let mut o = RunOverrides::default();
            o.actuator.torque_limit_nm = Some(-1.0);
            o
        }),
        (RunInput::Slew, {
            let mut o = RunOverrides::default();
            o.actuator.slew_nm_per_s = Some(-1.0);
            o
        }),
        (RunInput::EncoderCounts, {
            let mut o = RunOverrides::default();
            o.actuator.encoder_counts = Some(1);
            o
        }),
        (RunInput::Delay, {
            let mut o = RunOverrides::default();
            o.actuator.delay_periods = Some(1_000_000);
            o
        }),
        (RunInput::DriveTicks, {
            let mut o = RunOverrides::default();
            o.drive.kind = Some(ControllerKind::Pd);
            o.drive.ticks = Some(0);
            o
        }),
    ];
    for (input, o) in bad {
        assert!(o.gives(input), "{input:?}");
        let e = o
            .spec()
            .and_then(|s| s.validate().map(|_| ()))
            .expect_err(&format!("{input:?} out of range is refused"));
        let Error::InvalidParam { field, .. } = &e else {
            panic!("{input:?}: {e}");
        };
        assert_eq!(set_by(field, |i| o.gives(i)), [input], "{input:?}: {e}");
    }
    // Both inputs that make the step count, where both are given.
    let both = RunOverrides {
        duration_s: Some(1e6),
        dt_s: Some(1e-5),
        ..Default::default()
    };
    let e = both
        .spec()
        .and_then(|s| s.validate().map(|_| ()))
        .unwrap_err();
    let Error::InvalidParam { field, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(
        set_by(field, |i| both.gives(i)),
        [RunInput::Duration, RunInput::Dt]
    );
    // A value from the base description is no input's.
    assert!(set_by("duration_s", |i| RunOverrides::default().gives(i)).is_empty());
}
