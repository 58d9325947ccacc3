//! The run description: exact TOML and JSON round trips, one validation
//! naming the field at fault, and the helpers the front ends fill it with.

use delta_dyn::Error;
use delta_dyn::control::{
    ComputedTorqueConfig, ControllerKind, ControllerSpec, Gain, NetworkConfig, PdGains,
    PdGravityConfig, PidGains,
};
use delta_dyn::model::{DeltaParams, Integrator};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Event, Noise, Preset, RunSpec};
use proptest::prelude::*;

fn every_kind_and_preset() -> Vec<RunSpec> {
    let mut v = Vec::new();
    for p in Preset::ALL {
        for k in ControllerKind::ALL {
            v.push(RunSpec {
                controller: k.default_spec(),
                ..RunSpec::preset(p)
            });
        }
    }
    v.push(RunSpec {
        trajectory: TrajectorySpec::PickPlace(PickPlace {
            cycle_s: 1.5,
            ..PickPlace::default()
        }),
        noise: Some(Noise::from_q_std(1e-4)),
        seed: 42,
        events: vec![
            Event::Payload { at_s: 1.0, kg: 0.5 },
            Event::Disturbance {
                from_s: 2.0,
                to_s: 2.5,
                torque_nm: [1.0, -2.0, 0.1],
            },
        ],
        integrator: Integrator::SemiImplicitEuler,
        substeps: 4,
        ..RunSpec::default()
    });
    v.push(RunSpec {
        trajectory: TrajectorySpec::Waypoints {
            points: vec![[0.0, 0.0, 0.0, -0.6769], [0.7, 0.031, 0.02, -0.68]],
        },
        name: Some("mine".into()),
        ..RunSpec::default()
    });
    v
}

#[test]
fn toml_and_json_round_trip_exactly() {
    for s in every_kind_and_preset() {
        let t = s.to_toml().unwrap();
        assert_eq!(RunSpec::from_toml_str(&t).unwrap(), s, "{t}");
        assert_eq!(RunSpec::from_json_str(&s.to_json()).unwrap(), s);
    }
}

proptest! {
    #[test]
    fn any_numbers_round_trip_to_the_bit(
        payload in 0.0f64..1e3, dt in 1e-6f64..1e-2, dur in 1e-3f64..1e4,
        beta in 1e-9f64..1e9, share in 0.0f64..1.0, seed in 0u64..(1 << 62),
        kp in 0.0f64..1e6, at in 0.0f64..100.0,
    ) {
        let mut c = ControllerKind::T1fnn.default_spec();
        c.set_gain(Gain::Kp, kp);
        c.set_gain(Gain::Beta, beta);
        let mut s = RunSpec {
            controller: c,
            dt_s: dt,
            duration_s: dur,
            seed,
            robot: DeltaParams { forearm_elbow_share: share, ..DeltaParams::default() },
            ..RunSpec::default()
        };
        s.set_payload_step(payload, at);
        let t = s.to_toml().unwrap();
        prop_assert_eq!(&RunSpec::from_toml_str(&t).unwrap(), &s);
        prop_assert_eq!(&RunSpec::from_json_str(&s.to_json()).unwrap(), &s);
    }
}

