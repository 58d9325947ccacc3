//! `sweep`: a grid or seeded Monte Carlo of runs in parallel, one row per
//! run written as soon as it finishes; a failed run is a row with its error.

use super::settings;
use crate::Command;
use delta_dyn::{ControllerKind, Error, Gaussian, Noise, RunSettings};
use delta_log::AtomicFile;
use rayon::prelude::*;
use serde::Serialize;
use std::io::{IsTerminal, Write};

/// One sweep dimension: its values (grid) or range (Monte Carlo).
#[derive(Debug, Clone)]
enum Axis {
    Values(Vec<f64>),
    Range(f64, f64),
}

fn axis(name: &'static str, spec: &Option<String>, default: f64) -> Result<Axis, Error> {
    let bad = |value: &str| Error::UnknownName {
        what: name,
        name: value.to_string(),
        allowed: "a comma list of numbers (0,2,5) or a range LO..HI",
    };
    let Some(s) = spec else {
        return Ok(Axis::Values(vec![default]));
    };
    if let Some((lo, hi)) = s.split_once("..") {
        let (lo, hi): (f64, f64) = (
            lo.trim().parse().map_err(|_| bad(s))?,
            hi.trim().parse().map_err(|_| bad(s))?,
        );
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(s));
        }
        return Ok(Axis::Range(lo, hi));
    }
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad(s))?;
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return Err(bad(s));
    }
    Ok(Axis::Values(v))
}

/// The varied values of one run.
#[derive(Debug, Clone, Copy, Serialize)]
struct Point {
    payload_kg: f64,
    friction_scale: f64,
    mass_scale: f64,
    noise_std_rad: f64,
    beta: f64,
    kp: f64,
    kd: f64,
}

/// A row of the output.
#[derive(Debug, Serialize)]
struct Row {
    run: usize,
    controller: &'static str,
    #[serde(flatten)]
    point: Point,
    rmse_joint1_rad: Option<f64>,
    rmse_joint2_rad: Option<f64>,
    rmse_joint3_rad: Option<f64>,
    rmse_x_m: Option<f64>,
    rmse_y_m: Option<f64>,
    rmse_z_m: Option<f64>,
    takeover_time_s: Option<f64>,
    guard_total: Option<u64>,
    error: Option<String>,
}

fn apply(base: &RunSettings, p: &Point, seed: u64) -> RunSettings {
    let mut s = base.clone();
    s.payload_kg = p.payload_kg;
    s.robot = s
        .robot
        .with_friction_scale(p.friction_scale)
        .with_mass_scale(p.mass_scale);
    // Model-based controllers keep the nominal model of the robot.
    s.controllers.computed_torque.mass_scale /= p.mass_scale;
    s.controllers.pd_gravity.mass_scale /= p.mass_scale;
    s.noise = (p.noise_std_rad > 0.0).then_some(Noise {
        q_std_rad: p.noise_std_rad,
        qd_std_rad_s: 10.0 * p.noise_std_rad,
        seed,
    });
    s.controllers.network.it2fnn.beta = p.beta;
    s.controllers.pd.kp = p.kp;
    s.controllers.pd.kd = p.kd;
    s.controllers.network.it2fnn.kp = p.kp;
    s.controllers.network.it2fnn.kd = p.kd;
    s
}

fn row(
    run: usize,
    kind: ControllerKind,
    point: Point,
    res: Result<delta_dyn::Report, Error>,
) -> Row {
    let mut r = Row {
        run,
        controller: kind.name(),
        point,
        rmse_joint1_rad: None,
        rmse_joint2_rad: None,
        rmse_joint3_rad: None,
        rmse_x_m: None,
        rmse_y_m: None,
        rmse_z_m: None,
        takeover_time_s: None,
        guard_total: None,
        error: None,
    };
    match res {
        Ok(rep) => {
            [r.rmse_joint1_rad, r.rmse_joint2_rad, r.rmse_joint3_rad] =
                rep.rmse_joint_rad.map(Some);
            [r.rmse_x_m, r.rmse_y_m, r.rmse_z_m] = rep.rmse_position_m.map(Some);
            r.takeover_time_s = rep.takeover_time_s;
            r.guard_total = rep.guard_counts.map(|g| g.total());
        }
        Err(e) => r.error = Some(e.to_string()),
    }
    r
}

fn csv_line(r: &Row) -> String {
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    let p = &r.point;
    let err = r.error.as_deref().unwrap_or("").replace('"', "'");
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},\"{}\"\n",
        r.run,
        r.controller,
        p.payload_kg,
        p.friction_scale,
        p.mass_scale,
        p.noise_std_rad,
        p.beta,
        p.kp,
        p.kd,
        o(r.rmse_joint1_rad),
        o(r.rmse_joint2_rad),
        o(r.rmse_joint3_rad),
        o(r.rmse_x_m),
        o(r.rmse_y_m),
        o(r.rmse_z_m),
        o(r.takeover_time_s),
        r.guard_total.map_or(String::new(), |g| g.to_string()),
        err
    )
}

