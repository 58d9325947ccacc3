//! Workloads for instruction counts and same-run timing ratios
//! (`scripts/perf`, `docs/PERFORMANCE.md`): `perf_probe WORKLOAD N` runs the
//! workload N times and prints the wall time per iteration. Under
//! `valgrind --tool=callgrind`, the instructions of N iterations minus
//! those of 0 iterations, over N, are the instructions per iteration, the
//! same on any machine whatever it is doing.
//!
//! Workloads: `step-f64` / `step-f32` / `step-f64-3x3` / `step-f32-3x3` (one `Slit2fnn::step`
//! on a recorded closed loop), `joints-f64` / `joints-f64-apart` (three
//! joints' steps, `it2fnn::Joints` in lockstep or the three `Slit2fnn::step`
//! in turn, on the same recording at three offsets), `joints7-f64` /
//! `joints7-f64-apart` (the same for seven joints, chunks of 4 and 3), `forward-f64` (its forward pass alone), `fd` (forward dynamics along sim 1), `rk4`
//! (one RK4 control step), `sim1` / `sim1-pd` / `sim3-run` (a validated
//! run, no outputs), `validate-sim1` / `validate-sim3` (the validation
//! alone), `run-sim1-learning` (sim 1 reading its learning state every
//! step), `sim1-pd-rec` (sim 1 with PD keeping every sample),
//! `sim3` / `sim3-log` / `sim3-log-new` (sim 3 without and with a full-rate
//! MCAP log, written over the last run's or to a new file).
use delta_dyn::Vector3;
use delta_dyn::control::ControllerKind;
use delta_dyn::model::{Delta, DeltaParams, Integrator, State};
use delta_dyn::sim::{Cancel, NullSink, Preset, Recorder, RunSpec, Sample, Sink};
use delta_run::outputs::Outputs;
use it2fnn::Real;
use std::hint::black_box;
use std::time::Instant;

// The learning step's workloads, as the criterion bench runs them.
#[path = "../../../it2fnn/benches/workload/mod.rs"]
mod workload;
use workload::{ManyJoints, OneNetwork};

/// `n` learning steps of one network on the recorded inputs or, with
/// `forward_only`, `n` forward passes of the initial network (what a step
/// costs without its learning).
fn steps<F: Real, const I: usize, const J: usize>(n: usize, forward_only: bool) {
    let mut w = OneNetwork::<F, I, J>::new();
    let t0 = Instant::now();
    for _ in 0..n {
        if forward_only {
            w.forward();
        } else {
            w.step();
        }
    }
    report(t0, n);
}

/// `n` steps of `N` joints on the recorded inputs, in lockstep
/// (`Joints::step`) or, `apart`, each joint's own `step` in turn.
fn joint_steps<const N: usize>(n: usize, apart: bool) {
    let mut w = ManyJoints::<f64, 2, 2, N>::new(apart);
    let t0 = Instant::now();
    for _ in 0..n {
        w.step();
    }
    report(t0, n);
}

/// States along sim 1's reference with the PD torque at each.
fn states(robot: &Delta) -> Vec<(State, Vector3<f64>)> {
    let run = RunSpec::preset(Preset::Sim1).validate().expect("sim1");
    let traj = run.trajectory();
    (0..1000)
        .map(|k| {
            let t = k as f64 * 8e-3;
            let p = traj.pose(t);
            let q = robot.inverse_kinematics(&p.x).expect("on the path");
            let j = robot.jacobian(&q).expect("regular");
            let qd = j.try_inverse().expect("regular") * p.xd;
            (
                State { q, qd },
                Vector3::new(3.0, -2.0, 1.0) * (k % 7) as f64,
            )
        })
        .collect()
}

fn report(t0: Instant, n: usize) {
    let s = t0.elapsed().as_secs_f64();
    println!(
        "{:.3} ns/iter",
        if n > 0 { s / n as f64 * 1e9 } else { 0.0 }
    );
}

