//! The run description: everything that defines one closed-loop run, as
//! one serde type that every front end fills (the CLI's flags and run
//! files, Python's keywords, sweeps, MCAP metadata) and that is validated
//! in one place, [`ValidRun::new`](crate::sim::valid::ValidRun::new).

use crate::control::spec::ControllerSpec;
use crate::error::Error;
use crate::model::integrator::Integrator;
use crate::model::params::DeltaParams;
use crate::reference::spec::TrajectorySpec;
use crate::sim::actuator::Actuator;
use crate::sim::drive::Drive;
use serde::{Deserialize, Serialize};

/// Something that happens during a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Event {
    /// From `at_s` on, the payload is `kg` (sim 3: 2 kg at 4 s).
    Payload {
        /// When, s.
        at_s: f64,
        /// The new payload, kg.
        kg: f64,
    },
    /// A torque added to the controller's during `[from_s, to_s)`.
    Disturbance {
        /// Start, s.
        from_s: f64,
        /// End, s.
        to_s: f64,
        /// The torque per joint, N·m.
        torque_nm: [f64; 3],
    },
}

/// Gaussian noise on the measured `q` and `q̇`, seeded by
/// [`RunSpec::seed`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Standard deviation on `q`, rad.
    pub q_std_rad: f64,
    /// Standard deviation on `q̇`, rad/s.
    pub qd_std_rad_s: f64,
}

impl Noise {
    /// Ratio of the rate noise to the angle noise used by [`from_q_std`]
    /// (1/s): a drive's `q̇` is a difference of encoder angles, noisier than
    /// the angle; 10 is our choice (`docs/MODEL.md` §8).
    ///
    /// [`from_q_std`]: Self::from_q_std
    pub const QD_PER_Q: f64 = 10.0;

    /// Noise of `q_std_rad` on `q` and [`QD_PER_Q`](Self::QD_PER_Q) times
    /// that on `q̇`: what `--noise STD` means.
    pub fn from_q_std(q_std_rad: f64) -> Self {
        Self {
            q_std_rad,
            qd_std_rad_s: Self::QD_PER_Q * q_std_rad,
        }
    }
}

/// The paper's experiments (`docs/MODEL.md` §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The circle of Eq. (62), 8 s, from rest at the home.
    Sim1,
    /// The circle for 16 s; PD alone until 8 s, then the controller.
    Sim2,
    /// The helix of Eq. (63), 8 s, a 2 kg payload added at 4 s.
    Sim3,
}

impl Preset {
    /// All three, in order.
    pub const ALL: [Preset; 3] = [Preset::Sim1, Preset::Sim2, Preset::Sim3];

    /// `sim1`, `sim2` or `sim3`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Sim1 => "sim1",
            Preset::Sim2 => "sim2",
            Preset::Sim3 => "sim3",
        }
    }

    /// What it is, one line (for help texts).
    pub fn about(self) -> &'static str {
        match self {
            Preset::Sim1 => "The circle of Eq. (62), 8 s, from rest at the home",
            Preset::Sim2 => "The circle for 16 s; PD alone until 8 s, then the controller",
            Preset::Sim3 => "The helix of Eq. (63), 8 s, a 2 kg payload added at 4 s",
        }
    }
}

impl std::str::FromStr for Preset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "preset",
                name: s.to_string(),
                allowed: "sim1, sim2, sim3",
            })
    }
}

/// One closed-loop run, completely: what `delta-cli run` and Python's
/// `simulate` execute, what a run file holds and what every MCAP log
/// stores, so that a run replays bit for bit.
///
/// Every field has a default (below, and [`RunSpec::default`] is a run of
/// the helix without payload with SLIT2FNN); the paper's experiments are
/// [`RunSpec::preset`]. TOML and JSON round-trip exactly. A `RunSpec` is
/// only data: [`validate`](Self::validate) checks it, once, into a
/// [`ValidRun`](crate::sim::ValidRun), which cannot be changed afterwards.
///
/// ```
/// use delta_dyn::control::ControllerKind;
/// use delta_dyn::sim::{Preset, RunSpec};
///
/// let mut spec = RunSpec::preset(Preset::Sim3);
/// spec.controller = ControllerKind::Pd.default_spec();
/// let text = spec.to_toml()?;
/// assert_eq!(RunSpec::from_toml_str(&text)?, spec);
/// let run = spec.validate()?;          // every check, once
/// assert_eq!(run.steps(), 8000);
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSpec {
    /// The name reports give the run (`sim1`, …); none: the trajectory's.
    pub name: Option<String>,
    /// The reference. Default: the helix of Eq. (63).
    pub trajectory: TrajectorySpec,
    /// The controller with its settings. Default: SLIT2FNN with
    /// `it2fnn::Config::default()`.
    pub controller: ControllerSpec,
    /// The robot (plant). Default: [`DeltaParams::default`].
    pub robot: DeltaParams,
    /// Payload on the platform at the start, kg. Default 0. Range: ≥ 0.
    pub payload_kg: f64,
    /// Payload changes and torque disturbances, in any order. Default
    /// none.
    pub events: Vec<Event>,
    /// Sensor noise. Default none.
    pub noise: Option<Noise>,
    /// The actuator's limits, encoder and delay. Default none (the ideal
    /// actuator of the paper).
    pub actuator: Option<Actuator>,
    /// An existing drive controller the run's controller works beside (a
    /// retrofit). Default none: the run's controller alone.
    pub drive: Option<Drive>,
    /// Sim 2's switch: PD alone until this time (s), then the controller.
    /// The PD has the controller's own gains
    /// ([`ControllerSpec::pd_gains`]; the default gains for computed
    /// torque). The report's `window` starts here when it falls inside the
    /// run. Default none. Range: ≥ 0.
    pub switch_at_s: Option<f64>,
    /// Simulated time, s. Default 8 (the paper's sims 1 and 3). Range: > 0.
    pub duration_s: f64,
    /// Control period, s. Default 1e-3 (`docs/MODEL.md` §8). Range:
    /// (0, `duration_s`].
    pub dt_s: f64,
    /// Plant integration steps per control period. Default 1: RK4 at 1 ms
    /// is accurate far below the errors of interest (computed torque with
    /// the exact model tracks the circle to ~2e-6 rad). Range: ≥ 1.
    pub substeps: u32,
    /// How the plant is integrated. Default RK4.
    pub integrator: Integrator,
    /// Seed of the sensor noise. Default 1.
    pub seed: u64,
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            name: None,
            trajectory: TrajectorySpec::default(),
            controller: ControllerSpec::default(),
            robot: DeltaParams::default(),
            payload_kg: 0.0,
            events: Vec::new(),
            noise: None,
            actuator: None,
            drive: None,
            switch_at_s: None,
            duration_s: 8.0,
            dt_s: 1e-3,
            substeps: 1,
            integrator: Integrator::default(),
            seed: 1,
        }
    }
}