const CSV_HEADER: &str = "run,controller,payload_kg,friction_scale,mass_scale,noise_std_rad,beta,kp,kd,rmse_joint1_rad,rmse_joint2_rad,rmse_joint3_rad,rmse_x_m,rmse_y_m,rmse_z_m,takeover_time_s,guard_total,error\n";

/// Runs the sweep; returns the exit code (0 even if some runs failed: their
/// rows say why).
pub fn sweep(cmd: Command) -> Result<i32, Error> {
    let Command::Sweep {
        scenario,
        controllers,
        payloads,
        friction_scale,
        mass_scale,
        noise_std,
        beta,
        kp,
        kd,
        monte_carlo,
        out,
    } = cmd
    else {
        return Ok(2);
    };
    let kinds: Vec<ControllerKind> = controllers
        .split(',')
        .map(|c| c.trim().parse())
        .collect::<Result<_, _>>()?;
    let base = settings(&scenario, kinds[0].name())?;
    let net = base.controllers.network.it2fnn;
    let axes = [
        axis("--payloads", &payloads, base.payload_kg)?,
        axis("--friction-scale", &friction_scale, 1.0)?,
        axis("--mass-scale", &mass_scale, 1.0)?,
        axis(
            "--noise-std",
            &noise_std,
            base.noise.map_or(0.0, |n| n.q_std_rad),
        )?,
        axis("--beta", &beta, net.beta)?,
        axis("--kp", &kp, base.controllers.pd.kp)?,
        axis("--kd", &kd, base.controllers.pd.kd)?,
    ];
    let to_point = |v: [f64; 7]| Point {
        payload_kg: v[0],
        friction_scale: v[1],
        mass_scale: v[2],
        noise_std_rad: v[3],
        beta: v[4],
        kp: v[5],
        kd: v[6],
    };
    let points: Vec<Point> = match monte_carlo {
        Some(n) => {
            let mut g = Gaussian::new(scenario.seed);
            (0..n)
                .map(|_| {
                    to_point(axes.clone().map(|a| match a {
                        Axis::Range(lo, hi) => lo + (hi - lo) * g.uniform(),
                        Axis::Values(v) => {
                            v[((g.uniform() * v.len() as f64) as usize).min(v.len() - 1)]
                        }
                    }))
                })
                .collect()
        }
        None => {
            if let Some(name) = axes
                .iter()
                .zip([
                    "--payloads",
                    "--friction-scale",
                    "--mass-scale",
                    "--noise-std",
                    "--beta",
                    "--kp",
                    "--kd",
                ])
                .find_map(|(a, n)| matches!(a, Axis::Range(..)).then_some(n))
            {
                return Err(Error::InvalidParam {
                    field: name,
                    value: f64::NAN,
                    allowed: "a comma list without --monte-carlo (ranges need --monte-carlo N)",
                });
            }
            let mut pts = vec![[0.0f64; 7]];
            for (d, a) in axes.iter().enumerate() {
                let Axis::Values(vals) = a else {
                    unreachable!("ranges were rejected above")
                };
                pts = pts
                    .iter()
                    .flat_map(|p| {
                        vals.iter().map(move |&v| {
                            let mut q = *p;
                            q[d] = v;
                            q
                        })
                    })
                    .collect();
            }
            pts.into_iter().map(to_point).collect()
        }
    };
    // (run index, point index, controller, point): the noise seed follows the
    // point, so every controller sees the same noise at the same point.
    let jobs: Vec<(usize, usize, ControllerKind, Point)> = kinds
        .iter()
        .flat_map(|&k| points.iter().enumerate().map(move |(pi, &p)| (pi, k, p)))
        .enumerate()
        .map(|(i, (pi, k, p))| (i, pi, k, p))
        .collect();
    let json = out.extension().is_some_and(|e| e == "json" || e == "jsonl");
    let mut file = AtomicFile::create(&out)?;
    let mut w = std::io::BufWriter::new(file.handle().map_err(|source| Error::Io {
        path: out.display().to_string(),
        source,
    })?);
    let io = |source| Error::Io {
        path: out.display().to_string(),
        source,
    };
    if !json {
        w.write_all(CSV_HEADER.as_bytes()).map_err(io)?;
    }
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(jobs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let (tx, rx) = std::sync::mpsc::channel::<Row>();
    let (mut failed, mut done) = (0usize, 0usize);
    std::thread::scope(|scope| -> Result<(), Error> {
        scope.spawn(|| {
            jobs.par_iter().for_each_with(tx, |tx, &(i, pi, k, p)| {
                let mut s = apply(&base, &p, scenario.seed.wrapping_add(pi as u64));
                s.controller = k;
                let _ = tx.send(row(i, k, p, s.run(&mut delta_dyn::NullSink)));
            });
        });
        for r in rx {
            if r.error.is_some() {
                failed += 1;
            }
            done += 1;
            let line = if json {
                serde_json::to_string(&r).map_err(|e| Error::Sink(e.to_string()))? + "\n"
            } else {
                csv_line(&r)
            };
            w.write_all(line.as_bytes()).map_err(io)?;
            w.flush().map_err(io)?;
            bar.inc(1);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    drop(w);
    file.commit()?;
    println!(
        "sweep: {done} runs ({failed} failed) written to {}",
        out.display()
    );
    Ok(0)
}
