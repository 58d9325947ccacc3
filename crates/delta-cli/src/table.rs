//! What the commands print: the tables of reports, comparisons, the
//! reproduction and inspections.

use delta_dyn::sim::{Report, Rmse};
use delta_log::Inspection;
use delta_log::schemas::TOPICS;
use delta_run::paper::PAPER_TAKEOVER_S;
use delta_run::reproduce::SimTable;

const COLUMNS: [&str; 6] = ["joint 1", "joint 2", "joint 3", "x", "y", "z"];

fn header(label_width: usize, extra: &str) -> String {
    let cols: String = COLUMNS.iter().map(|c| format!("{c:>11}")).collect();
    format!("{:<label_width$}{cols}{extra}", "")
}

/// A row: `label` padded to `width`, then three joint and three axis
/// values.
fn row(label: &str, width: usize, joints: &[f64; 3], axes: &[f64; 3]) -> String {
    let cells: String = joints
        .iter()
        .chain(axes)
        .map(|x| format!("{x:>11.4e}"))
        .collect();
    format!("{label:<width$}{cells}")
}

fn rmse_row(label: &str, width: usize, r: &Rmse) -> String {
    row(label, width, &r.joint_rad, &r.position_m)
}

/// The table `run` prints.
pub fn print_report(r: &Report) {
    outln!(
        "scenario {} | controller {} | {:.3} s at {:.3} ms | payload {:.3} kg",
        r.scenario,
        r.controller,
        r.duration_s,
        r.dt_s * 1e3,
        r.payload_kg
    );
    outln!("{}", header(18, ""));
    outln!("{}", rmse_row("RMSE (rad | m)", 18, &r.metrics.rmse));
    outln!(
        "{}",
        row(
            "max |e| (rad | m)",
            18,
            &r.metrics.max_abs_error_joint_rad,
            &r.metrics.max_abs_error_position_m
        )
    );
    if r.window.from_s > 0.0 {
        let label = format!("RMSE from {:.1} s", r.window.from_s);
        outln!("{}", rmse_row(&label, 18, &r.window.rmse));
    }
    match r.takeover_time_s {
        Some(t) => outln!("takeover: the network carries the load from {t:.3} s"),
        None => outln!("takeover: n/a"),
    }
    if let Some(g) = &r.guard_counts {
        outln!(
            "guards: q_regularized {} q_clamped {} alpha_projected {} c_bounded {} fou_repaired {} breakpoint {} f_bounded {} saturation_frozen {}",
            g.q_regularized,
            g.q_clamped,
            g.alpha_projected,
            g.c_bounded,
            g.fou_repaired,
            g.breakpoint,
            g.f_bounded,
            g.saturation_frozen
        );
    }
    if let Some(a) = &r.actuator {
        let [l1, l2, l3] = a.limited_periods;
        let [p1, p2, p3] = a.peak_command_nm;
        outln!(
            "actuator: limited in {l1} / {l2} / {l3} periods, peak command {p1:.3e} / {p2:.3e} / {p3:.3e} N·m"
        );
    }
    outln!(
        "wall time {:.3} s ({:.0}x real time)",
        r.wall_time_s,
        r.real_time_factor
    );
}

/// The table `compare` prints.
pub fn print_comparison(reports: &[Report]) {
    let Some(first) = reports.first() else {
        return;
    };
    outln!(
        "scenario {} | {:.3} s at {:.3} ms | payload {:.3} kg",
        first.scenario,
        first.duration_s,
        first.dt_s * 1e3,
        first.payload_kg
    );
    outln!(
        "{:<22}{}",
        "controller (RMSE)",
        &header(0, &format!("{:>10}", "takeover"))
    );
    for r in reports {
        let take = r
            .takeover_time_s
            .map_or("n/a".to_string(), |t| format!("{t:.3} s"));
        outln!("{}{take:>10}", rmse_row(&r.controller, 22, &r.metrics.rmse));
    }
}

/// The tables `reproduce` prints.
pub fn print_reproduction(tables: &[SimTable]) {
    for t in tables {
        outln!("\n{} ({})", t.sim, t.window);
        outln!("{}", header(28, ""));
        outln!(
            "{}",
            rmse_row(&format!("{} (ours)", t.pd.controller), 28, &t.pd.ours)
        );
        if let Some(p) = &t.pd.paper {
            outln!("{}", rmse_row("pd (paper)", 28, p));
        }
        outln!(
            "{}",
            rmse_row(
                &format!("{} (ours)", t.slit2fnn.controller),
                28,
                &t.slit2fnn.ours
            )
        );
        if let Some(p) = &t.slit2fnn.paper {
            outln!("{}", rmse_row("slit2fnn (paper)", 28, p));
        }
        let pct = |v: &[f64; 6]| {
            v.iter()
                .map(|x| format!("{:>10.0}%", x))
                .collect::<String>()
        };
        outln!("{:<28}{}", "improvement (ours)", pct(&t.improvement_pct));
        if let Some(p) = &t.paper_improvement_pct {
            outln!("{:<28}{}", "improvement (paper)", pct(p));
        }
        match t.slit2fnn.takeover_time_s {
            Some(x) => outln!(
                "takeover: {x:.3} s after the network joined (paper: about {PAPER_TAKEOVER_S:.1} s)"
            ),
            None => outln!("takeover: none (paper: about {PAPER_TAKEOVER_S:.1} s)"),
        }
    }
}

/// What `inspect` prints.
pub fn print_inspection(name: &str, out: &Inspection) {
    outln!("{name}: {:.3} s to {:.3} s", out.start_s, out.end_s);
    for (topic, (schema, n)) in &out.channels {
        outln!("  {topic:<18} {schema:<26} {n:>8} messages");
    }
    for (t, _) in TOPICS.iter().filter(|t| !out.channels.contains_key(t.0)) {
        outln!("  {t:<18} (no messages)");
    }
    match (&out.rmse_joint_rad, &out.rmse_position_m) {
        (Some(q), Some(x)) => {
            outln!("metrics recomputed from {} logged samples:", out.samples);
            outln!("{}", row("RMSE (rad | m)", 18, q, x));
        }
        _ => outln!("metrics: none (no /joint_state and /tcp messages of this tool in the log)"),
    }
}
