//! The retrofit study: the paper's scenarios with an existing PD drive,
//! alone and with SLIT2FNN added beside it, on the ideal actuator and on
//! real ones (an encoder, a computation delay, a torque limit that binds,
//! a faster drive loop). `delta-cli retrofit` prints it; `docs/RETROFIT.md`
//! shows it.

use crate::outputs::{Outcome, Outputs, run};
use delta_dyn::Error;
use delta_dyn::control::{ControllerKind, ControllerSpec};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Actuator, Cancel, Drive, Preset, Report, RunSpec};
use serde::Serialize;

/// The scenarios of the study: the paper's three and pick-and-place with
/// sim 3's payload step (2 kg at 4 s).
pub const RETROFIT_SCENARIOS: [&str; 4] = ["sim1", "sim2", "sim3", "pick-place"];

/// The scenario named `name` (one of [`RETROFIT_SCENARIOS`]) before the
/// drive is added.
pub fn retrofit_scenario(name: &str) -> Result<RunSpec, Error> {
    Ok(match name {
        "pick-place" => RunSpec {
            trajectory: TrajectorySpec::PickPlace(PickPlace::default()),
            name: Some("pick-place".into()),
            ..RunSpec::preset(Preset::Sim3)
        },
        other => RunSpec::preset(other.parse()?),
    })
}

/// What the actuator and the drive are in one case of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RetrofitCase {
    /// The paper's ideal actuator, the drive at the control rate.
    Ideal,
    /// A quantized encoder (rates by finite differences).
    Encoder,
    /// One control period of computation delay on the network's torque.
    Delay,
    /// A torque limit below the drive's peak (it binds).
    TorqueLimit,
    /// The torque limit with a drive that does not report its saturation:
    /// no learning anti-windup.
    TorqueLimitUnreported,
    /// Encoder, delay and torque limit together.
    All,
    /// The ideal actuator with the drive's loop 4 × faster than the
    /// network's (4 kHz under 1 kHz).
    Drive4x,
}

impl RetrofitCase {
    /// Every case, in the order the table lists them.
    pub const ALL: [RetrofitCase; 7] = [
        RetrofitCase::Ideal,
        RetrofitCase::Encoder,
        RetrofitCase::Delay,
        RetrofitCase::TorqueLimit,
        RetrofitCase::TorqueLimitUnreported,
        RetrofitCase::All,
        RetrofitCase::Drive4x,
    ];

    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            RetrofitCase::Ideal => "ideal",
            RetrofitCase::Encoder => "encoder",
            RetrofitCase::Delay => "delay",
            RetrofitCase::TorqueLimit => "torque-limit",
            RetrofitCase::TorqueLimitUnreported => "torque-limit, unreported",
            RetrofitCase::All => "all",
            RetrofitCase::Drive4x => "drive-4x",
        }
    }
}

/// The study's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RetrofitStudy {
    /// Encoder counts per revolution of the `encoder` case. Default 2¹⁴
    /// (a 14-bit absolute encoder, the figure).
    pub encoder_counts: u32,
    /// Delay of the `delay` case, control periods. Default 1.
    pub delay_periods: u32,
    /// The `torque-limit` case limits each scenario's torque to this
    /// fraction of the largest torque its drive alone asks for on the
    /// ideal actuator. Default 0.85: below the peak, so it binds (with a
    /// payload, at the payload step), and high enough that the drive
    /// alone still holds the robot.
    pub limit_fraction: f64,
}

impl Default for RetrofitStudy {
    fn default() -> Self {
        Self {
            encoder_counts: 1 << 14,
            delay_periods: 1,
            limit_fraction: 0.85,
        }
    }
}

/// One scenario and case: the drive alone and the drive with SLIT2FNN.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RetrofitRow {
    /// The scenario (one of [`RETROFIT_SCENARIOS`]).
    pub scenario: String,
    /// The case.
    pub case: RetrofitCase,
    /// The torque limit of the case, N·m.
    pub torque_limit_nm: Option<f64>,
    /// Joint RMSE of the drive alone over the report window, rad.
    pub drive_rmse_rad: [f64; 3],
    /// Joint RMSE with SLIT2FNN beside the drive, rad.
    pub retrofit_rmse_rad: [f64; 3],
    /// `1 − mean(retrofit RMSE) / mean(drive RMSE)`: the share of the
    /// drive's error the network removes.
    pub improvement: f64,
    /// When the network carries the load ([`Report::takeover_time_s`]), s.
    pub takeover_s: Option<f64>,
    /// Periods the actuator limited some joint's torque, with the network.
    pub limited_periods: u64,
    /// When the actuator first limited a joint's torque, with the network, s.
    pub first_limited_s: Option<f64>,
    /// Learning steps frozen by the saturation report (anti-windup).
    pub saturation_frozen: u64,
}

fn mean(v: [f64; 3]) -> f64 {
    v.iter().sum::<f64>() / 3.0
}

impl RetrofitStudy {
    /// Checks the settings (the encoder and delay as an [`Actuator`] does).
    pub fn validate(&self) -> Result<(), Error> {
        Actuator {
            encoder_counts: Some(self.encoder_counts),
            delay_periods: self.delay_periods,
            ..Actuator::default()
        }
        .validate()?;
        let f = self.limit_fraction;
        if f.is_finite() && f > 0.0 && f <= 1.0 {
            Ok(())
        } else {
            Err(Error::InvalidParam {
                field: "limit_fraction",
                value: f,
                allowed: "(0, 1]",
            })
        }
    }