impl RunSpec {
    /// The paper's sim 1, 2 or 3 (`docs/MODEL.md` §9) with the default
    /// SLIT2FNN controller.
    pub fn preset(p: Preset) -> Self {
        let base = Self {
            name: Some(p.name().into()),
            ..Self::default()
        };
        match p {
            Preset::Sim1 => Self {
                trajectory: TrajectorySpec::Circle {},
                ..base
            },
            Preset::Sim2 => Self {
                trajectory: TrajectorySpec::Circle {},
                duration_s: 16.0,
                switch_at_s: Some(8.0),
                ..base
            },
            Preset::Sim3 => Self {
                events: vec![Event::Payload { at_s: 4.0, kg: 2.0 }],
                ..base
            },
        }
    }

    /// The name reports give the run: [`name`](Self::name), or the
    /// trajectory's.
    pub fn display_name(&self) -> &str {
        self.name
            .as_deref()
            .unwrap_or_else(|| self.trajectory.name())
    }

    /// The payload schedule as one step `(kg, at_s)`: the first payload
    /// event, or the initial payload at 0 s.
    pub fn payload_step(&self) -> (f64, f64) {
        self.events
            .iter()
            .find_map(|e| match *e {
                Event::Payload { at_s, kg } => Some((kg, at_s)),
                Event::Disturbance { .. } => None,
            })
            .unwrap_or((self.payload_kg, 0.0))
    }

    /// Replaces the payload schedule with one step: `kg` from `at_s` on
    /// (`at_s = 0`: from the start). Disturbances are kept.
    pub fn set_payload_step(&mut self, kg: f64, at_s: f64) {
        self.events.retain(|e| !matches!(e, Event::Payload { .. }));
        if at_s == 0.0 {
            self.payload_kg = kg;
        } else {
            self.payload_kg = 0.0;
            self.events.push(Event::Payload { at_s, kg });
        }
    }

    /// The plant's friction (viscous and Coulomb) scaled by `factor`, for
    /// a robustness study.
    pub fn scale_friction(&mut self, factor: f64) {
        self.robot = self.robot.with_friction_scale(factor);
    }

    /// Every mass of the plant scaled by `factor`, for a robustness study,
    /// while model-based controllers keep the nominal model (their own mass
    /// scale divided by `factor`).
    pub fn scale_masses(&mut self, factor: f64) {
        self.robot = self.robot.with_mass_scale(factor);
        if let Some(m) = self.controller.model_mass_scale_mut() {
            *m /= factor;
        }
    }

    /// Parses TOML (missing keys take their defaults; unknown keys are
    /// errors). Not validated: see [`validate`](Self::validate).
    pub fn from_toml_str(text: &str) -> Result<Self, Error> {
        crate::input::parse_toml("<string>", text)
    }

    /// Reads a TOML file.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        crate::input::load_toml(path.as_ref())
    }

    /// Parses JSON.
    pub fn from_json_str(text: &str) -> Result<Self, Error> {
        crate::input::parse_json("<json>", text)
    }

    /// The description as TOML (exact: it parses back to the same value).
    pub fn to_toml(&self) -> Result<String, Error> {
        toml::to_string_pretty(self).map_err(|e| Error::Parse {
            path: "<run description>".into(),
            message: e.to_string(),
        })
    }

    /// The description as one line of JSON (exact).
    pub fn to_json(&self) -> String {
        // Serializing plain data to a string cannot fail; an empty object
        // would be rejected on the way back.
        serde_json::to_string(self).unwrap_or_default()
    }
}
