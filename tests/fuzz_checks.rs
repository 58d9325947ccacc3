//! The properties the fuzz targets (`fuzz/`) check on arbitrary bytes, as
//! plain functions: `tests/test_fuzz_corpus.rs` replays every committed
//! corpus file through them on stable, `fuzz/fuzz_targets/*.rs` hand them
//! libFuzzer's inputs. Each returns normally or panics with the property
//! that broke; an `Err` from the code under test is a normal outcome.

use it2fnn::{Config, Feedback, Slit2fnn};

use delta_run::units;

/// Reads `f64`s from 8-byte groups (every bit pattern: NaN, inf,
/// subnormals), and a byte of flags after every group of four.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn f64(&mut self) -> Option<f64> {
        let (h, t) = self.0.split_first_chunk::<8>()?;
        self.0 = t;
        Some(f64::from_le_bytes(*h))
    }
    fn byte(&mut self) -> Option<u8> {
        let (h, t) = self.0.split_first()?;
        self.0 = t;
        Some(*h)
    }
}

/// The controller: any configuration and input sequence; never a panic,
/// never a non-finite state or output, a refused step leaves the state
/// bit-identical.
pub fn controller(data: &[u8]) {
    let mut r = Reader(data);
    let (Some(beta), Some(kp), Some(fmax)) = (r.f64(), r.f64(), r.f64()) else {
        return;
    };
    let mut cfg = Config::<f64> {
        beta,
        kp,
        ..Config::default()
    };
    cfg.guards.f_max = fmax;
    let Ok(mut c) = Slit2fnn::<f64>::new(cfg) else {
        return;
    };
    while let (Some(e), Some(de), Some(dt), Some(fb), Some(flags)) =
        (r.f64(), r.f64(), r.f64(), r.f64(), r.byte())
    {
        // A copy, printed only when the step is refused: formatting the
        // whole state on every step was most of the target's time.
        let before = c.clone();
        let res = if flags & 1 == 0 {
            c.step(e, de, dt).map(|o| {
                assert!(
                    o.tau.is_finite() && o.tau_pd.is_finite() && o.tau_nn.is_finite(),
                    "{o:?}"
                )
            })
        } else {
            c.step_feedback(
                Feedback {
                    e,
                    de,
                    tau_fb: fb,
                    saturated: flags & 2 != 0,
                },
                dt,
            )
            .map(|nn| assert!(nn.is_finite() && (fb - nn).is_finite(), "{nn} beside {fb}"))
        };
        if res.is_err() {
            // Debug prints every float so that it reads back to the same
            // bits (and tells -0.0 from 0.0, which `==` does not).
            assert_eq!(
                format!("{c:?}"),
                format!("{before:?}"),
                "a refused step changed the state"
            );
        }
        if flags & 4 != 0 {
            c.freeze();
        } else {
            c.unfreeze();
        }
        let p = c.params();
        assert!(
            p.f.iter()
                .flatten()
                .all(|f| f.is_finite() && f.abs() <= fmax)
        );
        assert!(p.q.is_finite());
    }
}

/// The steps of a description's workspace walk [`descriptions`] validates.
const WALKED_STEPS: f64 = 200.0;

/// The run description, robot and controller parsers (TOML and JSON): an
/// error or a description that validates or is refused, never a panic; a
/// parsed description writes and reads back to itself.
pub fn descriptions(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for s in [
        delta_dyn::sim::RunSpec::from_toml_str(&text),
        delta_dyn::sim::RunSpec::from_json_str(&text),
    ]
    .into_iter()
    .flatten()
    {
        if let Ok(t) = s.to_toml() {
            let back = delta_dyn::sim::RunSpec::from_toml_str(&t).expect("its own TOML parses");
            assert_eq!(format!("{back:?}"), format!("{s:?}"), "TOML round trip");
        }
        let back =
            delta_dyn::sim::RunSpec::from_json_str(&s.to_json()).expect("its own JSON parses");
        assert_eq!(format!("{back:?}"), format!("{s:?}"), "JSON round trip");
        // Validation only (no run: a valid description may be long). Its
        // workspace check walks every step, so a long valid description
        // only repeats the same code for milliseconds (a few such inputs
        // held the target near 400 executions/s): one between
        // `WALKED_STEPS` and the step limit is validated over its first
        // `WALKED_STEPS` steps; longer ones are refused before any walk
        // and are validated as they are.
        let steps = s.duration_s / s.dt_s;
        if steps > WALKED_STEPS && steps <= delta_dyn::sim::MAX_STEPS {
            let mut short = s.clone();
            short.duration_s = WALKED_STEPS * s.dt_s;
            let _ = short.validate();
        } else {
            let _ = s.validate();
        }
    }
    if let Ok(p) = delta_dyn::model::DeltaParams::from_toml_str(&text) {
        let _ = delta_dyn::model::Delta::new(p);
    }
    if let Ok(c) = delta_dyn::control::ControllerConfig::from_toml_str(&text) {
        let _ = c.validate();
    }
}

/// The waypoints CSV: points that are all finite with increasing times,
/// or an error.
pub fn waypoints(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(points) = delta_dyn::reference::Waypoints::csv_points(&text) {
        assert!(points.iter().flatten().all(|v| v.is_finite()));
        assert!(
            points.windows(2).all(|w| w[1][0] > w[0][0]),
            "times increase"
        );
    }
}

/// The command line's unit parser: a finite number or an error.
pub fn units(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for f in [
        units::mass,
        units::time,
        units::number,
        units::torque,
        units::torque_rate,
    ] {
        if let Ok(v) = f(&text) {
            assert!(v.is_finite(), "{text:?} parsed to {v}");
        }
    }
}

/// `inspect` on any bytes (mutated logs): an error or a report whose
/// numbers are finite, never a panic or an allocation beyond the input's
/// bounds.
pub fn inspect(data: &[u8]) {
    if let Ok(ins) = delta_log::inspect::inspect_bytes("fuzz.mcap", data) {
        assert!(ins.start_s.is_finite() && ins.end_s.is_finite());
        for r in ins.rmse_joint_rad.iter().chain(&ins.rmse_position_m) {
            assert!(r.iter().all(|v| v.is_finite()));
        }
    }
}

/// The sweep record beside a rows file (`OUT.sweep.json`), whatever a
/// crashed writer or a hostile user left in it: what the lock's refusal
/// says of its writer is one short line of printable text, never a panic.
pub fn sweep_record(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let s = delta_files::lock::writer_of(&text);
    assert!(!s.chars().any(char::is_control), "{s:?}");
    assert!(s.chars().count() <= 140, "{s:?}");
}
