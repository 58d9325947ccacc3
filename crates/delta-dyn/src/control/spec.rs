//! The controller of a run as data: which controller, with its settings,
//! as a run description holds it, and the bundle of every controller's
//! settings that `--controller-config` files hold.

use crate::control::controller::Controller;
use crate::control::feedback::{NoTorque, Pd, PdGains, Pid, PidGains};
use crate::control::learning::{NetworkConfig, learning_controller};
use crate::control::model_based::{
    ComputedTorque, ComputedTorqueConfig, PdGravity, PdGravityConfig,
};
use crate::error::Error;
use crate::model::params::DeltaParams;
use it2fnn::Kind;
use serde::{Deserialize, Serialize};

/// The controllers a run can use, by their names (`slit2fnn`, `t1fnn`,
/// `pd`, `pid`, `pd-gravity`, `computed-torque`, `none`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// PD + interval type-2 FNN (the paper's SLIT2FNN).
    Slit2fnn,
    /// PD + type-1 FNN with the same learning laws.
    T1fnn,
    /// PD alone.
    Pd,
    /// PID with anti-windup.
    Pid,
    /// PD with model-based gravity compensation.
    PdGravity,
    /// Model-based computed torque.
    ComputedTorque,
    /// No controller, zero torque: beside a [`Drive`](crate::sim::drive::Drive), the
    /// drive alone (the baseline of a retrofit).
    None,
    /// The caller's own controller (Python code, a policy): a description
    /// can name it but not build it; see [`ValidRun::run_with`](crate::sim::valid::ValidRun::run_with).
    External,
}

impl ControllerKind {
    /// Every kind that controls alone, in the order tables list them
    /// (not [`None`](Self::None) nor [`External`](Self::External)).
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Pd,
        ControllerKind::Pid,
        ControllerKind::PdGravity,
        ControllerKind::ComputedTorque,
        ControllerKind::T1fnn,
        ControllerKind::Slit2fnn,
    ];

    /// Every kind a user can name, in the order help texts list them:
    /// [`ALL`](Self::ALL)'s with [`None`](Self::None), not
    /// [`External`](Self::External).
    pub const NAMED: [ControllerKind; 7] = [
        ControllerKind::Slit2fnn,
        ControllerKind::T1fnn,
        ControllerKind::Pd,
        ControllerKind::Pid,
        ControllerKind::PdGravity,
        ControllerKind::ComputedTorque,
        ControllerKind::None,
    ];

    /// What it is, one line (for help texts).
    pub fn about(self) -> &'static str {
        match self {
            ControllerKind::Slit2fnn => "PD + interval type-2 FNN (the paper's SLIT2FNN)",
            ControllerKind::T1fnn => "PD + type-1 FNN with the same learning laws",
            ControllerKind::Pd => "PD alone",
            ControllerKind::Pid => "PID with anti-windup",
            ControllerKind::PdGravity => "PD with model-based gravity compensation",
            ControllerKind::ComputedTorque => "Model-based computed torque",
            ControllerKind::None => "No controller, zero torque: beside a drive, the drive alone",
            ControllerKind::External => "The caller's own controller",
        }
    }

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Slit2fnn => "slit2fnn",
            ControllerKind::T1fnn => "t1fnn",
            ControllerKind::Pd => "pd",
            ControllerKind::Pid => "pid",
            ControllerKind::PdGravity => "pd-gravity",
            ControllerKind::ComputedTorque => "computed-torque",
            ControllerKind::None => "none",
            ControllerKind::External => "external",
        }
    }

    /// Whether it learns (and so reports a takeover time and guards).
    pub fn learns(self) -> bool {
        matches!(self, ControllerKind::Slit2fnn | ControllerKind::T1fnn)
    }

    /// This controller with its default settings.
    pub fn default_spec(self) -> ControllerSpec {
        ControllerConfig::default().spec(self)
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Self::NAMED
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| Error::UnknownName {
                what: "controller",
                name: s.to_string(),
                allowed: "slit2fnn, t1fnn, pd, pid, pd-gravity, computed-torque, none",
            })
    }
}

