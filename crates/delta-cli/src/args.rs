//! The options shared by several subcommands, parsed into what the run
//! path takes ([`RunOverrides`], [`Tuning`]); nothing here
//! runs anything.

use crate::units;
use clap::{ArgGroup, Args};
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, Tuning};
use delta_dyn::model::DeltaParams;
use delta_dyn::reference::TrajectorySpec;
use delta_dyn::sim::Preset;
use delta_run::{ActuatorOverrides, Base, DriveOverrides, RunInput, RunOverrides};
use std::path::PathBuf;

/// The scenario of a run. Every option is optional: without one the run
/// has the value of its base (`--preset`, `--spec`, `--spec-from`, or the
/// default description: the helix, no payload, SLIT2FNN, 8 s at 1 ms).
#[derive(Args, Debug, Clone, Default)]
#[command(group(ArgGroup::new("base").args(["preset", "spec", "spec_from"])))]
pub struct ScenarioArgs {
    /// Start from the paper's sim 1, 2 or 3 (other options override it)
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Start from a run file (TOML, or JSON for .json; see `defaults --spec-file`)
    #[arg(long, value_name = "FILE")]
    pub spec: Option<PathBuf>,
    /// Start from the run stored in an MCAP log: replays it bit for bit
    #[arg(long, value_name = "LOG.mcap")]
    pub spec_from: Option<PathBuf>,
    /// The name reports give the run
    #[arg(long)]
    pub name: Option<String>,
    /// circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    #[arg(long, value_parser = trajectory)]
    pub trajectory: Option<TrajectorySpec>,
    /// Payload (kg or g), e.g. 2kg, 500g
    #[arg(long, value_parser = units::mass, allow_hyphen_values = true)]
    pub payload: Option<f64>,
    /// When the payload arrives (s or ms); 0s = from the start
    #[arg(long, value_parser = units::time, allow_hyphen_values = true)]
    pub payload_at: Option<f64>,
    /// Simulated duration (s or ms)
    #[arg(long, value_parser = units::time, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Control period (s, ms or us)
    #[arg(long, value_parser = units::time, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Plant integration steps (RK4) per control period
    #[arg(long)]
    pub substeps: Option<u32>,
    /// Run PD alone until this time, then the controller (sim 2: 8s)
    #[arg(long, value_parser = units::time, allow_hyphen_values = true)]
    pub switch_at: Option<f64>,
    /// Robot parameters (TOML, see `delta-cli defaults`)
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Every controller's settings (TOML, see `delta-cli defaults`)
    #[arg(long, value_name = "FILE")]
    pub controller_config: Option<PathBuf>,
    /// Sensor noise on q (rad), 10x that on q̇ (rad/s), e.g. --noise 1e-4
    #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
    pub noise: Option<f64>,
    /// Seed of the sensor noise (and of a sweep's draws)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Actuator torque saturation per joint (N·m), e.g. 12Nm
    #[arg(long, value_parser = units::torque, allow_hyphen_values = true, help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)")]
    pub torque_limit: Option<f64>,
    /// Actuator torque slew-rate limit (N·m/s), e.g. 2000Nm/s
    #[arg(long, value_parser = units::torque_rate, allow_hyphen_values = true, help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)")]
    pub slew: Option<f64>,
    /// Encoder counts per revolution (2 to 2^30): quantized angles, rates by finite differences
    #[arg(
        long,
        help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)"
    )]
    pub encoder_counts: Option<u32>,
    /// Computation delay of the controller's torque, whole control periods (0 to 1000)
    #[arg(
        long,
        value_name = "PERIODS",
        help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)"
    )]
    pub delay: Option<u32>,
    /// The drive does not tell the controller when it saturates (no learning anti-windup)
    #[arg(
        long,
        help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)"
    )]
    pub no_saturation_report: bool,
    /// An existing drive's controller (pd, pid, pd-gravity, computed-torque) beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    #[arg(
        long,
        value_enum,
        help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)"
    )]
    pub drive: Option<ControllerKind>,
    /// Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    #[arg(
        long,
        help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)"
    )]
    pub drive_ticks: Option<u32>,
    /// K_P (N·m/rad) of the drive's controller
    #[arg(long, value_parser = units::number, allow_hyphen_values = true, help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)")]
    pub drive_kp: Option<f64>,
    /// K_D (N·m·s/rad) of the drive's controller
    #[arg(long, value_parser = units::number, allow_hyphen_values = true, help_heading = "Actuator and drive (a retrofit, docs/RETROFIT.md)")]
    pub drive_kd: Option<f64>,
}