#[test]
fn missing_keys_take_defaults_and_unknown_keys_are_errors() {
    let s = RunSpec::from_toml_str("duration_s = 2.0\n[controller]\nkind = \"pd\"\nkp = 100.0\n")
        .unwrap();
    assert_eq!(s.duration_s, 2.0);
    assert_eq!(s.trajectory, TrajectorySpec::Helix {});
    assert_eq!(
        s.controller,
        ControllerSpec::Pd(PdGains { kp: 100.0, kd: 5.0 })
    );
    for (text, needle) in [
        ("durration_s = 2.0\n", "durration_s"),
        (
            "[controller]\nkind = \"slit2fnn\"\n[controller.it2fnn]\nbetta = 1.0\n",
            "betta",
        ),
        ("[controller]\nkind = \"lqr\"\n", "lqr"),
        ("[trajectory]\nkind = \"circle\"\nradius = 1.0\n", "radius"),
        (
            "[trajectory]\nkind = \"pick-place\"\ncycle = 1.0\n",
            "cycle",
        ),
        ("[[events]]\nkind = \"payload\"\nat = 1.0\nkg = 1.0\n", "at"),
    ] {
        let e = RunSpec::from_toml_str(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
        assert!(e.contains("line"), "{e}");
    }
    assert!(RunSpec::from_json_str("{\"seed\": -1}").is_err());
}

#[test]
fn a_value_of_the_wrong_type_is_named_by_its_field_path() {
    // TOML: the line, then the field; JSON (one line, as sweeps write it):
    // the field, then serde's column.
    for (text, want) in [
        (
            "duration_s = \"a\"\n",
            "line 1 (`duration_s = \"a\"`): `duration_s`: invalid type: string \"a\", expected f64",
        ),
        (
            "name = \"x\"\n[robot]\nshoulder_angles_deg = [0, \"a\", 240]\n",
            "line 3 (`shoulder_angles_deg = [0, \"a\", 240]`): `robot.shoulder_angles_deg[1]`: invalid type",
        ),
        (
            "[noise]\nq_std_rad = true\n",
            "line 2 (`q_std_rad = true`): `noise.q_std_rad`: invalid type: boolean `true`",
        ),
        // An unknown field is named once, by its message, on its line.
        (
            "duration_s = 1.0\nnope = 3\n",
            "line 2 (`nope = 3`): unknown field `nope`, expected one of",
        ),
    ] {
        let e = RunSpec::from_toml_str(text).unwrap_err().to_string();
        assert!(e.starts_with(&format!("<string>: {want}")), "{text:?}: {e}");
    }
    for (text, want) in [
        (
            r#"{"duration_s": "a"}"#,
            r#"line 1: `duration_s`: invalid type: string "a", expected f64 at line 1 column 18"#,
        ),
        (
            r#"{"robot": {"shoulder_angles_deg": [0, "a", 240]}}"#,
            "line 1: `robot.shoulder_angles_deg[1]`: invalid type",
        ),
        (
            r#"{"seed": -1}"#,
            "line 1: `seed`: invalid value: integer `-1`",
        ),
        (
            r#"{"duration_s": 1} x"#,
            "line 1: trailing characters at line 1 column 19",
        ),
    ] {
        let e = RunSpec::from_json_str(text).unwrap_err().to_string();
        assert!(e.starts_with(&format!("<json>: {want}")), "{text:?}: {e}");
    }
}

/// The field an invalid description is rejected for.
fn rejected(s: RunSpec) -> String {
    match s.validate() {
        Err(Error::InvalidParam { field, .. }) => field.to_string(),
        Err(Error::Controller(it2fnn::Error::InvalidConfig { field, .. })) => field.to_string(),
        Err(e) => format!("other: {e}"),
        Ok(_) => "accepted".into(),
    }
}

#[test]
fn validation_names_the_field() {
    let d = RunSpec::default;
    let cases: Vec<(RunSpec, &str)> = vec![
        (
            RunSpec {
                duration_s: 0.0,
                ..d()
            },
            "duration_s",
        ),
        (
            RunSpec {
                duration_s: f64::INFINITY,
                ..d()
            },
            "duration_s",
        ),
        (RunSpec { dt_s: -1e-3, ..d() }, "dt_s"),
        (RunSpec { dt_s: 10.0, ..d() }, "dt_s"),
        (RunSpec { substeps: 0, ..d() }, "substeps"),
        (
            RunSpec {
                payload_kg: -1.0,
                ..d()
            },
            "payload_kg",
        ),
        (
            RunSpec {
                switch_at_s: Some(-1.0),
                ..d()
            },
            "switch_at_s",
        ),
        (
            RunSpec {
                events: vec![Event::Payload {
                    at_s: 1.0,
                    kg: f64::NAN,
                }],
                ..d()
            },
            "payload event kg",
        ),
        (
            RunSpec {
                events: vec![Event::Disturbance {
                    from_s: 2.0,
                    to_s: 1.0,
                    torque_nm: [0.0; 3],
                }],
                ..d()
            },
            "disturbance to_s",
        ),
        (
            RunSpec {
                noise: Some(Noise::from_q_std(-1.0)),
                ..d()
            },
            "noise q_std_rad",
        ),
        (
            RunSpec {
                controller: ControllerSpec::Pd(PdGains { kp: -1.0, kd: 5.0 }),
                ..d()
            },
            "kp",
        ),
        (
            RunSpec {
                controller: ControllerSpec::ComputedTorque(ComputedTorqueConfig {
                    mass_scale: 0.0,
                    ..Default::default()
                }),
                ..d()
            },
            "mass_scale",
        ),
        (
            RunSpec {
                controller: ControllerSpec::Slit2fnn(NetworkConfig {
                    mfs_e: 6,
                    ..Default::default()
                }),
                ..d()
            },
            "mfs_e",
        ),
        (
            RunSpec {
                robot: DeltaParams {
                    arm_length_m: -0.3,
                    ..DeltaParams::default()
                },
                ..d()
            },
            "arm_length_m",
        ),
        (
            RunSpec {
                trajectory: TrajectorySpec::PickPlace(PickPlace {
                    cycle_s: 0.0,
                    ..Default::default()
                }),
                ..d()
            },
            "cycle_s",
        ),
    ];
    for (s, field) in cases {
        assert_eq!(rejected(s), field);
    }
    let mut tuned = ControllerKind::Slit2fnn.default_spec();
    tuned.set_gain(Gain::Beta, 0.0);
    assert_eq!(
        rejected(RunSpec {
            controller: tuned,
            ..d()
        }),
        "beta"
    );
    // A trajectory outside the workspace: when and where.
    let far = RunSpec {
        trajectory: TrajectorySpec::Waypoints {
            points: vec![[0.0, 0.0, 0.0, -0.6769], [1.0, 0.9, 0.0, -0.6769]],
        },
        ..d()
    };
    assert!(matches!(far.validate(), Err(Error::LeavesWorkspace { .. })));
    let one = RunSpec {
        trajectory: TrajectorySpec::Waypoints {
            points: vec![[0.0, 0.0, 0.0, -0.6769]],
        },
        ..d()
    };
    assert!(matches!(one.validate(), Err(Error::Csv { .. })));
}

#[test]
fn a_valid_run_keeps_its_description() {
    let s = RunSpec::preset(Preset::Sim2);
    let v = s.clone().validate().unwrap();
    assert_eq!(v.spec(), &s);
    assert_eq!(v.steps(), 16000);
    assert_eq!(v.payload_at(3.0), 0.0);
    let v3 = RunSpec::preset(Preset::Sim3).validate().unwrap();
    assert_eq!((v3.payload_at(3.999), v3.payload_at(4.0)), (0.0, 2.0));
}

#[test]
fn the_payload_step_is_one_place() {
    let mut s = RunSpec::preset(Preset::Sim3);
    assert_eq!(s.payload_step(), (2.0, 4.0));
    s.set_payload_step(5.0, 4.0);
    assert_eq!((s.payload_kg, s.events.len()), (0.0, 1));
    assert_eq!(s.payload_step(), (5.0, 4.0));
    s.set_payload_step(1.0, 0.0);
    assert_eq!((s.payload_kg, s.events.len()), (1.0, 0));
    assert_eq!(s.payload_step(), (1.0, 0.0));
    assert_eq!(RunSpec::default().payload_step(), (0.0, 0.0));
}

#[test]
fn a_perturbed_plant_keeps_the_nominal_model() {
    let mut s = RunSpec {
        controller: ControllerKind::ComputedTorque.default_spec(),
        ..RunSpec::default()
    };
    s.scale_friction(2.0);
    s.scale_masses(1.25);
    assert_eq!(
        s.robot.arm_mass_kg,
        1.25 * DeltaParams::default().arm_mass_kg
    );
    assert_eq!(
        s.robot.viscous_friction_nms,
        2.0 * DeltaParams::default().viscous_friction_nms
    );
    match s.controller {
        ControllerSpec::ComputedTorque(c) => assert_eq!(c.mass_scale, 1.0 / 1.25),
        _ => unreachable!(),
    }
}

#[test]
fn gains_are_set_where_the_controller_has_them() {
    let gains = [
        (Gain::Kp, 100.0),
        (Gain::Kd, 4.0),
        (Gain::Ki, 30.0),
        (Gain::Beta, 3.0),
    ];
    for k in ControllerKind::ALL {
        let mut c = k.default_spec();
        let unused: Vec<&str> = gains
            .iter()
            .filter(|&&(g, v)| !c.set_gain(g, v))
            .map(|(g, _)| g.name())
            .collect();
        match k {
            ControllerKind::Slit2fnn | ControllerKind::T1fnn => assert_eq!(unused, ["ki"]),
            ControllerKind::ComputedTorque => assert_eq!(unused, ["kp", "kd", "ki", "beta"]),
            ControllerKind::Pid => assert_eq!(unused, ["beta"]),
            _ => assert_eq!(unused, ["ki", "beta"]),
        }
        if let Some(g) = c.pd_gains() {
            assert_eq!((g.kp, g.kd), (100.0, 4.0), "{k}");
        }
        if let ControllerSpec::Pid(p) = c {
            assert_eq!(p.ki, 30.0);
        }
    }
}

#[test]
fn names_are_one_table() {
    for k in ControllerKind::ALL {
        assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        assert_eq!(k.name().parse::<ControllerKind>().unwrap(), k);
        assert_eq!(k.default_spec().kind(), k);
        assert_eq!(
            serde_json::to_value(k.default_spec()).unwrap()["kind"],
            k.name()
        );
    }
    for p in Preset::ALL {
        assert_eq!(serde_json::to_value(p).unwrap(), p.name());
        assert_eq!(p.name().parse::<Preset>().unwrap(), p);
    }
    assert!("sim4".parse::<Preset>().is_err());
    // PD gains: one default, it2fnn's.
    let c = it2fnn::Config::<f64>::default();
    assert_eq!(PdGains::default(), PdGains { kp: c.kp, kd: c.kd });
    assert_eq!(PidGains::default().pd(), PdGains::default());
    assert_eq!(PdGravityConfig::default().pd(), PdGains::default());
}

/// Class 11 of the hostile-input issue (round three): what the program
/// writes it reads back. A description with the most waypoints a
/// trajectory may have, every number as long as a float's text gets, is a
/// run file under the input limit that reads back equal; one more point
/// is refused where the points are read.
#[test]
fn the_largest_description_written_reads_back() {
    use delta_dyn::reference::{MAX_WAYPOINTS, TrajectorySpec, check_points};
    let v = -1.234_567_890_123_456_7e-100;
    let points: Vec<[f64; 4]> = (0..MAX_WAYPOINTS)
        .map(|k| [k as f64 + 0.123_456_789_012_345_6, v, v, v])
        .collect();
    check_points(&points).unwrap();
    let spec = delta_dyn::sim::RunSpec {
        trajectory: TrajectorySpec::Waypoints { points },
        ..delta_dyn::sim::RunSpec::default()
    };
    let text = spec.to_toml().unwrap();
    assert!(
        (text.len() as u64) < delta_dyn::input::MAX_INPUT_BYTES,
        "{} bytes",
        text.len()
    );
    let back = delta_dyn::sim::RunSpec::from_toml_str(&text).unwrap();
    assert_eq!(back, spec);
    let TrajectorySpec::Waypoints { mut points } = spec.trajectory else {
        unreachable!()
    };
    points.push([1e7, 0.0, 0.0, -0.8]);
    let e = check_points(&points).unwrap_err().to_string();
    assert!(e.contains("more than the 150000"), "{e}");
}
