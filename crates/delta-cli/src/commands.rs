//! The subcommands: each turns its arguments into `delta-dyn` settings,
//! runs them and reports. No simulation logic lives here.

use crate::{Command, ScenarioArgs};
use delta_dyn::{
    ControllerConfig, ControllerKind, DeltaParams, Error, Noise, Recorder, Report, RunSettings,
    Sink, Tee,
};
use delta_log::{AtomicFile, INTERRUPTED, McapSink, TOPICS};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// Runs a subcommand; returns the exit code.
pub fn dispatch(cmd: Command) -> Result<i32, Error> {
    match cmd {
        Command::Run {
            scenario,
            controller,
            out,
            log_rate,
            summary,
            plots,
        } => run(
            &scenario,
            &controller,
            out.as_deref(),
            log_rate,
            summary.as_deref(),
            plots.as_deref(),
        ),
        Command::Compare {
            scenario,
            controllers,
            json,
            csv,
        } => compare(&scenario, &controllers, json.as_deref(), csv.as_deref()),
        Command::Sweep { .. } => crate::commands::sweep::sweep(cmd),
        Command::Reproduce { out, json, robot } => {
            reproduce(out.as_deref(), json, robot.as_deref())
        }
        Command::Defaults {
            robot_file,
            controller_file,
        } => defaults(robot_file.as_deref(), controller_file.as_deref()),
        Command::Inspect { file, json } => inspect(&file, json),
    }
}

/// The run settings of the shared scenario options and a controller.
pub fn settings(a: &ScenarioArgs, controller: &str) -> Result<RunSettings, Error> {
    let robot = match &a.robot {
        Some(p) => DeltaParams::from_toml_file(p)?,
        None => DeltaParams::default(),
    };
    let controllers = match &a.controller_config {
        Some(p) => ControllerConfig::from_toml_file(p)?,
        None => ControllerConfig::default(),
    };
    let noise = match a.noise {
        Some(s) if !(s >= 0.0) => {
            return Err(Error::InvalidParam {
                field: "--noise",
                value: s,
                allowed: "[0, inf) rad",
            });
        }
        Some(s) => Some(Noise {
            q_std_rad: s,
            qd_std_rad_s: 10.0 * s,
            seed: a.seed,
        }),
        None => None,
    };
    if !(a.payload >= 0.0) {
        return Err(Error::InvalidParam {
            field: "--payload",
            value: a.payload,
            allowed: "[0, inf) kg",
        });
    }
    Ok(RunSettings {
        trajectory: a.trajectory.clone(),
        controller: controller.parse()?,
        payload_kg: a.payload,
        payload_at_s: a.payload_at,
        duration_s: a.duration,
        dt_s: a.dt,
        substeps: a.substeps,
        noise,
        switch_at_s: a.switch_at,
        robot,
        controllers,
    })
}

/// A table row: `label` padded to `width`, then the three joint and the
/// three axis values.
fn fmt_row(label: &str, width: usize, joints: &[f64; 3], axes: &[f64; 3]) -> String {
    let cells: String = joints
        .iter()
        .chain(axes)
        .map(|x| format!("{x:>11.4e}"))
        .collect();
    format!("{label:<width$}{cells}")
}