/// Gains set on the controller(s) where they have them.
#[derive(Args, Debug, Clone, Default)]
pub struct TuningArgs {
    /// K_P (N·m/rad) of the controller's PD part
    #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
    pub kp: Option<f64>,
    /// K_D (N·m·s/rad) of the controller's PD part
    #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
    pub kd: Option<f64>,
    /// Learning rate β (N·m/s) of SLIT2FNN and T1FNN
    #[arg(long, value_parser = units::number, allow_hyphen_values = true)]
    pub beta: Option<f64>,
}

impl TuningArgs {
    /// The gains.
    pub fn tuning(&self) -> Tuning {
        Tuning {
            kp: self.kp,
            kd: self.kd,
            beta: self.beta,
        }
    }
}

fn trajectory(s: &str) -> Result<TrajectorySpec, String> {
    delta_run::parse_trajectory(s).map_err(|e| e.to_string())
}

impl ScenarioArgs {
    /// The base and the options, as the run path takes them (the robot and
    /// controller files are read here).
    pub fn overrides(&self, tuning: Tuning) -> Result<RunOverrides, Error> {
        Ok(RunOverrides {
            controller_config: self
                .controller_config
                .as_ref()
                .map(ControllerConfig::from_toml_file)
                .transpose()?,
            tuning,
            robot: self
                .robot
                .as_ref()
                .map(DeltaParams::from_toml_file)
                .transpose()?,
            ..self.given()
        })
    }

    /// The options the flags give, without reading the files they name
    /// (no robot, controller settings or gains).
    fn given(&self) -> RunOverrides {
        let base = match (&self.preset, &self.spec, &self.spec_from) {
            (Some(p), _, _) => Base::Preset(*p),
            (_, Some(f), _) | (_, _, Some(f)) => Base::File(f.clone()),
            _ => Base::Default,
        };
        RunOverrides {
            base,
            name: self.name.clone(),
            trajectory: self.trajectory.clone(),
            controller: None,
            controller_spec: None,
            controller_config: None,
            tuning: Tuning::default(),
            robot: None,
            payload_kg: self.payload,
            payload_at_s: self.payload_at,
            duration_s: self.duration,
            dt_s: self.dt,
            substeps: self.substeps,
            switch_at_s: self.switch_at,
            noise_q_std_rad: self.noise,
            seed: self.seed,
            actuator: ActuatorOverrides {
                whole: None,
                torque_limit_nm: self.torque_limit,
                slew_nm_per_s: self.slew,
                encoder_counts: self.encoder_counts,
                delay_periods: self.delay,
                report_saturation: self.no_saturation_report.then_some(false),
            },
            drive: DriveOverrides {
                kind: self.drive,
                spec: None,
                ticks: self.drive_ticks,
                tuning: Tuning {
                    kp: self.drive_kp,
                    kd: self.drive_kd,
                    beta: None,
                },
            },
        }
    }
}

impl crate::Flags for ScenarioArgs {
    /// The flags that set a description's field, if the user gave them:
    /// for error messages in the user's words (which inputs set which
    /// field is `delta_run::set_by`'s table).
    fn flag_for(&self, field: &str) -> Option<String> {
        let given = self.given();
        let flags: Vec<&str> = delta_run::set_by(field, |i| given.gives(i))
            .into_iter()
            .map(flag)
            .collect();
        (!flags.is_empty()).then(|| flags.join(" and "))
    }

    /// What to change when a field the user did not give is out of range
    /// because of one they did (a preset's payload step after a shortened
    /// run).
    fn hint_for(&self, field: &str) -> Option<&'static str> {
        match field {
            "payload event at_s" => {
                Some("the base's payload step; move it with --payload-at or lengthen --duration")
            }
            _ => None,
        }
    }
}

/// The flag of `input`, as the user types it.
fn flag(input: RunInput) -> &'static str {
    use RunInput::*;
    match input {
        Payload => "--payload",
        PayloadAt => "--payload-at",
        Duration => "--duration",
        Dt => "--dt",
        Substeps => "--substeps",
        SwitchAt => "--switch-at",
        Trajectory => "--trajectory",
        Noise => "--noise",
        TorqueLimit => "--torque-limit",
        Slew => "--slew",
        EncoderCounts => "--encoder-counts",
        Delay => "--delay",
        DriveTicks => "--drive-ticks",
    }
}
