//! An existing drive controller running at its own rate beside the run's
//! controller, which only sees its command (a retrofit,
//! `docs/RETROFIT.md`).

use crate::control::feedback::PdGains;
use crate::control::spec::{ControllerKind, ControllerSpec};
use crate::error::{Error, check};
use serde::{Deserialize, Serialize};

/// An existing drive's own controller, run by the plant at `ticks` drive
/// periods per control period (`ticks = 4` with a 1 ms control period: a
/// 4 kHz drive loop under a 1 kHz learning loop). The run's controller
/// sees the drive's command `τ_fb` at the start of each control period
/// ([`ControlInput::tau_fb`](crate::control::controller::ControlInput::tau_fb)) and adds its
/// own torque to the drive's, held over the period: SLIT2FNN then learns
/// from the drive (feedback-error learning) and adds `−τ_NN`.
///
/// ```toml
/// [drive]
/// ticks = 4
/// [drive.controller]
/// kind = "pid"
/// kp = 80.0
/// kd = 5.0
/// ki = 50.0
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Drive {
    /// The drive's controller: `pd`, `pid`, `pd-gravity` or
    /// `computed-torque` with its settings. Default PD with the default
    /// gains ([`PdGains::default`]).
    pub controller: ControllerSpec,
    /// Drive periods per control period. Default 1. Range: 1 to 100.
    pub ticks: u32,
    /// What the controller beside the drive learns from: the drive's
    /// whole command (`false`, the default: feedback-error learning), or
    /// its proportional and derivative parts alone (`true`: a PID drive's
    /// integral left out, so the network learns what the integral would
    /// otherwise carry; `docs/RETROFIT.md` measures it). Either way the
    /// plant gets the drive's whole command.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub learn_from_pd: bool,
}

impl Default for Drive {
    fn default() -> Self {
        Self {
            controller: ControllerSpec::Pd(PdGains::default()),
            ticks: 1,
            learn_from_pd: false,
        }
    }
}

impl Drive {
    /// Largest [`ticks`](Self::ticks).
    pub const MAX_TICKS: u32 = 100;

    /// The controllers a drive can run: feedback and model-based ones, not
    /// the learning ones (which run beside a drive) nor none.
    pub const KINDS: [ControllerKind; 4] = [
        ControllerKind::Pd,
        ControllerKind::Pid,
        ControllerKind::PdGravity,
        ControllerKind::ComputedTorque,
    ];

    /// Checks the drive's controller and its rate.
    pub fn validate(&self) -> Result<(), Error> {
        check(
            "drive ticks",
            f64::from(self.ticks),
            (1..=Self::MAX_TICKS).contains(&self.ticks),
            "1 to 100 drive periods per control period",
        )?;
        let kind = self.controller.kind();
        if Self::KINDS.contains(&kind) {
            self.controller.validate()
        } else {
            Err(Error::UnknownName {
                what: "drive controller",
                name: kind.name().to_string(),
                allowed: "pd, pid, pd-gravity, computed-torque",
            })
        }
    }
}