/// The short table `run` prints.
pub fn print_report(r: &Report) {
    println!(
        "scenario {} | controller {} | {:.3} s at {:.3} ms | payload {:.3} kg",
        r.scenario,
        r.controller,
        r.duration_s,
        r.dt_s * 1e3,
        r.payload_kg
    );
    println!(
        "{:<18}{:>11}{:>11}{:>11}{:>11}{:>11}{:>11}",
        "", "joint 1", "joint 2", "joint 3", "x", "y", "z"
    );
    println!(
        "{}",
        fmt_row("RMSE (rad | m)", 18, &r.rmse_joint_rad, &r.rmse_position_m)
    );
    println!(
        "{}",
        fmt_row(
            "max |e| (rad | m)",
            18,
            &r.max_abs_error_joint_rad,
            &r.max_abs_error_position_m
        )
    );
    if r.window.from_s > 0.0 {
        let w = &r.window;
        println!(
            "{}",
            fmt_row(
                &format!("RMSE from {:.1} s", w.from_s),
                18,
                &w.rmse_joint_rad,
                &w.rmse_position_m
            )
        );
    }
    match r.takeover_time_s {
        Some(t) => println!("takeover: the network carries the load from {t:.3} s"),
        None => println!("takeover: n/a"),
    }
    if let Some(g) = &r.guard_counts {
        println!(
            "guards: q_regularized {} q_clamped {} alpha_projected {} c_bounded {} fou_repaired {} breakpoint {}",
            g.q_regularized,
            g.q_clamped,
            g.alpha_projected,
            g.c_bounded,
            g.fou_repaired,
            g.breakpoint
        );
    }
    println!(
        "wall time {:.3} s ({:.0}x real time)",
        r.wall_time_s, r.real_time_factor
    );
}

fn json_bytes(v: &impl serde::Serialize) -> Result<Vec<u8>, Error> {
    let mut b = serde_json::to_vec_pretty(v).map_err(|e| Error::Sink(e.to_string()))?;
    b.push(b'\n');
    Ok(b)
}

fn run(
    a: &ScenarioArgs,
    controller: &str,
    out: Option<&Path>,
    log_rate: Option<f64>,
    summary: Option<&Path>,
    plots: Option<&Path>,
) -> Result<i32, Error> {
    let s = settings(a, controller)?;
    if let Some(r) = log_rate
        && !(r > 0.0)
    {
        return Err(Error::InvalidParam {
            field: "--log-rate",
            value: r,
            allowed: "(0, inf) Hz",
        });
    }
    if let Some(d) = plots
        && !d.is_dir()
    {
        return Err(Error::Io {
            path: d.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the --plots folder does not exist",
            ),
        });
    }
    // Ctrl-C stops the run at the next sample and finishes a valid log.
    if out.is_some() {
        let _ =
            ctrlc::set_handler(|| INTERRUPTED.store(true, std::sync::atomic::Ordering::Relaxed));
    }
    // Check everything before the run starts (and before creating files).
    let sc = s.scenario()?;
    sc.validate()?;
    let mut log = match out {
        Some(p) => {
            let mut meta =
                delta_log::run_metadata(&s, &sc, concat!("delta-cli ", env!("CARGO_PKG_VERSION")));
            meta.insert(
                "command_line".into(),
                std::env::args().collect::<Vec<_>>().join(" "),
            );
            Some(McapSink::create(
                p,
                sc.robot.clone(),
                s.dt_s,
                log_rate,
                meta,
            )?)
        }
        None => None,
    };
    let mut rec = plots.map(|_| Recorder::every(((0.005 / s.dt_s).round() as usize).max(1)));
    let mut sinks: Vec<&mut dyn Sink> = Vec::new();
    if let Some(l) = log.as_mut() {
        sinks.push(l);
    }
    if let Some(r) = rec.as_mut() {
        sinks.push(r);
    }
    let result = s.run(&mut Tee(sinks));
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            if let (Some(l), Some(p)) = (log, out) {
                if INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
                    let t = l.last_t;
                    l.finish()?;
                    eprintln!(
                        "interrupted: wrote a valid log of the first {t:.3} s to {}",
                        p.display()
                    );
                    return Ok(130);
                }
                l.abandon();
                eprintln!(
                    "the run failed; removed the partial log (nothing was written to {})",
                    p.display()
                );
            }
            return Err(e);
        }
    };
    if let (Some(l), Some(p)) = (log, out) {
        l.finish()?;
        println!(
            "log: {} (open it in Foxglove: File > Open local file)",
            p.display()
        );
    }
    if let Some(p) = summary {
        AtomicFile::write_all(p, &json_bytes(&report)?)?;
        println!("summary: {}", p.display());
    }
    if let (Some(dir), Some(r)) = (plots, rec) {
        let files = crate::plots::write_plots(
            dir,
            &r.samples,
            &format!("{} / {}", report.scenario, report.controller),
        )?;
        println!("plots: {} files in {}", files.len(), dir.display());
    }
    print_report(&report);
    Ok(0)
}

