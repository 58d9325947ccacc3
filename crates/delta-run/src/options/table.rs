//! The one declaration of a run's options. Adding an option is one entry
//! here (plus the physics that uses it); every front end, the sweep's
//! axes, the docs and the stub take it from here.
//!
//! The entries are applied in this order (the base first): a controller
//! before its gains, the robot before its scalings, a section before its
//! fields.

use crate::options::apply::inside;
use crate::options::value::{Value, wrong};
use crate::options::{Group, Kind, RunOption, SweepAxis};
use crate::overrides::{Base, controller_for};
use delta_dyn::control::{ControllerConfig, ControllerSpec, Gain};
use delta_dyn::model::DeltaParams;
use delta_dyn::sim::{Noise, RunSpec};

/// Where the actuator and drive options are listed in the CLI's help.
const RETROFIT: Option<&str> = Some("Actuator and drive (a retrofit, docs/RETROFIT.md)");

/// What every entry has unless it says otherwise.
const OPTION: RunOption = RunOption {
    name: "",
    flag: None,
    keyword: None,
    field: "",
    kind: Kind::Number,
    unit: "",
    help: "",
    value_name: None,
    heading: None,
    group: Group::Scenario,
    scenario: false,
    default: || None,
    sets: &[],
    also_sets: &[],
    axis: None,
    apply: |_, v| Err(wrong("an option", "an entry's own apply", v)),
    after: None,
};

/// A default gain of the default controller, as help shows it.
fn default_gain(g: Gain) -> Option<String> {
    ControllerSpec::default().gain_mut(g).map(|v| v.to_string())
}