// Long on purpose: one arm a workload the docs measure.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(work), Some(n)) = (
        args.get(1),
        args.get(2).and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: perf_probe WORKLOAD N");
        std::process::exit(2);
    };
    let robot = Delta::new(DeltaParams::default()).expect("default robot");
    let cancel = Cancel::new();
    let sim = |p: Preset, pd: bool| {
        let mut s = RunSpec::preset(p);
        if pd {
            s.controller = ControllerKind::Pd.default_spec();
        }
        s.validate().expect("preset")
    };
    match work.as_str() {
        "step-f64" => steps::<f64, 2, 2>(n, false),
        "step-f32" => steps::<f32, 2, 2>(n, false),
        "step-f64-3x3" => steps::<f64, 3, 3>(n, false),
        "step-f32-3x3" => steps::<f32, 3, 3>(n, false),
        "forward-f64" => steps::<f64, 2, 2>(n, true),
        "joints-f64" => joint_steps::<3>(n, false),
        "joints-f64-apart" => joint_steps::<3>(n, true),
        "joints7-f64" => joint_steps::<7>(n, false),
        "joints7-f64-apart" => joint_steps::<7>(n, true),
        "fd" | "rk4" => {
            let st = states(&robot);
            let t0 = Instant::now();
            for k in 0..n {
                let (s, tau) = &st[k % st.len()];
                if work == "fd" {
                    black_box(robot.forward_dynamics(&s.q, &s.qd, tau, 0.0).ok());
                } else {
                    black_box(Integrator::Rk4.step(&robot, s, tau, 0.0, 1e-3).ok());
                }
            }
            report(t0, n);
        }
        // The validation alone of sim 1 or sim 3 (its workspace walk
        // included), and the run of a validated description alone (no
        // samples kept, `sim1` and `sim3-run` below): the two halves of a
        // run's cost. One untimed iteration first, as `bench_user_path.py`
        // warms the other sides.
        "validate-sim1" | "validate-sim3" => {
            let p = if work == "validate-sim1" {
                Preset::Sim1
            } else {
                Preset::Sim3
            };
            black_box(RunSpec::preset(p).validate().expect("preset"));
            let t0 = Instant::now();
            for _ in 0..n {
                black_box(RunSpec::preset(p).validate().expect("preset"));
            }
            report(t0, n);
        }
        // Sim 1 with a sink that reads the learning state and keeps
        // nothing: what computing the learning telemetry costs a run.
        "run-sim1-learning" => {
            struct Reads;
            impl Sink for Reads {
                fn record(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
                    black_box(s.learning);
                    Ok(())
                }
            }
            let run = sim(Preset::Sim1, false);
            let t0 = Instant::now();
            for _ in 0..n {
                black_box(run.run(&mut Reads, &cancel).expect("runs"));
            }
            report(t0, n);
        }
        // A validated description's run alone, no samples kept; one
        // untimed run first.
        "sim1" | "sim1-pd" | "sim3-run" => {
            let run = match work.as_str() {
                "sim3-run" => sim(Preset::Sim3, false),
                w => sim(Preset::Sim1, w == "sim1-pd"),
            };
            black_box(run.run(&mut NullSink, &cancel).expect("runs"));
            let t0 = Instant::now();
            for _ in 0..n {
                black_box(run.run(&mut NullSink, &cancel).expect("runs"));
            }
            report(t0, n);
        }
        // Sim 1 with PD keeping every sample, as Python's `sim1` does.
        "sim1-pd-rec" => {
            let run = sim(Preset::Sim1, true);
            let t0 = Instant::now();
            for _ in 0..n {
                let mut rec = Recorder::new();
                black_box(run.run(&mut rec, &cancel).expect("runs"));
                black_box(rec.samples.len());
            }
            report(t0, n);
        }
        // Both through the run path of `delta-cli run` (validation
        // included), the same but for the log.
        // `sim3-log` writes every run's log over the last one (as running
        // `delta-cli run --out` again does), `sim3-log-new` each to a
        // file of its own (as a sweep logging every run does): replacing a
        // file costs more, as the file system allocates the new log's
        // blocks and frees the replaced one's inside the rename
        // (docs/PERFORMANCE.md).
        "sim3" | "sim3-log" | "sim3-log-new" => {
            let dir = std::env::temp_dir().join(format!("perf-probe-{}", std::process::id()));
            std::fs::create_dir_all(&dir).expect("temp folder");
            let mut outputs = Outputs::default();
            let t0 = Instant::now();
            for k in 0..n {
                outputs.mcap = match work.as_str() {
                    "sim3-log" => Some(dir.join("sim3.mcap")),
                    "sim3-log-new" => Some(dir.join(format!("sim3-{k}.mcap"))),
                    _ => None,
                };
                let spec = RunSpec::preset(Preset::Sim3);
                black_box(delta_run::outputs::run(spec, &outputs, &cancel).expect("runs"));
            }
            report(t0, n);
            let _ = std::fs::remove_dir_all(&dir);
        }
        other => {
            eprintln!("unknown workload `{other}`");
            std::process::exit(2);
        }
    }
}