/// A controller and its settings, tagged by `kind`:
///
/// ```toml
/// [controller]
/// kind = "pd"
/// kp = 100.0
/// kd = 5.0
/// ```
///
/// PD gains appear once: in `it2fnn` for the learning controllers, in the
/// controller's own fields for the others.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControllerSpec {
    /// PD + interval type-2 FNN.
    Slit2fnn(NetworkConfig),
    /// PD + type-1 FNN.
    T1fnn(NetworkConfig),
    /// PD alone.
    Pd(PdGains),
    /// PID with anti-windup.
    Pid(PidGains),
    /// PD with gravity compensation from a model.
    PdGravity(PdGravityConfig),
    /// Computed torque from a model.
    ComputedTorque(ComputedTorqueConfig),
    /// No controller (zero torque): with a drive, the drive alone.
    None {},
    /// The caller's own controller, given to the run alongside the
    /// description (a log of such a run replays only with it).
    External {},
}

impl Default for ControllerSpec {
    /// SLIT2FNN with `it2fnn::Config::default()`, 2 × 2 MFs.
    fn default() -> Self {
        Self::Slit2fnn(NetworkConfig::default())
    }
}

/// A gain a controller may have, by the name options and settings give
/// it: `kp` (N·m/rad) and `kd` (N·m·s/rad) of every controller with a PD
/// part, `ki` (N·m/(rad·s)) of PID, `beta` (N·m/s, the learning rate) of
/// SLIT2FNN and T1FNN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gain {
    /// `K_P`, N·m/rad.
    Kp,
    /// `K_D`, N·m·s/rad.
    Kd,
    /// `K_I`, N·m/(rad·s).
    Ki,
    /// The learning rate β, N·m/s.
    Beta,
}

impl Gain {
    /// Which gains a drive's controller has, in words (for the error of a
    /// gain it lacks; [`ControllerSpec::gain_mut`] is the rule).
    pub const OF_DRIVES: &'static str =
        "kp and kd for a pd, pid or pd-gravity drive; ki for a pid drive";

    /// Which of the gains a run's options set its controller has, in
    /// words (for the error of a gain it lacks).
    pub const OF_CONTROLLERS: &'static str =
        "kp and kd for pd, pid, pd-gravity, slit2fnn, t1fnn; beta for slit2fnn, t1fnn";

    /// `kp`, `kd`, `ki` or `beta`.
    pub fn name(self) -> &'static str {
        match self {
            Gain::Kp => "kp",
            Gain::Kd => "kd",
            Gain::Ki => "ki",
            Gain::Beta => "beta",
        }
    }
}