/// Every option of a run, in the order they are applied.
pub static OPTIONS: [RunOption; 42] = [
    // Where the description starts: at most one.
    RunOption {
        name: "preset",
        flag: Some("--preset"),
        keyword: Some("preset"),
        field: "(the base: RunSpec::preset)",
        kind: Kind::Preset,
        help: "Start from the paper's sim 1, 2 or 3 (other options override it)",
        group: Group::Base,
        apply: |a, v| match v {
            Value::Preset(p) => {
                a.base = Base::Preset(*p);
                Ok(())
            }
            other => Err(wrong("preset", "a preset", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "spec",
        flag: Some("--spec"),
        keyword: Some("spec"),
        field: "(the base: the whole description)",
        kind: Kind::RunFile,
        help: "Start from a run file (TOML, or JSON for .json; see `defaults --spec-file`) or an MCAP log",
        value_name: Some("FILE"),
        group: Group::Base,
        apply: |a, v| {
            a.base = match v {
                Value::Spec(s) => Base::Spec(s.clone()),
                Value::Path(p) => Base::File(p.clone()),
                other => return Err(wrong("spec", "a description or a file", other)),
            };
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "spec_from",
        flag: Some("--spec-from"),
        field: "(the base: the logged run's description)",
        kind: Kind::LogFile,
        help: "Start from the run stored in an MCAP log: replays it bit for bit",
        value_name: Some("LOG.mcap"),
        group: Group::Base,
        apply: |a, v| {
            a.base = Base::File(v.path("spec_from")?);
            Ok(())
        },
        ..OPTION
    },
    // The scenario.
    RunOption {
        name: "name",
        flag: Some("--name"),
        keyword: Some("name"),
        field: "name",
        kind: Kind::Text,
        help: "The name reports give the run",
        apply: |a, v| {
            a.spec.name = Some(v.text("name")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "trajectory",
        flag: Some("--trajectory"),
        keyword: Some("trajectory"),
        field: "trajectory",
        kind: Kind::Trajectory,
        help: "circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv",
        scenario: true,
        default: || Some(RunSpec::default().trajectory.name().into()),
        sets: &["pick-place cycle_s"],
        apply: |a, v| match v {
            Value::Trajectory(t) | Value::TrajectoryFile(_, t) => {
                a.spec.trajectory = t.clone();
                Ok(())
            }
            other => Err(wrong("trajectory", "a trajectory", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "controller_config",
        flag: Some("--controller-config"),
        keyword: Some("controller_config"),
        field: "controller (the settings of its kind)",
        kind: Kind::ControllerConfig,
        help: "Every controller's settings (TOML, see `delta-cli defaults`)",
        value_name: Some("FILE"),
        apply: |a, v| {
            let c = match v {
                Value::ControllerConfig(c) => **c,
                Value::Path(p) => ControllerConfig::from_toml_file(p)?,
                other => return Err(wrong("controller_config", "settings or a file", other)),
            };
            c.validate()?;
            a.config = Some(c);
            a.controller(a.spec.controller.kind());
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "controller",
        flag: Some("--controller"),
        keyword: Some("controller"),
        field: "controller",
        kind: Kind::Controller,
        help: "The controller",
        group: Group::Controller,
        default: || Some(RunSpec::default().controller.kind().name().into()),
        apply: |a, v| match v {
            Value::ControllerKind(k) => {
                a.controller(*k);
                Ok(())
            }
            Value::Controller(c) => {
                a.spec.controller = *c;
                Ok(())
            }
            other => Err(wrong("controller", "a controller", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "kp",
        flag: Some("--kp"),
        keyword: Some("kp"),
        field: "controller's kp",
        unit: "N·m/rad",
        help: "K_P (N·m/rad) of the controller's PD part",
        group: Group::Gain,
        default: || default_gain(Gain::Kp),
        axis: Some(SweepAxis {
            flag: "--kp",
            keyword: "kp",
            column: "kp",
            slot: 5,
            help: "K_P of every controller with a PD part",
        }),
        sets: &["kp"],
        apply: |a, v| {
            a.gain(Gain::Kp, v.number("kp")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "kd",
        flag: Some("--kd"),
        keyword: Some("kd"),
        field: "controller's kd",
        unit: "N·m·s/rad",
        help: "K_D (N·m·s/rad) of the controller's PD part",
        group: Group::Gain,
        default: || default_gain(Gain::Kd),
        axis: Some(SweepAxis {
            flag: "--kd",
            keyword: "kd",
            column: "kd",
            slot: 6,
            help: "K_D of every controller with a PD part",
        }),
        sets: &["kd"],
        apply: |a, v| {
            a.gain(Gain::Kd, v.number("kd")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "beta",
        flag: Some("--beta"),
        keyword: Some("beta"),
        field: "controller's it2fnn.beta",
        unit: "N·m/s",
        help: "Learning rate β (N·m/s) of SLIT2FNN and T1FNN",
        group: Group::Gain,
        default: || default_gain(Gain::Beta),
        axis: Some(SweepAxis {
            flag: "--beta",
            keyword: "beta",
            column: "beta",
            slot: 4,
            help: "Learning rate β of the networks",
        }),
        sets: &["beta"],
        apply: |a, v| {
            a.gain(Gain::Beta, v.number("beta")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "robot",
        flag: Some("--robot"),
        keyword: Some("robot"),
        field: "robot",
        kind: Kind::Robot,
        help: "Robot parameters (TOML, see `delta-cli defaults`)",
        value_name: Some("FILE"),
        apply: |a, v| {
            a.spec.robot = match v {
                Value::Robot(r) => (**r).clone(),
                Value::Path(p) => DeltaParams::from_toml_file(p)?,
                other => return Err(wrong("robot", "a robot or a file", other)),
            };
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "friction_scale",
        flag: Some("--friction-scale"),
        keyword: Some("friction_scale"),
        field: "robot's friction",
        unit: "× nominal",
        help: "Friction (viscous and Coulomb) of the plant, × nominal",
        scenario: true,
        axis: Some(SweepAxis {
            flag: "--friction-scale",
            keyword: "friction_scale",
            column: "friction_scale",
            slot: 1,
            help: "Friction scale of the plant",
        }),
        sets: &["viscous_friction_nms", "coulomb_friction_nm"],
        apply: |a, v| {
            a.spec.scale_friction(v.number("friction_scale")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "mass_scale",
        flag: Some("--mass-scale"),
        keyword: Some("mass_scale"),
        field: "robot's masses",
        unit: "× nominal",
        help: "Every mass of the plant, × nominal (model-based controllers keep the nominal model)",
        scenario: true,
        axis: Some(SweepAxis {
            flag: "--mass-scale",
            keyword: "mass_scale",
            column: "mass_scale",
            slot: 2,
            help: "Mass scale of the plant (model-based controllers keep the nominal model)",
        }),
        sets: &[
            "arm_mass_kg",
            "elbow_mass_kg",
            "forearm_mass_kg",
            "platform_mass_kg",
            "motor_inertia_kgm2",
        ],
        apply: |a, v| {
            a.spec.scale_masses(v.number("mass_scale")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "payload",
        flag: Some("--payload"),
        keyword: Some("payload"),
        field: "payload_kg, or the payload step's kg",
        kind: Kind::Mass,
        unit: "kg",
        help: "Payload (kg or g), e.g. 2kg, 500g",
        scenario: true,
        default: || Some(format!("{}kg", RunSpec::default().payload_kg)),
        sets: &["payload_kg", "payload event kg"],
        axis: Some(SweepAxis {
            flag: "--payloads",
            keyword: "payloads",
            column: "payload_kg",
            slot: 0,
            help: "Payload values (kg)",
        }),
        // The payload schedule becomes one step of this mass, at the
        // base's step time.
        apply: |a, v| {
            let (_, at) = a.spec.payload_step();
            a.spec.set_payload_step(v.number("payload")?, at);
            Ok(())
        },
        after: Some(|s, v| {
            if v.number("payload")? > 0.0 {
                inside(s, "payload event at_s", s.payload_step().1)?;
            }
            Ok(())
        }),
        ..OPTION
    },
    RunOption {
        name: "payload_at",
        flag: Some("--payload-at"),
        keyword: Some("payload_at"),
        field: "the payload step's at_s",
        kind: Kind::Time,
        unit: "s",
        help: "When the payload arrives (s or ms); 0s = from the start",
        scenario: true,
        default: || Some("0s".into()),
        sets: &["payload event at_s"],
        apply: |a, v| {
            let (kg, _) = a.spec.payload_step();
            a.spec.set_payload_step(kg, v.number("payload_at")?);
            Ok(())
        },
        after: Some(|s, _| inside(s, "payload event at_s", s.payload_step().1)),
        ..OPTION
    },
    RunOption {
        name: "duration",
        flag: Some("--duration"),
        keyword: Some("duration"),
        field: "duration_s",
        kind: Kind::Time,
        unit: "s",
        help: "Simulated duration (s or ms)",
        scenario: true,
        default: || Some(format!("{}s", RunSpec::default().duration_s)),
        sets: &["duration_s", "control steps", "plant steps"],
        apply: |a, v| {
            a.spec.duration_s = v.number("duration")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "dt",
        flag: Some("--dt"),
        keyword: Some("dt"),
        field: "dt_s",
        kind: Kind::Time,
        unit: "s",
        help: "Control period (s, ms or us)",
        scenario: true,
        default: || Some(format!("{}ms", RunSpec::default().dt_s * 1e3)),
        sets: &["dt_s", "control steps", "plant steps", "pick-place cycle_s"],
        apply: |a, v| {
            a.spec.dt_s = v.number("dt")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "substeps",
        flag: Some("--substeps"),
        keyword: Some("substeps"),
        field: "substeps",
        kind: Kind::Count,
        help: "Plant integration steps (RK4) per control period",
        scenario: true,
        default: || Some(RunSpec::default().substeps.to_string()),
        sets: &["substeps"],
        also_sets: &["control steps", "plant steps"],
        apply: |a, v| {
            a.spec.substeps = v.count("substeps")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "switch_at",
        flag: Some("--switch-at"),
        keyword: Some("switch_at"),
        field: "switch_at_s",
        kind: Kind::Time,
        unit: "s",
        help: "Run PD alone until this time, then the controller (sim 2: 8s)",
        scenario: true,
        sets: &["switch_at_s"],
        apply: |a, v| {
            a.spec.switch_at_s = Some(v.number("switch_at")?);
            Ok(())
        },
        after: Some(|s, v| inside(s, "switch_at_s", v.number("switch_at")?)),
        ..OPTION
    },
    RunOption {
        name: "noise",
        flag: Some("--noise"),
        keyword: Some("noise"),
        field: "noise (q_std_rad; qd_std_rad_s 10 times it)",
        unit: "rad",
        help: "Sensor noise on q (rad), 10x that on q̇ (rad/s), e.g. 1e-4; 0 = none",
        scenario: true,
        sets: &["noise q_std_rad", "noise qd_std_rad_s"],
        axis: Some(SweepAxis {
            flag: "--noise-std",
            keyword: "noise_std",
            column: "noise_std_rad",
            slot: 3,
            help: "Sensor noise standard deviation on q (rad; 10x on q̇; 0 = none)",
        }),
        apply: |a, v| {
            let q = v.number("noise")?;
            a.spec.noise = (q != 0.0).then(|| Noise::from_q_std(q));
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "seed",
        flag: Some("--seed"),
        keyword: Some("seed"),
        field: "seed",
        kind: Kind::Seed,
        help: "Seed of the sensor noise (and of a sweep's draws)",
        default: || Some(RunSpec::default().seed.to_string()),
        apply: |a, v| {
            a.spec.seed = v.seed("seed")?;
            Ok(())
        },
        ..OPTION
    },
    // The actuator and the drive.
    RunOption {
        name: "actuator",
        keyword: Some("actuator"),
        field: "actuator",
        kind: Kind::Actuator,
        help: "The actuator section whole (its fields; the options after it apply on top)",
        heading: RETROFIT,
        scenario: true,
        apply: |a, v| match v {
            Value::Actuator(x) => {
                a.spec.actuator = Some(*x);
                Ok(())
            }
            other => Err(wrong("actuator", "an actuator", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "torque_limit",
        flag: Some("--torque-limit"),
        keyword: Some("torque_limit"),
        field: "actuator.torque_limit_nm",
        kind: Kind::Torque,
        unit: "N·m",
        help: "Actuator torque saturation per joint (N·m), e.g. 12Nm",
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator torque_limit_nm"],
        apply: |a, v| {
            a.actuator().torque_limit_nm = Some(v.number("torque_limit")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "slew",
        flag: Some("--slew"),
        keyword: Some("slew"),
        field: "actuator.slew_nm_per_s",
        kind: Kind::TorqueRate,
        unit: "N·m/s",
        help: "Actuator torque slew-rate limit (N·m/s), e.g. 2000Nm/s",
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator slew_nm_per_s"],
        apply: |a, v| {
            a.actuator().slew_nm_per_s = Some(v.number("slew")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "encoder_counts",
        flag: Some("--encoder-counts"),
        keyword: Some("encoder_counts"),
        field: "actuator.encoder_counts",
        kind: Kind::Count,
        unit: "counts/rev",
        help: "Encoder counts per revolution (2 to 2^30): quantized angles, rates by finite differences",
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator encoder_counts"],
        apply: |a, v| {
            a.actuator().encoder_counts = Some(v.count("encoder_counts")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "velocity_filter",
        flag: Some("--velocity-filter"),
        keyword: Some("velocity_filter"),
        field: "actuator.velocity_filter_s",
        kind: Kind::Time,
        unit: "s",
        help: "Time constant of the drive's first-order low-pass on the encoder's rate, e.g. 1ms ((0, 1] s; needs --encoder-counts)",
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator velocity_filter_s"],
        apply: |a, v| {
            a.actuator().velocity_filter_s = Some(v.number("velocity_filter")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "delay",
        flag: Some("--delay"),
        keyword: Some("delay"),
        field: "actuator.delay_periods",
        kind: Kind::Count,
        unit: "control periods",
        help: "Computation delay of the controller's torque, whole control periods (0 to 1000)",
        value_name: Some("PERIODS"),
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator delay_periods"],
        apply: |a, v| {
            a.actuator().delay_periods = v.count("delay")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "measurement_delay",
        flag: Some("--measurement-delay"),
        keyword: Some("measurement_delay"),
        field: "actuator.measurement_delay_periods",
        kind: Kind::Count,
        unit: "control periods",
        help: "Measurement latency, whole control periods (0 to 1000): the drive and the controller see the sensors' reading this late",
        value_name: Some("PERIODS"),
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator measurement_delay_periods"],
        apply: |a, v| {
            a.actuator().measurement_delay_periods = v.count("measurement_delay")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "command_delay",
        flag: Some("--command-delay"),
        keyword: Some("command_delay"),
        field: "actuator.command_delay_periods",
        kind: Kind::Count,
        unit: "control periods",
        help: "Command latency, whole control periods (0 to 1000): the drive's and the controller's torque reach the power stage this late",
        value_name: Some("PERIODS"),
        heading: RETROFIT,
        scenario: true,
        sets: &["actuator command_delay_periods"],
        apply: |a, v| {
            a.actuator().command_delay_periods = v.count("command_delay")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "report_saturation",
        flag: Some("--no-saturation-report"),
        keyword: Some("report_saturation"),
        field: "actuator.report_saturation",
        kind: Kind::Switch { flag_sets: false },
        help: "Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)",
        heading: RETROFIT,
        scenario: true,
        apply: |a, v| {
            a.actuator().report_saturation = v.switch("report_saturation")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "drive",
        flag: Some("--drive"),
        keyword: Some("drive"),
        field: "drive.controller",
        kind: Kind::DriveController,
        help: "An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone",
        heading: RETROFIT,
        scenario: true,
        apply: |a, v| match v {
            Value::ControllerKind(k) => {
                let d = a.drive();
                d.controller = controller_for(*k, &d.controller, None);
                Ok(())
            }
            Value::Controller(c) => {
                a.drive().controller = *c;
                Ok(())
            }
            other => Err(wrong("drive", "a controller", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "drive_ticks",
        flag: Some("--drive-ticks"),
        keyword: Some("drive_ticks"),
        field: "drive.ticks",
        kind: Kind::Count,
        help: "Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)",
        heading: RETROFIT,
        scenario: true,
        sets: &["drive ticks"],
        also_sets: &["plant steps"],
        apply: |a, v| {
            a.drive().ticks = v.count("drive_ticks")?;
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "drive_kp",
        flag: Some("--drive-kp"),
        keyword: Some("drive_kp"),
        field: "drive.controller's kp",
        unit: "N·m/rad",
        help: "K_P (N·m/rad) of the drive's controller",
        heading: RETROFIT,
        scenario: true,
        sets: &["kp"],
        apply: |a, v| a.drive_gain(Gain::Kp, v.number("drive_kp")?),
        ..OPTION
    },
    RunOption {
        name: "drive_kd",
        flag: Some("--drive-kd"),
        keyword: Some("drive_kd"),
        field: "drive.controller's kd",
        unit: "N·m·s/rad",
        help: "K_D (N·m·s/rad) of the drive's controller",
        heading: RETROFIT,
        scenario: true,
        sets: &["kd"],
        apply: |a, v| a.drive_gain(Gain::Kd, v.number("drive_kd")?),
        ..OPTION
    },
    RunOption {
        name: "drive_ki",
        flag: Some("--drive-ki"),
        keyword: Some("drive_ki"),
        field: "drive.controller's ki",
        unit: "N·m/(rad·s)",
        help: "K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`)",
        heading: RETROFIT,
        scenario: true,
        sets: &["ki"],
        apply: |a, v| a.drive_gain(Gain::Ki, v.number("drive_ki")?),
        ..OPTION
    },
    RunOption {
        name: "drive_anti_windup",
        flag: Some("--drive-anti-windup"),
        keyword: Some("drive_anti_windup"),
        field: "drive.controller's conditional_integration",
        kind: Kind::Switch { flag_sets: true },
        help: "Conditional integration in the drive's PID (`--drive pid`): its integral holds while the torque limit cuts its torque in the direction the error would move it (off by default)",
        heading: RETROFIT,
        scenario: true,
        apply: |a, v| {
            let on = v.switch("drive_anti_windup")?;
            match &mut a.drive().controller {
                ControllerSpec::Pid(g) => {
                    g.conditional_integration = on;
                    Ok(())
                }
                other => Err(delta_dyn::Error::UnknownName {
                    what: "drive for the anti-windup setting",
                    name: other.kind().name().to_string(),
                    allowed: "pid",
                }),
            }
        },
        ..OPTION
    },
    RunOption {
        name: "learn_from_pd",
        flag: Some("--learn-from-pd"),
        keyword: Some("learn_from_pd"),
        field: "drive.learn_from_pd",
        kind: Kind::Switch { flag_sets: true },
        help: "The controller beside the drive learns from the drive's P and D parts alone, a PID drive's integral left out (off by default: from its whole command)",
        heading: RETROFIT,
        scenario: true,
        apply: |a, v| {
            a.drive().learn_from_pd = v.switch("learn_from_pd")?;
            Ok(())
        },
        ..OPTION
    },
    // What the run writes.
    RunOption {
        name: "mcap",
        flag: Some("--out"),
        keyword: Some("mcap"),
        field: "(output)",
        kind: Kind::OutputFile,
        help: "Write an MCAP log (opens in Foxglove; stores the run description)",
        value_name: Some("FILE.mcap"),
        group: Group::Output,
        apply: |a, v| {
            a.outputs.mcap = Some(v.path("mcap")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "log_rate",
        flag: Some("--log-rate"),
        keyword: Some("log_rate"),
        field: "(output)",
        unit: "Hz",
        help: "Logging rate of the MCAP channels (Hz); the simulation still runs at full rate",
        group: Group::Output,
        sets: &["log_rate_hz"],
        apply: |a, v| {
            a.outputs.log_rate_hz = Some(v.number("log_rate")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "log_compression",
        flag: Some("--log-compression"),
        keyword: Some("log_compression"),
        field: "(output)",
        kind: Kind::Compression,
        help: "Compression of the MCAP log: none (fastest, largest), lz4, zstd (smallest)",
        group: Group::Output,
        default: || Some("none".into()),
        apply: |a, v| match v {
            Value::Compression(c) => {
                a.outputs.log_compression = *c;
                Ok(())
            }
            other => Err(wrong("log_compression", "a compression", other)),
        },
        ..OPTION
    },
    RunOption {
        name: "summary",
        flag: Some("--summary"),
        keyword: Some("summary"),
        field: "(output)",
        kind: Kind::OutputFile,
        help: "Write the summary as JSON",
        value_name: Some("FILE.json"),
        group: Group::Output,
        apply: |a, v| {
            a.outputs.summary = Some(v.path("summary")?);
            Ok(())
        },
        ..OPTION
    },
    RunOption {
        name: "plots",
        flag: Some("--plots"),
        keyword: Some("plots"),
        field: "(output)",
        kind: Kind::OutputFolder,
        help: "Write PNG figures into this folder (created if missing)",
        value_name: Some("DIR"),
        group: Group::Output,
        apply: |a, v| {
            a.outputs.plots = Some(v.path("plots")?);
            Ok(())
        },
        ..OPTION
    },
];