fn compare(
    a: &ScenarioArgs,
    controllers: &str,
    json: Option<&Path>,
    csv: Option<&Path>,
) -> Result<i32, Error> {
    let kinds: Vec<ControllerKind> = controllers
        .split(',')
        .map(|c| c.trim().parse())
        .collect::<Result<_, _>>()?;
    let mut reports = Vec::new();
    for k in &kinds {
        let s = settings(a, k.name())?;
        reports.push(s.run(&mut delta_dyn::NullSink)?);
    }
    let first = &reports[0];
    println!(
        "scenario {} | {:.3} s at {:.3} ms | payload {:.3} kg",
        first.scenario,
        first.duration_s,
        first.dt_s * 1e3,
        first.payload_kg
    );
    println!(
        "{:<22}{:>11}{:>11}{:>11}{:>11}{:>11}{:>11}{:>10}",
        "controller (RMSE)", "joint 1", "joint 2", "joint 3", "x", "y", "z", "takeover"
    );
    for r in &reports {
        let take = r
            .takeover_time_s
            .map_or("n/a".to_string(), |t| format!("{t:.3} s"));
        println!(
            "{}{take:>10}",
            fmt_row(&r.controller, 22, &r.rmse_joint_rad, &r.rmse_position_m)
        );
    }
    if let Some(p) = json {
        AtomicFile::write_all(p, &json_bytes(&reports)?)?;
    }
    if let Some(p) = csv {
        let mut t = String::from(
            "controller,rmse_joint1_rad,rmse_joint2_rad,rmse_joint3_rad,rmse_x_m,rmse_y_m,rmse_z_m,takeover_time_s\n",
        );
        for r in &reports {
            let v = [&r.rmse_joint_rad[..], &r.rmse_position_m[..]].concat();
            let cells: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
            t.push_str(&format!(
                "{},{},{}\n",
                r.controller,
                cells.join(","),
                r.takeover_time_s.map_or(String::new(), |x| x.to_string())
            ));
        }
        AtomicFile::write_all(p, t.as_bytes())?;
    }
    Ok(0)
}

