//! The result of a run: its metrics, takeover and guard counters, with the
//! stable field names of the CLI's `--summary` file and Python's
//! `simulate`.

use crate::sim::metrics::Metrics;
use it2fnn::GuardStats;
use serde::{Deserialize, Serialize};

/// What a run returns. As JSON (`--summary`): `scenario`, `controller`,
/// `duration_s`, `dt_s`, `payload_kg`, the whole-run [`Metrics`] fields
/// flat (`rmse_joint_rad`, `rmse_position_m`, `max_abs_error_joint_rad`,
/// `max_abs_error_position_m`, `from_s`, `to_s`, `samples`), `window`,
/// `takeover_time_s`, `takeover_per_joint_s`, `guard_counts`, `actuator`
/// (runs with an actuator only), `wall_time_s`, `real_time_factor`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The run's name ([`RunSpec::display_name`](crate::sim::spec::RunSpec::display_name)).
    pub scenario: String,
    /// Controller name, `first+second` after a switch (`pd+slit2fnn`).
    pub controller: String,
    /// Duration, s.
    pub duration_s: f64,
    /// Control period, s.
    pub dt_s: f64,
    /// Largest payload during the run, kg.
    pub payload_kg: f64,
    /// Errors over the whole run.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// Errors over the window after the switch (the whole run otherwise).
    pub window: Metrics,
    /// When every joint's network took over for good, s (None if not, or
    /// if no learning controller ran): the first time after which the
    /// 50 ms low-passed `|τ_NN|` stays above `|τ_PD|` on every joint.
    pub takeover_time_s: Option<f64>,
    /// The same per joint, s.
    pub takeover_per_joint_s: [Option<f64>; 3],
    /// Guard counters summed over the joints at the end; None for
    /// controllers that do not learn.
    pub guard_counts: Option<GuardStats>,
    /// What the actuator limited, for runs with an
    /// [`Actuator`](crate::sim::actuator::Actuator) (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<crate::sim::actuator::ActuatorStats>,
    /// Wall-clock time of the closed loop, s.
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}
