//! Filling a description from a base and options: what the CLI's flags
//! and Python's keywords do, through the one table of options.
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, ControllerSpec, PdGains, PidGains};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Preset, RunSpec};
use delta_run::options::{self, Command, Group, OPTIONS, Value, set_by};
use delta_run::overrides::{RunOverrides, controller_for, load_spec, parse_trajectory};

fn over() -> RunOverrides {
    RunOverrides::default()
}

#[test]
fn a_preset_stays_named_until_its_scenario_changes() {
    let sim3 = over().with("preset", Preset::Sim3).unwrap();
    assert_eq!(sim3.spec().unwrap(), RunSpec::preset(Preset::Sim3));
    let pd = sim3
        .clone()
        .with("controller", ControllerKind::Pd)
        .unwrap()
        .spec()
        .unwrap();
    assert_eq!(pd.display_name(), "sim3", "another controller: still sim 3");
    let heavy = sim3.clone().with("payload", 5.0).unwrap().spec().unwrap();
    assert_eq!(heavy.display_name(), "helix");
    assert_eq!(heavy.payload_step(), (5.0, 4.0), "the step time is kept");
    let named = sim3
        .with("payload", 5.0)
        .and_then(|o| o.with("name", Value::Text("heavy".into())))
        .unwrap()
        .spec()
        .unwrap();
    assert_eq!(named.display_name(), "heavy");
}

#[test]
fn flags_equal_to_a_preset_give_the_preset_run() {
    // `--trajectory helix --payload 2kg --payload-at 4s` is sim 3 but for
    // its name.
    let flags = over()
        .with("trajectory", TrajectorySpec::Helix {})
        .and_then(|o| o.with("payload", 2.0))
        .and_then(|o| o.with("payload_at", 4.0))
        .unwrap()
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
    let d = over().spec().unwrap();
    assert_eq!(d.payload_step(), (0.0, 0.0));
    let from_start = over().with("payload", 2.0).unwrap().spec().unwrap();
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
    // Through the options, in either order of giving them.
    let a = over()
        .with("controller", ControllerKind::Pd)
        .and_then(|o| o.with("controller_config", cfg))
        .unwrap();
    let b = over()
        .with("controller_config", cfg)
        .and_then(|o| o.with("controller", ControllerKind::Pd))
        .unwrap();
    assert_eq!(a.spec().unwrap().controller, cfg.spec(ControllerKind::Pd));
    assert_eq!(a.spec().unwrap(), b.spec().unwrap());
    // Settings given whole win over the settings file.
    let whole = ControllerSpec::Pd(PdGains { kp: 70.0, kd: 4.0 });
    let c = b.with("controller", whole).unwrap();
    assert_eq!(c.spec().unwrap().controller, whole);
}

#[test]
fn a_gain_the_controller_lacks_is_an_error_for_one_run() {
    let o = over()
        .with("controller", ControllerKind::Pd)
        .and_then(|o| o.with("beta", 3.0))
        .unwrap();
    assert_eq!(o.apply().unwrap().unused_gains, ["beta"]);
    let e = o.spec().unwrap_err().to_string();
    assert!(e.contains("beta") && e.contains("pd"), "{e}");
}

#[test]
fn the_drive_takes_the_gains_of_its_controller() {
    let pid = over()
        .with("drive", ControllerKind::Pid)
        .and_then(|o| o.with("drive_kp", 90.0))
        .and_then(|o| o.with("drive_kd", 6.0))
        .and_then(|o| o.with("drive_ki", 40.0))
        .and_then(|o| o.with("drive_ticks", 4u32))
        .unwrap()
        .spec()
        .unwrap();
    let d = pid.drive.unwrap();
    assert_eq!(d.ticks, 4);
    assert_eq!(
        d.controller,
        ControllerSpec::Pid(PidGains {
            kp: 90.0,
            kd: 6.0,
            ki: 40.0,
            ..PidGains::default()
        })
    );
    // A PD drive has no integral gain: the error names the gain and the
    // drive.
    let e = over()
        .with("drive_ki", 40.0)
        .unwrap()
        .spec()
        .unwrap_err()
        .to_string();
    assert!(e.contains("ki (drive pd)"), "{e}");
}

