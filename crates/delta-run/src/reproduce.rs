//! The paper's experiments (sims 1–3, `docs/MODEL.md` §9) with PD and
//! SLIT2FNN, beside the paper's Tables 1 and 2.

use crate::outputs::{Job, Outcome, Outputs};
use crate::paper::{PAPER_SIM1_PD, PAPER_SIM1_SLIT2FNN, PAPER_SIM3_PD, PAPER_SIM3_SLIT2FNN};
use delta_dyn::Error;
use delta_dyn::control::ControllerKind;
use delta_dyn::model::DeltaParams;
use delta_dyn::sim::{
    Cancel, Preset, Recorder, Report, Rmse, RunSpec, WorkspaceChecks, metrics_of,
};
use delta_files::create_output_folder;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One controller on one sim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// `pd` or `slit2fnn` (with the window for sim 2).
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

/// `100 (1 − s / pd)` per joint and axis.
pub fn improvement(pd: &Rmse, s: &Rmse) -> [f64; 6] {
    let a = [pd.joint_rad, pd.position_m].concat();
    let b = [s.joint_rad, s.position_m].concat();
    core::array::from_fn(|k| 100.0 * (1.0 - b[k] / a[k]))
}

/// The name of one reproduction run's outputs: `sim1-pd`,
/// `sim2-pd+slit2fnn`, …
pub fn run_label(sim: Preset, controller: &str) -> String {
    format!("{}-{controller}", sim.name())
}

/// The runs [`reproduce`] makes, in its order: sim 2 once, PD until its
/// switch and SLIT2FNN after it.
pub const RUNS: [(Preset, ControllerKind); 5] = [
    (Preset::Sim1, ControllerKind::Pd),
    (Preset::Sim1, ControllerKind::Slit2fnn),
    (Preset::Sim2, ControllerKind::Slit2fnn),
    (Preset::Sim3, ControllerKind::Pd),
    (Preset::Sim3, ControllerKind::Slit2fnn),
];

/// The label of a run of [`RUNS`], which names its log and figures
/// (`sim2-pd+slit2fnn` for a run that switches from PD).
pub fn label_of(sim: Preset, kind: ControllerKind) -> String {
    if RunSpec::preset(sim).switch_at_s.is_some() {
        run_label(sim, &format!("pd+{}", kind.name()))
    } else {
        run_label(sim, kind.name())
    }
}

/// The outputs of a run of [`RUNS`] into `out`.
fn outputs_of(
    sim: Preset,
    kind: ControllerKind,
    out: Option<&Path>,
    inputs: &[(String, PathBuf)],
    source: &str,
) -> Outputs {
    let label = label_of(sim, kind);
    Outputs {
        mcap: out.map(|d| d.join(format!("{label}.mcap"))),
        plots: out.map(|d| d.join(&label)),
        source: source.to_string(),
        inputs: inputs.to_vec(),
        ..Outputs::default()
    }
}

/// Makes the folder `out` and checks every run's outputs in it
/// ([`Outputs::check`]) before the first run: a file where a later run's
/// folder goes is bad input, not a failure after four runs. [`reproduce`]
/// calls it; a front end that tells bad input from a failed run calls it
/// first.
pub fn check_outputs(out: &Path, inputs: &[(String, PathBuf)]) -> Result<(), Error> {
    create_output_folder(out)?;
    RUNS.iter()
        .try_for_each(|&(sim, kind)| outputs_of(sim, kind, Some(out), inputs, "").check())
}

/// Runs sims 1, 2, 3 with PD and SLIT2FNN on `robot` (sim 2 once: PD
/// alone, then SLIT2FNN joins), through the one run function, each run's
/// MCAP log (`out/sim1-pd.mcap`, …) and figures (`out/sim1-pd/`) into
/// `out` when given (created if missing). `None` when cancelled: the runs
/// finished before are written, the interrupted one's log is valid and
/// truncated. No output may land on one of `inputs` (the robot's file).
// Long on purpose: the paper's runs and its two tables in the order the
// paper gives them.
pub fn reproduce(
    robot: &DeltaParams,
    out: Option<&Path>,
    inputs: &[(String, PathBuf)],
    source: &str,
    cancel: &Cancel,
) -> Result<Option<Vec<SimTable>>, Error> {
    let outputs_of = |sim, kind| outputs_of(sim, kind, out, inputs, source);
    if let Some(d) = out {
        check_outputs(d, inputs)?;
    }
    // A sim's controllers share its workspace walk.
    let checks = WorkspaceChecks::new();
    let one = |sim: Preset, kind: ControllerKind| -> Result<Option<(Report, Recorder)>, Error> {
        let spec = RunSpec {
            robot: robot.clone(),
            controller: kind.default_spec(),
            ..RunSpec::preset(sim)
        };
        let mut rec = Recorder::new();
        let job = Job::new(checks.validate(spec)?, &outputs_of(sim, kind))?;
        match job.run(cancel, Some(&mut rec))? {
            Outcome::Completed { report, .. } => Ok(Some((*report, rec))),
            Outcome::Interrupted { .. } => Ok(None),
        }
    };
    let mut tables = Vec::new();
    for sim in Preset::ALL {
        let table = if sim == Preset::Sim2 {
            // One run: PD until the switch, then SLIT2FNN joins.
            let Some((r, rec)) = one(sim, ControllerKind::Slit2fnn)? else {
                return Ok(None);
            };
            let switch = RunSpec::preset(sim).switch_at_s.unwrap_or(0.0);
            let first = metrics_of(&rec.samples, 0.0, switch).rmse;
            let second = metrics_of(&rec.samples, switch, r.duration_s).rmse;
            let take = r.takeover_time_s.map(|t| t - switch);
            SimTable {
                sim: sim.name().into(),
                window: format!(
                    "PD alone over 0-{switch} s; PD + IT2FNN over {switch}-{} s (the network joins at {switch} s)",
                    r.duration_s
                ),
                pd: Entry {
                    controller: format!("pd (0-{switch} s)"),
                    ours: first,
                    paper: None,
                    takeover_time_s: None,
                    report: r.clone(),
                },
                slit2fnn: Entry {
                    controller: format!("slit2fnn ({switch}-{} s)", r.duration_s),
                    ours: second,
                    paper: None,
                    takeover_time_s: take,
                    report: r,
                },
                improvement_pct: improvement(&first, &second),
                paper_improvement_pct: None,
            }
        } else {
            let Some((p, _)) = one(sim, ControllerKind::Pd)? else {
                return Ok(None);
            };
            let Some((s, _)) = one(sim, ControllerKind::Slit2fnn)? else {
                return Ok(None);
            };
            let (ppd, psl) = if sim == Preset::Sim1 {
                (PAPER_SIM1_PD, PAPER_SIM1_SLIT2FNN)
            } else {
                (PAPER_SIM3_PD, PAPER_SIM3_SLIT2FNN)
            };
            let (pd, sl) = (p.metrics.rmse, s.metrics.rmse);
            SimTable {
                sim: sim.name().into(),
                window: format!("whole run, 0-{} s", p.duration_s),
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
    Ok(Some(tables))
}