    /// The two descriptions of `scenario` in `case` (drive alone, drive
    /// with SLIT2FNN); `limit_nm` is the case's torque limit.
    pub fn specs(
        &self,
        scenario: &str,
        case: RetrofitCase,
        limit_nm: Option<f64>,
    ) -> Result<[RunSpec; 2], Error> {
        let base = retrofit_scenario(scenario)?;
        let encoder = Some(self.encoder_counts);
        let actuator = match case {
            // An actuator without limits is the ideal one; it reports the
            // torques asked (the torque limit's reference).
            RetrofitCase::Ideal | RetrofitCase::Drive4x => Some(Actuator::default()),
            RetrofitCase::Encoder => Some(Actuator {
                encoder_counts: encoder,
                ..Actuator::default()
            }),
            RetrofitCase::Delay => Some(Actuator {
                delay_periods: self.delay_periods,
                ..Actuator::default()
            }),
            RetrofitCase::TorqueLimit => Some(Actuator {
                torque_limit_nm: limit_nm,
                ..Actuator::default()
            }),
            RetrofitCase::TorqueLimitUnreported => Some(Actuator {
                torque_limit_nm: limit_nm,
                report_saturation: false,
                ..Actuator::default()
            }),
            RetrofitCase::All => Some(Actuator {
                torque_limit_nm: limit_nm,
                encoder_counts: encoder,
                delay_periods: self.delay_periods,
                ..Actuator::default()
            }),
        };
        let drive = Drive {
            ticks: if case == RetrofitCase::Drive4x { 4 } else { 1 },
            ..Drive::default()
        };
        let with = |controller| RunSpec {
            controller,
            actuator,
            drive: Some(drive),
            ..base.clone()
        };
        Ok([
            with(ControllerSpec::None {}),
            with(ControllerKind::Slit2fnn.default_spec()),
        ])
    }

    /// Runs every scenario in every case; `None` when cancelled.
    pub fn run(&self, cancel: &Cancel) -> Result<Option<Vec<RetrofitRow>>, Error> {
        self.validate()?;
        let one = |spec: RunSpec| -> Result<Option<Report>, Error> {
            Ok(match run(spec, &Outputs::default(), cancel)? {
                Outcome::Completed { report, .. } => Some(*report),
                Outcome::Interrupted { .. } => None,
            })
        };
        let mut rows = Vec::new();
        for scenario in RETROFIT_SCENARIOS {
            let mut limit = None;
            for case in RetrofitCase::ALL {
                let [alone, with] = self.specs(scenario, case, limit)?;
                let (Some(a), Some(w)) = (one(alone)?, one(with)?) else {
                    return Ok(None);
                };
                if case == RetrofitCase::Ideal {
                    // The limit of the later cases, from the drive alone.
                    let peak = a.actuator.unwrap_or_default().peak_command_nm;
                    limit = Some(self.limit_fraction * peak.iter().copied().fold(0.0, f64::max));
                }
                let stats = w.actuator.unwrap_or_default();
                rows.push(RetrofitRow {
                    scenario: scenario.to_string(),
                    case,
                    torque_limit_nm: match case {
                        RetrofitCase::TorqueLimit
                        | RetrofitCase::TorqueLimitUnreported
                        | RetrofitCase::All => limit,
                        _ => None,
                    },
                    drive_rmse_rad: a.window.rmse.joint_rad,
                    retrofit_rmse_rad: w.window.rmse.joint_rad,
                    improvement: 1.0
                        - mean(w.window.rmse.joint_rad) / mean(a.window.rmse.joint_rad),
                    takeover_s: w.takeover_time_s,
                    limited_periods: stats.limited_periods.iter().copied().max().unwrap_or(0),
                    first_limited_s: stats
                        .first_limited_s
                        .iter()
                        .flatten()
                        .copied()
                        .reduce(f64::min),
                    saturation_frozen: w.guard_counts.map_or(0, |g| g.saturation_frozen),
                });
            }
        }
        Ok(Some(rows))
    }
}

/// The study as a Markdown table: per scenario and case, the mean joint
/// RMSE of the drive alone and with SLIT2FNN, the improvement, the share
/// of the ideal case's improvement that survives, the takeover, and what
/// the actuator limited.
pub fn retrofit_markdown(rows: &[RetrofitRow]) -> String {
    let mut s = String::from(
        "| scenario | case | drive alone, mean joint RMSE (mrad) | drive + SLIT2FNN (mrad) | improvement | share of ideal's | takeover (s) | torque limit (N·m) | limited periods (first at, s) | learning frozen (steps) |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let ideal = rows
            .iter()
            .find(|x| x.scenario == r.scenario && x.case == RetrofitCase::Ideal)
            .map_or(f64::NAN, |x| x.improvement);
        let opt = |v: Option<f64>, p: usize| v.map_or("–".to_string(), |v| format!("{v:.p$}"));
        s.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {:.0} % | {:.0} % | {} | {} | {} | {} |\n",
            r.scenario,
            r.case.name(),
            1e3 * mean(r.drive_rmse_rad),
            1e3 * mean(r.retrofit_rmse_rad),
            100.0 * r.improvement,
            100.0 * r.improvement / ideal,
            opt(r.takeover_s, 2),
            opt(r.torque_limit_nm, 2),
            match r.first_limited_s {
                Some(t) => format!("{} ({t:.2})", r.limited_periods),
                None => "0".to_string(),
            },
            r.saturation_frozen,
        ));
    }
    s
}
