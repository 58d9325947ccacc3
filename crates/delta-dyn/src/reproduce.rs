//! The paper's experiments (sims 1–3, `NOTES.md` §7) with PD and SLIT2FNN,
//! beside the paper's Tables 1 and 2.

use crate::error::Error;
use crate::metrics::{Metrics, metrics_of};
use crate::setup::{ControllerKind, Report, RunSettings};
use crate::sink::{Recorder, Sample, Sink};
use serde::{Deserialize, Serialize};

/// One row of a table: RMSE per joint (rad) and per axis (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rmse {
    /// Per joint, rad.
    pub rmse_joint_rad: [f64; 3],
    /// Per axis x, y, z, m.
    pub rmse_position_m: [f64; 3],
}

/// The paper's Table 1 (sim 1) PD row.
pub const PAPER_SIM1_PD: Rmse = Rmse {
    rmse_joint_rad: [0.0388, 0.0280, 0.0338],
    rmse_position_m: [9.9132e-4, 5.6100e-4, 9.5713e-3],
};
/// The paper's Table 1 SLIT2FNN row.
pub const PAPER_SIM1_SLIT2FNN: Rmse = Rmse {
    rmse_joint_rad: [0.0077, 0.0064, 0.0086],
    rmse_position_m: [4.2494e-4, 3.8542e-4, 2.1068e-3],
};
/// The paper's Table 2 (sim 3) PD row.
pub const PAPER_SIM3_PD: Rmse = Rmse {
    rmse_joint_rad: [0.0390, 0.0280, 0.0339],
    rmse_position_m: [1.1715e-3, 6.7610e-4, 9.5980e-3],
};
/// The paper's Table 2 SLIT2FNN row.
pub const PAPER_SIM3_SLIT2FNN: Rmse = Rmse {
    rmse_joint_rad: [0.0084, 0.0068, 0.0088],
    rmse_position_m: [6.4289e-4, 4.6359e-4, 2.2643e-3],
};
/// The paper's takeover time ("about 1.7 s"), s.
pub const PAPER_TAKEOVER_S: f64 = 1.7;

/// One controller on one sim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// `pd` or `slit2fnn` (`pd+slit2fnn` for sim 2).
    pub controller: String,
    /// Our RMSE over the table's window.
    pub ours: Rmse,
    /// The paper's, where it gives one.
    pub paper: Option<Rmse>,
    /// Takeover, s after the network joined (None for PD).
    pub takeover_time_s: Option<f64>,
    /// The full report of the run.
    pub report: Report,
}

/// One sim: PD and SLIT2FNN, and the improvements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimTable {
    /// `sim1`, `sim2`, `sim3`.
    pub sim: String,
    /// What the rows measure.
    pub window: String,
    /// PD (sim 2: its first 8 s).
    pub pd: Entry,
    /// SLIT2FNN (sim 2: the 8 s after it joins).
    pub slit2fnn: Entry,
    /// Our improvement per joint and axis, % (positive = SLIT2FNN better).
    pub improvement_pct: [f64; 6],
    /// The paper's, where it gives one.
    pub paper_improvement_pct: Option<[f64; 6]>,
}

fn rmse_of(m: &Metrics) -> Rmse {
    Rmse {
        rmse_joint_rad: m.rmse_joint_rad,
        rmse_position_m: m.rmse_position_m,
    }
}

fn improvement(pd: &Rmse, s: &Rmse) -> [f64; 6] {
    let a = [pd.rmse_joint_rad, pd.rmse_position_m].concat();
    let b = [s.rmse_joint_rad, s.rmse_position_m].concat();
    core::array::from_fn(|k| 100.0 * (1.0 - b[k] / a[k]))
}

/// A sink that keeps every sample and forwards it to another.
struct Keep<'a> {
    rec: Recorder,
    next: &'a mut dyn Sink,
}

impl Sink for Keep<'_> {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        self.rec.record(s)?;
        self.next.record(s)
    }

    fn finish(&mut self) -> Result<(), Error> {
        self.next.finish()
    }
}

