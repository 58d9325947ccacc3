//! The retrofit study: the paper's scenarios with an existing drive (PD,
//! or PID with and without its own anti-windup), alone and with SLIT2FNN
//! added beside it, on the ideal actuator and on real ones (an encoder, a
//! computation delay, a slew limit, torque limits that bind, a faster
//! drive loop). `delta-cli retrofit` prints it (and with `--out` writes
//! every run's MCAP log and the table); `docs/RETROFIT.md` shows it.

use crate::outputs::{Outcome, Outputs, run};
use delta_dyn::Error;
use delta_dyn::control::{ControllerKind, ControllerSpec, PdGains, PidGains};
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Actuator, Cancel, Drive, Preset, Report, RunSpec};
use delta_files::AtomicFile;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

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

/// The existing drive of the study's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RetrofitDrive {
    /// PD with the paper's gains (K_P 80, K_D 5).
    Pd,
    /// PID with the default gains ([`PidGains::default`]: K_I 400, the
    /// integral bounded at 20 N·m), nothing more against windup.
    Pid,
    /// The same PID with conditional integration
    /// ([`PidGains::conditional_integration`]): its own anti-windup.
    PidAntiWindup,
    /// That PID, the network learning from its proportional and
    /// derivative parts alone ([`Drive::learn_from_pd`]).
    PidAntiWindupLearnPd,
}

impl RetrofitDrive {
    /// Every drive, in the order the table lists them.
    pub const ALL: [RetrofitDrive; 4] = [
        RetrofitDrive::Pd,
        RetrofitDrive::Pid,
        RetrofitDrive::PidAntiWindup,
        RetrofitDrive::PidAntiWindupLearnPd,
    ];

    /// The name in tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            RetrofitDrive::Pd => "pd",
            RetrofitDrive::Pid => "pid",
            RetrofitDrive::PidAntiWindup => "pid-aw",
            RetrofitDrive::PidAntiWindupLearnPd => "pid-aw-pd",
        }
    }

    /// The drive's controller.
    pub fn controller(self) -> ControllerSpec {
        match self {
            RetrofitDrive::Pd => ControllerSpec::Pd(PdGains::default()),
            RetrofitDrive::Pid => ControllerSpec::Pid(PidGains::default()),
            RetrofitDrive::PidAntiWindup | RetrofitDrive::PidAntiWindupLearnPd => {
                ControllerSpec::Pid(PidGains {
                    conditional_integration: true,
                    ..PidGains::default()
                })
            }
        }
    }

    /// Whether the network learns from the drive's P and D parts alone.
    pub fn learn_from_pd(self) -> bool {
        self == RetrofitDrive::PidAntiWindupLearnPd
    }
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
    /// A slew limit on the torque.
    Slew,
    /// A torque limit below the drive's peak (it binds).
    TorqueLimit,
    /// A lower torque limit, held for long stretches (where a drive's
    /// integrator winds up).
    LongSaturation,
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
    pub const ALL: [RetrofitCase; 9] = [
        RetrofitCase::Ideal,
        RetrofitCase::Encoder,
        RetrofitCase::Delay,
        RetrofitCase::Slew,
        RetrofitCase::TorqueLimit,
        RetrofitCase::TorqueLimitUnreported,
        RetrofitCase::LongSaturation,
        RetrofitCase::All,
        RetrofitCase::Drive4x,
    ];

    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            RetrofitCase::Ideal => "ideal",
            RetrofitCase::Encoder => "encoder",
            RetrofitCase::Delay => "delay",
            RetrofitCase::Slew => "slew",
            RetrofitCase::TorqueLimit => "torque-limit",
            RetrofitCase::LongSaturation => "long-saturation",
            RetrofitCase::TorqueLimitUnreported => "torque-limit, unreported",
            RetrofitCase::All => "all",
            RetrofitCase::Drive4x => "drive-4x",
        }
    }

    /// The name in file names.
    pub fn slug(self) -> &'static str {
        match self {
            RetrofitCase::TorqueLimitUnreported => "torque-limit-unreported",
            other => other.name(),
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
    /// The `long-saturation` case's limit, the same way. Default 0.75:
    /// after sim 3's payload step it holds joint 1 at the limit most of
    /// the time, and joints 2 and 3 for hundreds of periods.
    pub long_limit_fraction: f64,
    /// The `slew` case's slew limit, N·m/s. Default 2000
    /// (`docs/RETROFIT.md`'s realistic drive).
    pub slew_nm_per_s: f64,
    /// The logs' rate with an output folder, Hz; `None` (the default):
    /// every control step. Range: [0.125, 1000] (one message per shortest
    /// run to every step).
    pub log_rate_hz: Option<f64>,
}

impl Default for RetrofitStudy {
    fn default() -> Self {
        Self {
            encoder_counts: 1 << 14,
            delay_periods: 1,
            limit_fraction: 0.85,
            long_limit_fraction: 0.75,
            slew_nm_per_s: 2000.0,
            log_rate_hz: None,
        }
    }
}