impl ControllerSpec {
    /// Which controller.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::Slit2fnn(_) => ControllerKind::Slit2fnn,
            Self::T1fnn(_) => ControllerKind::T1fnn,
            Self::Pd(_) => ControllerKind::Pd,
            Self::Pid(_) => ControllerKind::Pid,
            Self::PdGravity(_) => ControllerKind::PdGravity,
            Self::ComputedTorque(_) => ControllerKind::ComputedTorque,
            Self::None {} => ControllerKind::None,
            Self::External {} => ControllerKind::External,
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), Error> {
        match self {
            Self::Slit2fnn(n) | Self::T1fnn(n) => n.validate(),
            Self::Pd(g) => g.validate(),
            Self::Pid(g) => g.validate(),
            Self::PdGravity(c) => c.validate(),
            Self::ComputedTorque(c) => c.validate(),
            Self::None {} | Self::External {} => Ok(()),
        }
    }

    /// The controller, for the robot `params` (the model-based ones build
    /// their model from it).
    pub fn build(&self, params: &DeltaParams) -> Result<Box<dyn Controller>, Error> {
        Ok(match self {
            Self::Slit2fnn(n) => learning_controller(Kind::Type2, n)?,
            Self::T1fnn(n) => learning_controller(Kind::Type1, n)?,
            Self::Pd(g) => Box::new(Pd::new(*g)?),
            Self::Pid(g) => Box::new(Pid::new(*g)?),
            Self::PdGravity(c) => Box::new(PdGravity::new(*c, params)?),
            Self::ComputedTorque(c) => Box::new(ComputedTorque::new(*c, params)?),
            Self::None {} => Box::new(NoTorque),
            Self::External {} => {
                return Err(Error::External {
                    what: "controller",
                    message: "the description names the caller's own controller; run it with \
                              ValidRun::run_with (from Python: simulate(controller=obj))"
                        .into(),
                });
            }
        })
    }

    /// The gains of its PD part, if it has one (computed torque has
    /// none): the PD that runs alone before a switch.
    pub fn pd_gains(&self) -> Option<PdGains> {
        match self {
            Self::Slit2fnn(n) | Self::T1fnn(n) => Some(PdGains {
                kp: n.it2fnn.kp,
                kd: n.it2fnn.kd,
            }),
            Self::Pd(g) => Some(*g),
            Self::Pid(g) => Some(g.pd()),
            Self::PdGravity(c) => Some(c.pd()),
            Self::ComputedTorque(_) | Self::None {} | Self::External {} => None,
        }
    }

    /// The mass scale of a model-based controller's model.
    pub fn model_mass_scale_mut(&mut self) -> Option<&mut f64> {
        match self {
            Self::PdGravity(c) => Some(&mut c.mass_scale),
            Self::ComputedTorque(c) => Some(&mut c.mass_scale),
            _ => None,
        }
    }

    /// The gain `g` of this controller, if it has one.
    pub fn gain_mut(&mut self, g: Gain) -> Option<&mut f64> {
        match (self, g) {
            (Self::Slit2fnn(n) | Self::T1fnn(n), Gain::Kp) => Some(&mut n.it2fnn.kp),
            (Self::Slit2fnn(n) | Self::T1fnn(n), Gain::Kd) => Some(&mut n.it2fnn.kd),
            (Self::Slit2fnn(n) | Self::T1fnn(n), Gain::Beta) => Some(&mut n.it2fnn.beta),
            (Self::Pd(p), Gain::Kp) => Some(&mut p.kp),
            (Self::Pd(p), Gain::Kd) => Some(&mut p.kd),
            (Self::Pid(p), Gain::Kp) => Some(&mut p.kp),
            (Self::Pid(p), Gain::Kd) => Some(&mut p.kd),
            (Self::Pid(p), Gain::Ki) => Some(&mut p.ki),
            (Self::PdGravity(c), Gain::Kp) => Some(&mut c.kp),
            (Self::PdGravity(c), Gain::Kd) => Some(&mut c.kd),
            _ => None,
        }
    }

    /// Sets the gain `g` to `value` if this controller has it; returns
    /// whether it has. The value is checked when the run is validated.
    ///
    /// ```
    /// use delta_dyn::control::{ControllerKind, Gain};
    ///
    /// let mut pid = ControllerKind::Pid.default_spec();
    /// assert!(pid.set_gain(Gain::Ki, 40.0));
    /// assert!(!pid.set_gain(Gain::Beta, 2.0)); // PID does not learn
    /// ```
    pub fn set_gain(&mut self, g: Gain, value: f64) -> bool {
        match self.gain_mut(g) {
            Some(slot) => {
                *slot = value;
                true
            }
            None => false,
        }
    }
}

/// Every controller's settings, as in `--controller-config ctl.toml`: a
/// section per controller (`network` for SLIT2FNN and T1FNN); missing
/// keys take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// PD.
    pub pd: PdGains,
    /// PID.
    pub pid: PidGains,
    /// PD with gravity compensation.
    pub pd_gravity: PdGravityConfig,
    /// Computed torque.
    pub computed_torque: ComputedTorqueConfig,
    /// SLIT2FNN and T1FNN.
    pub network: NetworkConfig,
}

impl ControllerConfig {
    /// The controller `kind` with these settings.
    pub fn spec(&self, kind: ControllerKind) -> ControllerSpec {
        match kind {
            ControllerKind::Slit2fnn => ControllerSpec::Slit2fnn(self.network),
            ControllerKind::T1fnn => ControllerSpec::T1fnn(self.network),
            ControllerKind::Pd => ControllerSpec::Pd(self.pd),
            ControllerKind::Pid => ControllerSpec::Pid(self.pid),
            ControllerKind::PdGravity => ControllerSpec::PdGravity(self.pd_gravity),
            ControllerKind::ComputedTorque => ControllerSpec::ComputedTorque(self.computed_torque),
            ControllerKind::None => ControllerSpec::None {},
            ControllerKind::External => ControllerSpec::External {},
        }
    }

    /// Checks every section, used or not.
    pub fn validate(&self) -> Result<(), Error> {
        ControllerKind::ALL.iter().try_for_each(|&k| {
            self.spec(k).validate().map_err(|e| Error::InSection {
                section: k.name(),
                source: Box::new(e),
            })
        })
    }

    /// Parses TOML and checks every section.
    pub fn from_toml_str(text: &str) -> Result<Self, Error> {
        let c: Self = crate::input::parse_toml("<string>", text)?;
        c.validate()?;
        Ok(c)
    }

    /// Reads a TOML file and checks every section.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let c: Self = crate::input::load_toml(path.as_ref())?;
        c.validate()?;
        Ok(c)
    }

    /// The settings as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }
}