/// Runs sims 1, 2, 3 with PD and SLIT2FNN on `robot` (the defaults
/// otherwise). `sink(sim, controller)` gives where each run's samples go
/// (e.g. an MCAP log); it is [`Sink::finish`]ed when its run succeeds and
/// dropped unfinished when it fails. `samples` receives the samples
/// afterwards (e.g. for plots).
pub fn reproduce(
    robot: &crate::params::DeltaParams,
    mut sink: impl FnMut(&str, &str) -> Result<Box<dyn Sink>, Error>,
    mut samples: impl FnMut(&str, &str, &[Sample]) -> Result<(), Error>,
) -> Result<Vec<SimTable>, Error> {
    let mut tables = Vec::new();
    for sim in ["sim1", "sim2", "sim3"] {
        let mut run = |kind: ControllerKind| -> Result<(Report, Vec<Sample>), Error> {
            let s = RunSettings {
                robot: robot.clone(),
                ..RunSettings::preset(sim, kind)?
            };
            let name = if sim == "sim2" {
                "pd+slit2fnn"
            } else {
                kind.name()
            };
            let mut out = sink(sim, name)?;
            let mut keep = Keep {
                rec: Recorder::new(),
                next: out.as_mut(),
            };
            let r = s.run(&mut keep)?;
            keep.finish()?;
            samples(sim, name, &keep.rec.samples)?;
            Ok((r, keep.rec.samples))
        };
        let table = if sim == "sim2" {
            // One run: PD for 8 s, then SLIT2FNN joins.
            let (r, smp) = run(ControllerKind::Slit2fnn)?;
            let (first, second) = (metrics_of(&smp, 0.0, 8.0), metrics_of(&smp, 8.0, 16.0));
            let take = r.takeover_time_s.map(|t| t - 8.0);
            let (pd, sl) = (rmse_of(&first), rmse_of(&second));
            SimTable {
                sim: sim.into(),
                window: "PD alone over 0-8 s; PD + IT2FNN over 8-16 s (the network joins at 8 s)"
                    .into(),
                pd: Entry {
                    controller: "pd (0-8 s)".into(),
                    ours: pd,
                    paper: None,
                    takeover_time_s: None,
                    report: r.clone(),
                },
                slit2fnn: Entry {
                    controller: "slit2fnn (8-16 s)".into(),
                    ours: sl,
                    paper: None,
                    takeover_time_s: take,
                    report: r,
                },
                improvement_pct: improvement(&pd, &sl),
                paper_improvement_pct: None,
            }
        } else {
            let (p, _) = run(ControllerKind::Pd)?;
            let (s, _) = run(ControllerKind::Slit2fnn)?;
            let (ppd, psl) = if sim == "sim1" {
                (PAPER_SIM1_PD, PAPER_SIM1_SLIT2FNN)
            } else {
                (PAPER_SIM3_PD, PAPER_SIM3_SLIT2FNN)
            };
            let (pd, sl) = (
                Rmse {
                    rmse_joint_rad: p.rmse_joint_rad,
                    rmse_position_m: p.rmse_position_m,
                },
                Rmse {
                    rmse_joint_rad: s.rmse_joint_rad,
                    rmse_position_m: s.rmse_position_m,
                },
            );
            SimTable {
                sim: sim.into(),
                window: "whole run, 0-8 s".into(),
                pd: Entry {
                    controller: "pd".into(),
                    ours: pd,
                    paper: Some(ppd),
                    takeover_time_s: None,
                    report: p,
                },
                slit2fnn: Entry {
                    controller: "slit2fnn".into(),
                    ours: sl,
                    paper: Some(psl),
                    takeover_time_s: s.takeover_time_s,
                    report: s,
                },
                improvement_pct: improvement(&pd, &sl),
                paper_improvement_pct: Some(improvement(&ppd, &psl)),
            }
        };
        tables.push(table);
    }
    Ok(tables)
}