/// Each option of the table, given a value unlike the default
/// description's, changes the description (or the outputs): no entry is
/// declared without its effect.
#[test]
fn every_option_applies_what_it_declares() {
    use options::Kind;
    let d = std::env::temp_dir().join(format!("delta-run-every-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let robot = d.join("robot.toml");
    std::fs::write(&robot, "arm_mass_kg = 1.25\n").unwrap();
    let ctl = d.join("ctl.toml");
    std::fs::write(&ctl, "[network.it2fnn]\nbeta = 2.5\n").unwrap();
    let run = d.join("run.toml");
    std::fs::write(&run, RunSpec::preset(Preset::Sim2).to_toml().unwrap()).unwrap();
    let plain = over().apply().unwrap();
    for o in &OPTIONS {
        let v = match (o.name, o.kind) {
            ("drive_ki" | "drive_anti_windup", _) => None,
            (_, Kind::Mass | Kind::Time | Kind::Torque | Kind::TorqueRate | Kind::Number) => {
                Some(Value::Number(if o.name == "noise" { 1e-4 } else { 1.5 }))
            }
            (_, Kind::Count) => Some(Value::Count(3)),
            (_, Kind::Seed) => Some(Value::Seed(77)),
            (_, Kind::Switch { flag_sets }) => Some(Value::Switch(flag_sets)),
            (_, Kind::Text) => Some(Value::Text("mine".into())),
            (_, Kind::Preset) => Some(Value::Preset(Preset::Sim3)),
            (_, Kind::Trajectory) => Some(Value::Trajectory(TrajectorySpec::Circle {})),
            (_, Kind::Controller) => Some(Value::ControllerKind(ControllerKind::Pid)),
            (_, Kind::DriveController) => Some(Value::ControllerKind(ControllerKind::PdGravity)),
            (_, Kind::Robot) => Some(Value::Path(robot.clone())),
            (_, Kind::ControllerConfig) => Some(Value::Path(ctl.clone())),
            (_, Kind::Actuator) => Some(Value::Actuator(delta_dyn::sim::Actuator::default())),
            (_, Kind::RunFile | Kind::LogFile) => Some(Value::Path(run.clone())),
            (_, Kind::OutputFile | Kind::OutputFolder) => Some(Value::Path(d.join("out"))),
            (_, Kind::Compression) => {
                Some(Value::Compression(delta_run::outputs::LogCompression::Zstd))
            }
            (name, kind) => panic!("no sample value for `{name}` ({kind:?})"),
        };
        let Some(v) = v else { continue };
        let mut one = over();
        one.set(o, v);
        let a = one.apply().unwrap_or_else(|e| panic!("{}: {e}", o.name));
        assert!(
            a.spec != plain.spec || a.outputs != plain.outputs,
            "`{}` changed nothing",
            o.name
        );
        // From a preset, an option that changes the scenario drops its name.
        if o.group != Group::Base && o.name != "name" {
            let mut named = over().with("preset", Preset::Sim1).unwrap();
            named.set(o, one.get(o.name).unwrap().clone());
            let n = named.apply().unwrap().spec.name;
            assert_eq!(n.is_none(), o.scenario, "`{}`", o.name);
        }
    }
    // drive_ki needs a PID drive.
    let ki = over()
        .with("drive", ControllerKind::Pid)
        .and_then(|o| o.with("drive_ki", 9.0))
        .unwrap()
        .spec()
        .unwrap();
    assert!(matches!(ki.drive.unwrap().controller, ControllerSpec::Pid(p) if p.ki == 9.0));
    // So does drive_anti_windup; with another drive it is refused by name.
    let aw = over()
        .with("drive", ControllerKind::Pid)
        .and_then(|o| o.with("drive_anti_windup", true))
        .unwrap()
        .spec()
        .unwrap();
    assert!(
        matches!(aw.drive.unwrap().controller, ControllerSpec::Pid(p) if p.conditional_integration)
    );
    let e = over()
        .with("drive", ControllerKind::Pd)
        .and_then(|o| o.with("drive_anti_windup", true))
        .and_then(|o| o.spec())
        .unwrap_err();
    assert!(e.to_string().contains("pid"), "{e}");
}

/// Every option a front end can give has a flag or a keyword, the
/// names are each one option's, and an option with a sweep axis has a
/// slot of its own.
#[test]
fn the_table_names_each_option_once() {
    let (mut names, mut flags, mut keywords) = (Vec::new(), Vec::new(), Vec::new());
    for o in &OPTIONS {
        assert!(o.flag.is_some() || o.keyword.is_some(), "{}", o.name);
        assert!(!o.help.is_empty(), "{}", o.name);
        names.push(o.name);
        flags.extend(o.flag);
        keywords.extend(o.keyword);
    }
    for list in [&mut names, &mut flags, &mut keywords] {
        let n = list.len();
        list.sort();
        list.dedup();
        assert_eq!(list.len(), n, "a name twice in {list:?}");
    }
    let slots: Vec<usize> = options::axes()
        .iter()
        .map(|o| o.axis.unwrap().slot)
        .collect();
    assert_eq!(slots, (0..slots.len()).collect::<Vec<_>>());
    // A sweep takes each axis once: the axis, not the option, where both
    // would have the same flag.
    for o in options::axes() {
        if o.flag == o.axis.map(|a| a.flag) {
            assert!(!o.takes(Command::Sweep), "{}", o.name);
        }
    }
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

/// Every option given alone out of its range is refused by the
/// description's checks with a field that `set_by` traces back to that
/// option and no other: the CLI's "(set by --flag)" and Python's "(set by
/// `keyword`)" name what the user typed, whatever field names the checks
/// use.
#[test]
fn each_input_out_of_range_is_traced_back_to_it() {
    let bad: Vec<(&str, RunOverrides)> = vec![
        ("payload", over().with("payload", -1.0).unwrap()),
        (
            "payload_at",
            over()
                .with("payload", 1.0)
                .and_then(|o| o.with("payload_at", -1.0))
                .unwrap(),
        ),
        ("duration", over().with("duration", f64::NAN).unwrap()),
        ("dt", over().with("dt", 0.0).unwrap()),
        ("substeps", over().with("substeps", 0u32).unwrap()),
        ("switch_at", over().with("switch_at", -1.0).unwrap()),
        (
            "trajectory",
            over()
                .with("trajectory", parse_trajectory("pick-place:0.0001").unwrap())
                .unwrap(),
        ),
        ("noise", over().with("noise", -1.0).unwrap()),
        ("torque_limit", over().with("torque_limit", -1.0).unwrap()),
        ("slew", over().with("slew", -1.0).unwrap()),
        (
            "encoder_counts",
            over().with("encoder_counts", 1u32).unwrap(),
        ),
        ("delay", over().with("delay", 1_000_000u32).unwrap()),
        (
            "drive_ticks",
            over()
                .with("drive", ControllerKind::Pd)
                .and_then(|o| o.with("drive_ticks", 0u32))
                .unwrap(),
        ),
    ];
    for (name, o) in bad {
        let option = options::get(name).unwrap();
        assert!(o.gives(option), "{name}");
        let e = o
            .spec()
            .and_then(|s| s.validate().map(|_| ()))
            .expect_err(&format!("{name} out of range is refused"));
        let Error::InvalidParam { field, .. } = &e else {
            panic!("{name}: {e}");
        };
        assert_eq!(set_by(field, |x| o.gives(x)), [option], "{name}: {e}");
    }
    // Both inputs that make the step count, where both are given.
    let both = over()
        .with("duration", 1e6)
        .and_then(|o| o.with("dt", 1e-5))
        .unwrap();
    let e = both
        .spec()
        .and_then(|s| s.validate().map(|_| ()))
        .unwrap_err();
    let Error::InvalidParam { field, .. } = &e else {
        panic!("{e}")
    };
    let names: Vec<&str> = set_by(field, |x| both.gives(x))
        .iter()
        .map(|o| o.name)
        .collect();
    assert_eq!(names, ["duration", "dt"]);
    // A value from the base description is no input's.
    assert!(set_by("duration_s", |x| over().gives(x)).is_empty());
}

/// `drive_ki` is the drive's integral gain in the run itself: beside a PID
/// drive alone on sim 3 (gravity and a 2 kg payload to hold), more
/// integral action leaves less error, and none leaves the PD drive's.
#[test]
fn the_drive_integral_gain_acts_in_the_run() {
    let rmse = |ki: f64| {
        let spec = over()
            .with("preset", Preset::Sim3)
            .and_then(|o| o.with("controller", ControllerKind::None))
            .and_then(|o| o.with("drive", ControllerKind::Pid))
            .and_then(|o| o.with("drive_ki", ki))
            .and_then(|o| o.with("duration", 5.0))
            .unwrap()
            .spec()
            .unwrap();
        let out = delta_run::outputs::run(
            spec,
            &delta_run::outputs::Outputs::default(),
            &delta_dyn::sim::Cancel::new(),
        )
        .unwrap();
        out.report().unwrap().metrics.rmse.joint_rad[0]
    };
    let (none, some, more) = (rmse(0.0), rmse(50.0), rmse(200.0));
    assert!(more < some && some < none, "{none} {some} {more}");
    let pd = over()
        .with("preset", Preset::Sim3)
        .and_then(|o| o.with("controller", ControllerKind::None))
        .and_then(|o| o.with("drive", ControllerKind::Pd))
        .and_then(|o| o.with("duration", 5.0))
        .unwrap()
        .spec()
        .unwrap();
    let pd = delta_run::outputs::run(
        pd,
        &delta_run::outputs::Outputs::default(),
        &delta_dyn::sim::Cancel::new(),
    )
    .unwrap();
    assert_eq!(pd.report().unwrap().metrics.rmse.joint_rad[0], none);
}