fn reproduce(out: Option<&Path>, json: bool, robot_file: Option<&Path>) -> Result<i32, Error> {
    if let Some(d) = out
        && !d.is_dir()
    {
        return Err(Error::Io {
            path: d.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the --out folder does not exist",
            ),
        });
    }
    let params = match robot_file {
        Some(p) => DeltaParams::from_toml_file(p)?,
        None => DeltaParams::default(),
    };
    let robot = delta_dyn::Delta::new(params.clone())?;
    let tables = delta_dyn::reproduce(
        &params,
        |sim, ctl| -> Result<Box<dyn Sink>, Error> {
            match out {
                Some(d) => {
                    let mut meta = BTreeMap::new();
                    meta.insert("reproduce".into(), format!("{sim} {ctl}"));
                    Ok(Box::new(McapSink::create(
                        &d.join(format!("{sim}-{ctl}.mcap")),
                        robot.clone(),
                        1e-3,
                        None,
                        meta,
                    )?))
                }
                None => Ok(Box::new(delta_dyn::NullSink)),
            }
        },
        |sim, ctl, samples| {
            if let Some(d) = out {
                let dir = d.join(format!("{sim}-{ctl}"));
                std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
                    path: dir.display().to_string(),
                    source,
                })?;
                crate::plots::write_plots(&dir, samples, &format!("{sim} / {ctl}"))?;
            }
            Ok(())
        },
    )?;
    if json {
        std::io::stdout()
            .write_all(&json_bytes(&tables)?)
            .map_err(|source| Error::Io {
                path: "<stdout>".into(),
                source,
            })?;
        return Ok(0);
    }
    let cols = ["joint 1", "joint 2", "joint 3", "x", "y", "z"];
    for t in &tables {
        println!("\n{} ({})", t.sim, t.window);
        println!(
            "{:<28}{}",
            "",
            cols.iter().map(|c| format!("{c:>11}")).collect::<String>()
        );
        let row = |label: &str, r: &delta_dyn::Rmse| {
            println!(
                "{}",
                fmt_row(label, 28, &r.rmse_joint_rad, &r.rmse_position_m)
            )
        };
        row(&format!("{} (ours)", t.pd.controller), &t.pd.ours);
        if let Some(p) = &t.pd.paper {
            row("pd (paper)", p);
        }
        row(
            &format!("{} (ours)", t.slit2fnn.controller),
            &t.slit2fnn.ours,
        );
        if let Some(p) = &t.slit2fnn.paper {
            row("slit2fnn (paper)", p);
        }
        let pct = |v: &[f64; 6]| {
            v.iter()
                .map(|x| format!("{:>10.0}%", x))
                .collect::<String>()
        };
        println!("{:<28}{}", "improvement (ours)", pct(&t.improvement_pct));
        if let Some(p) = &t.paper_improvement_pct {
            println!("{:<28}{}", "improvement (paper)", pct(p));
        }
        match t.slit2fnn.takeover_time_s {
            Some(x) => println!(
                "takeover: {x:.3} s after the network joined (paper: about {:.1} s)",
                delta_dyn::PAPER_TAKEOVER_S
            ),
            None => println!(
                "takeover: none (paper: about {:.1} s)",
                delta_dyn::PAPER_TAKEOVER_S
            ),
        }
    }
    if let Some(d) = out {
        println!("\nlogs and figures: {}", d.display());
    }
    Ok(0)
}

fn defaults(robot: Option<&Path>, ctl: Option<&Path>) -> Result<i32, Error> {
    let r = format!(
        "# Delta robot parameters (SI units); see delta-dyn's DeltaParams.\n{}",
        DeltaParams::default().to_toml()
    );
    let c = format!(
        "# Controller settings; see delta-dyn's ControllerConfig and it2fnn's Config.\n{}",
        ControllerConfig::default().to_toml()
    );
    match robot {
        Some(p) => AtomicFile::write_all(p, r.as_bytes())?,
        None => println!("# ---- robot.toml ----\n{r}"),
    }
    match ctl {
        Some(p) => AtomicFile::write_all(p, c.as_bytes())?,
        None => println!("# ---- controller.toml ----\n{c}"),
    }
    Ok(0)
}

fn inspect(file: &Path, json: bool) -> Result<i32, Error> {
    let name = file.display().to_string();
    let out = delta_log::inspect(file)?;
    if json {
        std::io::stdout()
            .write_all(&json_bytes(&out)?)
            .map_err(|source| Error::Io {
                path: "<stdout>".into(),
                source,
            })?;
        return Ok(0);
    }
    println!("{name}: {:.3} s to {:.3} s", out.start_s, out.end_s);
    for (topic, (schema, n)) in &out.channels {
        println!("  {topic:<18} {schema:<26} {n:>8} messages");
    }
    let known: Vec<&str> = TOPICS.iter().map(|t| t.0).collect();
    for t in known.iter().filter(|t| !out.channels.contains_key(**t)) {
        println!("  {t:<18} (no messages)");
    }
    println!("metrics recomputed from {} logged samples:", out.samples);
    println!(
        "{}",
        fmt_row(
            "RMSE (rad | m)",
            18,
            &out.rmse_joint_rad,
            &out.rmse_position_m
        )
    );
    Ok(0)
}

pub mod sweep;
