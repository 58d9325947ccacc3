//! PNG figures like the paper's: joint errors (Figs. 7, 9), position errors
//! (Figs. 8, 10), q over time (Fig. 11), control signals (Fig. 12) and the
//! trajectory (Fig. 13). Text is drawn with DejaVu Sans, shipped in
//! `assets/` with its licence, so no system font is needed.

use crate::outcome::Learned;
use delta_dyn::Error;
use delta_dyn::sim::Sample;
use delta_files::AtomicFile;
use plotters::coord::types::RangedCoordf64;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: Once = Once::new();

fn font() {
    FONT.call_once(|| {
        // The font is compiled in and valid; if registering ever failed the
        // plots would fail with a clear error on their first text.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

/// The files a plots folder may get, every one [`write_plots`] can write
/// (`q.png` and `membership_functions.png` only for a learning
/// controller): the names no other output of the run may take there.
pub const FIGURES: [&str; 7] = [
    "joint_errors.png",
    "position_errors.png",
    "tau_pd.png",
    "tau_nn.png",
    "q.png",
    "trajectory_xy.png",
    "membership_functions.png",
];

/// A drawing error; [`atomic_figure`] names the figure's file.
/// A drawing error in words: the I/O or encoding cause, not the backend's
/// debug text (`ImageError(IoError(Custom { .. }))`).
fn err(e: DrawingAreaErrorKind<plotters_bitmap::BitMapBackendError>) -> Error {
    use plotters_backend::DrawingErrorKind;
    use plotters_bitmap::BitMapBackendError as B;
    Error::Sink(match e {
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(b)) => match b {
            B::IOError(io) => io.to_string(),
            B::ImageError(image) => image.to_string(),
            other => other.to_string(),
        },
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::FontError(f)) => {
            format!("font: {f}")
        }
        other => other.to_string(),
    })
}

const COLORS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

/// One figure of time series: `series` are (label, points).
fn time_plot(
    path: &Path,
    title: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Error> {
    let root = BitMapBackend::new(path, (1000, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (mut t0, mut t1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, pts) in series {
        for &(t, y) in pts {
            (t0, t1, y0, y1) = (t0.min(t), t1.max(t), y0.min(y), y1.max(y));
        }
    }
    if !(t1 > t0) {
        t1 = t0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-12);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    lines_with_legend(&mut chart, series)?;
    root.present().map_err(err)
}

/// Draws `series` (label, points) as coloured lines with a legend.
fn lines_with_legend<'a>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), Error> {
    for (k, (label, pts)) in series.iter().enumerate() {
        let c = COLORS[k % 3];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)
}

/// Draws one figure with `draw` into a temporary file beside `path` and
/// renames it into place: a failed figure leaves nothing at `path`.
fn atomic_figure(
    path: PathBuf,
    draw: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<PathBuf, Error> {
    let mut file = AtomicFile::create(&path)?;
    // `create` never stages, so the temporary file always has a path.
    draw(file.tmp_path().unwrap_or(&path)).map_err(|e| e.at_output(&path))?;
    file.commit()?;
    Ok(path)
}

/// Points of the figure of each MF.
const MF_POINTS: usize = 201;

/// Every joint's MFs at the start and the end of a run: a row per joint,
/// columns e (start), e (end), ė (start), ė (end); lower MFs thin, upper
/// thick, a colour per MF; the learned `q` and `f_ij` in the row's titles.
fn membership_plot(p: &Path, title: &str, learned: &Learned) -> Result<(), Error> {
    let root = BitMapBackend::new(p, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            &format!("{title}: membership functions at the start and the end"),
            ("sans-serif", 22),
        )
        .map_err(err)?;
    let areas = root.split_evenly((3, 4));
    for (cell, area) in areas.iter().enumerate() {
        let (joint, col) = (cell / 4, cell % 4);
        let (input, at_end) = (col / 2, col % 2 == 1);
        let net = if at_end {
            &learned.end[joint]
        } else {
            &learned.start[joint]
        };
        let mfs = if input == 0 { &net.mf_e } else { &net.mf_de };
        let half = 1.3
            * mfs
                .iter()
                .map(|m| (m.c_upper + m.alpha_upper).max(m.c_lower + m.alpha_lower))
                .fold(0.0f64, f64::max)
                .max(1e-9);
        let caption = format!(
            "joint {} {} ({}, {}){}",
            joint + 1,
            if input == 0 { "e" } else { "de" },
            if input == 0 { "rad" } else { "rad/s" },
            if at_end { "end" } else { "start" },
            if at_end && input == 0 {
                let f: Vec<String> = net
                    .f
                    .iter()
                    .map(|r| {
                        r.iter()
                            .map(|v| format!("{v:.2}"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    })
                    .collect();
                format!("  q {:.2}, f [{}] N m", net.q, f.join("; "))
            } else {
                String::new()
            }
        );
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 13))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(30)
            .build_cartesian_2d(-half..half, -0.05f64..1.05f64)
            .map_err(err)?;
        chart
            .configure_mesh()
            .label_style(("sans-serif", 11))
            .x_labels(5)
            .y_labels(3)
            .draw()
            .map_err(err)?;
        for k in 0..mfs.len() {
            let c = COLORS[k % COLORS.len()];
            let curve = |upper: bool| {
                (0..MF_POINTS).filter_map(move |n| {
                    let x = -half + 2.0 * half * n as f64 / (MF_POINTS - 1) as f64;
                    net.membership(input, k, x)
                        .map(|(lo, up)| (x, if upper { up } else { lo }))
                })
            };
            chart
                .draw_series(LineSeries::new(curve(false), c.stroke_width(1)))
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(curve(true), c.stroke_width(3)))
                .map_err(err)?;
        }
    }
    root.present().map_err(err)
}

/// Writes the figures into `dir` (which must exist), each complete or not
/// at all, and returns their paths; with `learned`, the membership
/// functions at the start and the end too.
// Long on purpose: the figures in the paper's order (Figs. 7–13), one
// block each.
pub fn write_plots(
    dir: &Path,
    samples: &[Sample],
    title: &str,
    learned: Option<&Learned>,
) -> Result<Vec<PathBuf>, Error> {
    font();
    let per_joint =
        |f: &dyn Fn(&Sample, usize) -> f64, name: &str| -> Vec<(String, Vec<(f64, f64)>)> {
            (0..3)
                .map(|j| {
                    (
                        format!("{name}{}", j + 1),
                        samples.iter().map(|s| (s.t, f(s, j))).collect(),
                    )
                })
                .collect()
        };
    let mut out = Vec::new();
    let mut fig = |file: &str,
                   t: &str,
                   y: &str,
                   series: Vec<(String, Vec<(f64, f64)>)>|
     -> Result<(), Error> {
        let p = atomic_figure(dir.join(file), |tmp| {
            time_plot(tmp, &format!("{title}: {t}"), y, &series)
        })?;
        out.push(p);
        Ok(())
    };
    fig(
        "joint_errors.png",
        "joint errors",
        "e (rad)",
        per_joint(&|s, j| s.q_ref[j] - s.q[j], "joint "),
    )?;
    let axes = ["x", "y", "z"];
    let pos: Vec<_> = (0..3)
        .map(|a| {
            (
                axes[a].to_string(),
                samples.iter().map(|s| (s.t, s.x_ref[a] - s.x[a])).collect(),
            )
        })
        .collect();
    fig("position_errors.png", "position errors", "error (m)", pos)?;
    fig(
        "tau_pd.png",
        "PD control signal",
        "tau_PD (N m)",
        per_joint(&|s, j| s.tau_pd[j], "joint "),
    )?;
    fig(
        "tau_nn.png",
        "network control signal",
        "tau_NN (N m)",
        per_joint(&|s, j| s.tau_nn[j], "joint "),
    )?;
    if samples.iter().any(|s| s.learning.is_some()) {
        let q = per_joint(&|s, j| s.learning.map_or(f64::NAN, |l| l[j].q), "q");
        let q: Vec<_> = q
            .into_iter()
            .map(|(n, p)| (n, p.into_iter().filter(|v| v.1.is_finite()).collect()))
            .collect();
        fig("q.png", "type-reduction weight q", "q", q)?;
    }
    // The trajectory in the xy plane, reference and actual.
    let p = atomic_figure(dir.join("trajectory_xy.png"), |p| {
        let root = BitMapBackend::new(p, (700, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for s in samples {
            for v in [s.x.x, s.x.y, s.x_ref.x, s.x_ref.y] {
                (lo, hi) = (lo.min(v), hi.max(v));
            }
        }
        let pad = ((hi - lo) * 0.05).max(1e-3);
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{title}: trajectory"), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((lo - pad)..(hi + pad), (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let path_of = |f: fn(&Sample) -> (f64, f64)| samples.iter().map(f).collect::<Vec<_>>();
        let xy = [
            ("reference".to_string(), path_of(|s| (s.x_ref.x, s.x_ref.y))),
            ("actual".to_string(), path_of(|s| (s.x.x, s.x.y))),
        ];
        lines_with_legend(&mut chart, &xy)?;
        root.present().map_err(err)?;
        Ok(())
    })?;
    out.push(p);
    if let Some(l) = learned {
        out.push(atomic_figure(dir.join("membership_functions.png"), |p| {
            membership_plot(p, title, l)
        })?);
    }
    Ok(out)
}