/// One scenario and case: the drive alone and the drive with SLIT2FNN.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RetrofitRow {
    /// The scenario (one of [`RETROFIT_SCENARIOS`]).
    pub scenario: String,
    /// The drive.
    pub drive: RetrofitDrive,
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
    /// Checks the settings (the encoder, delay and slew as an
    /// [`Actuator`] does).
    pub fn validate(&self) -> Result<(), Error> {
        Actuator {
            encoder_counts: Some(self.encoder_counts),
            delay_periods: self.delay_periods,
            slew_nm_per_s: Some(self.slew_nm_per_s),
            ..Actuator::default()
        }
        .validate()?;
        for (field, f) in [
            ("limit_fraction", self.limit_fraction),
            ("long_limit_fraction", self.long_limit_fraction),
        ] {
            if !(f.is_finite() && f > 0.0 && f <= 1.0) {
                return Err(Error::InvalidParam {
                    field,
                    value: f,
                    allowed: "(0, 1]",
                });
            }
        }
        match self.log_rate_hz {
            Some(r) if !(r.is_finite() && (0.125..=1000.0).contains(&r)) => {
                Err(Error::InvalidParam {
                    field: "log_rate_hz",
                    value: r,
                    allowed: "[0.125, 1000] Hz: from one message per run to every control step",
                })
            }
            _ => Ok(()),
        }
    }

    /// The two descriptions of `scenario` with `drive` in `case` (drive
    /// alone, drive with SLIT2FNN); `peak_nm` is the largest torque the PD
    /// drive alone asks on the ideal actuator, which sets the torque limits.
    pub fn specs(
        &self,
        scenario: &str,
        drive: RetrofitDrive,
        case: RetrofitCase,
        peak_nm: Option<f64>,
    ) -> Result<[RunSpec; 2], Error> {
        let limit_nm = self.limit_of(case, peak_nm);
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
            RetrofitCase::Slew => Some(Actuator {
                slew_nm_per_s: Some(self.slew_nm_per_s),
                ..Actuator::default()
            }),
            RetrofitCase::TorqueLimit | RetrofitCase::LongSaturation => Some(Actuator {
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
            controller: drive.controller(),
            ticks: if case == RetrofitCase::Drive4x { 4 } else { 1 },
            learn_from_pd: drive.learn_from_pd(),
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

    /// The torque limit of `case`, from the PD drive's ideal peak.
    fn limit_of(&self, case: RetrofitCase, peak_nm: Option<f64>) -> Option<f64> {
        match case {
            RetrofitCase::TorqueLimit | RetrofitCase::TorqueLimitUnreported | RetrofitCase::All => {
                peak_nm.map(|p| self.limit_fraction * p)
            }
            RetrofitCase::LongSaturation => peak_nm.map(|p| self.long_limit_fraction * p),
            _ => None,
        }
    }

    /// The runs' logs in `out`: `{scenario}-{drive}-{case}-{alone|slit2fnn}.mcap`.
    fn outputs(
        &self,
        out: Option<&Path>,
        scenario: &str,
        drive: RetrofitDrive,
        case: RetrofitCase,
        source: &str,
    ) -> [Outputs; 2] {
        ["alone", "slit2fnn"].map(|who| Outputs {
            log_rate_hz: self.log_rate_hz,
            mcap: out.map(|d| {
                d.join(format!(
                    "{scenario}-{}-{}-{who}.mcap",
                    drive.name(),
                    case.slug()
                ))
            }),
            log_compression: delta_log::LogCompression::Zstd,
            source: source.to_string(),
            ..Outputs::default()
        })
    }

    /// Makes the folder `out` and checks every output in it before the
    /// first run: the logs and the table's two files.
    pub fn check_outputs(&self, out: &Path) -> Result<(), Error> {
        delta_files::create_output_folder(out)?;
        for scenario in RETROFIT_SCENARIOS {
            for drive in RetrofitDrive::ALL {
                for case in RetrofitCase::ALL {
                    for o in self.outputs(Some(out), scenario, drive, case, "") {
                        o.check()?;
                    }
                }
            }
        }
        for f in TABLE_FILES {
            delta_files::check_file_output(&out.join(f))?;
        }
        Ok(())
    }

    /// Runs every scenario with every drive in every case; `None` when
    /// cancelled. With `out`, every run's MCAP log (zstd) goes into that
    /// folder (made if missing) and, once all have run, the table
    /// (`retrofit.md`, `retrofit.json`); `source` names the program in
    /// the logs' metadata.
    pub fn run(
        &self,
        out: Option<&Path>,
        source: &str,
        cancel: &Cancel,
    ) -> Result<Option<Vec<RetrofitRow>>, Error> {
        self.validate()?;
        if let Some(d) = out {
            self.check_outputs(d)?;
        }
        let one = |spec: RunSpec, outputs: &Outputs| -> Result<Option<Report>, Error> {
            Ok(match run(spec, outputs, cancel)? {
                Outcome::Completed { report, .. } => Some(*report),
                Outcome::Interrupted { .. } => None,
            })
        };
        let mut rows = Vec::new();
        for scenario in RETROFIT_SCENARIOS {
            let mut peak = None;
            for drive in RetrofitDrive::ALL {
                for case in RetrofitCase::ALL {
                    let [alone, with] = self.specs(scenario, drive, case, peak)?;
                    let [oa, ow] = self.outputs(out, scenario, drive, case, source);
                    let (Some(a), Some(w)) = (one(alone, &oa)?, one(with, &ow)?) else {
                        return Ok(None);
                    };
                    if (drive, case) == (RetrofitDrive::Pd, RetrofitCase::Ideal) {
                        // The limits of the later cases, from the PD drive
                        // alone: the same actuator for every drive.
                        let p = a.actuator.unwrap_or_default().peak_command_nm;
                        peak = Some(p.iter().copied().fold(0.0, f64::max));
                    }
                    rows.push(self.row(scenario, drive, case, peak, &a, &w));
                }
            }
        }
        if let Some(d) = out {
            write_table(d, &rows)?;
        }
        Ok(Some(rows))
    }

    /// The row of one scenario, drive and case from its two reports.
    fn row(
        &self,
        scenario: &str,
        drive: RetrofitDrive,
        case: RetrofitCase,
        peak: Option<f64>,
        a: &Report,
        w: &Report,
    ) -> RetrofitRow {
        let stats = w.actuator.unwrap_or_default();
        RetrofitRow {
            scenario: scenario.to_string(),
            drive,
            case,
            torque_limit_nm: self.limit_of(case, peak),
            drive_rmse_rad: a.window.rmse.joint_rad,
            retrofit_rmse_rad: w.window.rmse.joint_rad,
            improvement: 1.0 - mean(w.window.rmse.joint_rad) / mean(a.window.rmse.joint_rad),
            takeover_s: w.takeover_time_s,
            limited_periods: stats.limited_periods.iter().copied().max().unwrap_or(0),
            first_limited_s: stats
                .first_limited_s
                .iter()
                .flatten()
                .copied()
                .reduce(f64::min),
            saturation_frozen: w.guard_counts.map_or(0, |g| g.saturation_frozen),
        }
    }
}

/// The table's files in an `--out` folder.
pub const TABLE_FILES: [&str; 2] = ["retrofit.md", "retrofit.json"];

/// Writes the table into `out`, each file whole or not at all.
fn write_table(out: &Path, rows: &[RetrofitRow]) -> Result<(), Error> {
    let json = serde_json::to_vec_pretty(rows).map_err(|e| Error::Sink(e.to_string()))?;
    for (name, bytes) in [
        (TABLE_FILES[0], retrofit_markdown(rows).into_bytes()),
        (TABLE_FILES[1], json),
    ] {
        let path: PathBuf = out.join(name);
        let io = |source| Error::Io {
            path: path.display().to_string(),
            source,
        };
        let mut f = AtomicFile::create(&path)?;
        f.handle()?.write_all(&bytes).map_err(io)?;
        f.commit()?;
    }
    Ok(())
}

/// The study as a Markdown table: per scenario, drive and case, the mean
/// joint RMSE of the drive alone and with SLIT2FNN, the improvement, the
/// share of the same drive's ideal case's improvement that survives (where
/// that improvement is 10 % or more), the takeover, and what the actuator
/// limited.
pub fn retrofit_markdown(rows: &[RetrofitRow]) -> String {
    let mut s = String::from(
        "| scenario | drive | case | drive alone, mean joint RMSE (mrad) | drive + SLIT2FNN (mrad) | improvement | share of ideal's | takeover (s) | torque limit (N·m) | limited periods (first at, s) | learning frozen (steps) |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let ideal = rows
            .iter()
            .find(|x| {
                x.scenario == r.scenario && x.drive == r.drive && x.case == RetrofitCase::Ideal
            })
            .map_or(f64::NAN, |x| x.improvement);
        // A share of an improvement under 10 % says nothing.
        let share = if ideal >= 0.1 {
            format!("{:.0} %", 100.0 * r.improvement / ideal)
        } else {
            "–".to_string()
        };
        let opt = |v: Option<f64>, p: usize| v.map_or("–".to_string(), |v| format!("{v:.p$}"));
        s.push_str(&format!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.0} % | {} | {} | {} | {} | {} |\n",
            r.scenario,
            r.drive.name(),
            r.case.name(),
            1e3 * mean(r.drive_rmse_rad),
            1e3 * mean(r.retrofit_rmse_rad),
            100.0 * r.improvement,
            share,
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
