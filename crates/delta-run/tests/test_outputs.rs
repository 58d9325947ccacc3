//! The one run function: outputs checked and opened before the run,
//! complete or absent after it, a valid truncated log when cancelled, and
//! a log whose stored description replays the run bit for bit.
use delta_dyn::Error;
use delta_dyn::sim::{Cancel, Preset, RunSpec, Sample, Sink};
use delta_run::outputs::{Job, Outcome, Outputs, run};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("delta-run-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn outputs(d: &Path) -> Outputs {
    Outputs {
        mcap: Some(d.join("run.mcap")),
        summary: Some(d.join("run.json")),
        plots: Some(d.join("figs")),
        source: "test".into(),
        ..Outputs::default()
    }
}

fn short(p: Preset) -> RunSpec {
    RunSpec {
        duration_s: 2.0,
        ..RunSpec::preset(p)
    }
}

/// Files in `d` (not folders), by name.
fn files(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The messages of a log: topic, log time, data.
fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.to_vec())
        })
        .collect()
}

#[test]
fn a_completed_run_writes_every_output() {
    let d = tmp("complete");
    let out = run(short(Preset::Sim3), &outputs(&d), &Cancel::new()).unwrap();
    let Outcome::Completed {
        report, written, ..
    } = out
    else {
        panic!("not cancelled")
    };
    assert_eq!(files(&d), ["run.json", "run.mcap"]);
    assert_eq!(written.plots.len(), 7, "{:?}", written.plots);
    assert!(written.plots.iter().all(|p| p.exists()));
    assert!(d.join("figs").join("membership_functions.png").exists());
    // Every figure is one the outputs check knows (a summary may not take
    // its name).
    for p in &written.plots {
        let name = p.file_name().unwrap().to_str().unwrap();
        assert!(delta_run::plots::FIGURES.contains(&name), "{name}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("run.json")).unwrap()).unwrap();
    assert_eq!(summary, serde_json::to_value(&*report).unwrap());
    let spec = delta_log::spec_from_log(&d.join("run.mcap")).unwrap();
    assert_eq!(spec, short(Preset::Sim3));
}

/// Fails its first record at or after 1 s, or cancels `cancel` there.
struct At {
    t: f64,
    cancel: Option<Cancel>,
}

impl Sink for At {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        if s.t >= self.t {
            match &self.cancel {
                Some(c) => c.cancel(),
                None => return Err(Error::Sink("disk full".into())),
            }
        }
        Ok(())
    }
}

#[test]
fn a_failed_run_leaves_nothing_at_any_path() {
    let d = tmp("failed");
    let job = Job::new(short(Preset::Sim1).validate().unwrap(), &outputs(&d)).unwrap();
    // The temporary files exist while the job waits.
    assert_eq!(files(&d).len(), 2, "{:?}", files(&d));
    let mut fail = At {
        t: 1.0,
        cancel: None,
    };
    let e = job.run(&Cancel::new(), Some(&mut fail)).unwrap_err();
    assert!(e.to_string().contains("disk full"), "{e}");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
    assert!(std::fs::read_dir(d.join("figs")).unwrap().next().is_none());
}

#[test]
fn a_cancelled_run_leaves_a_valid_truncated_log_and_nothing_else() {
    let d = tmp("cancelled");
    let cancel = Cancel::new();
    let job = Job::new(short(Preset::Sim1).validate().unwrap(), &outputs(&d)).unwrap();
    let mut at = At {
        t: 1.0,
        cancel: Some(cancel.clone()),
    };
    match job.run(&cancel, Some(&mut at)).unwrap() {
        Outcome::Interrupted { at_s, log } => {
            assert!((at_s - 1.001).abs() < 1e-9, "{at_s}");
            assert_eq!(log, Some(d.join("run.mcap")));
        }
        other => panic!("expected an interruption: {other:?}"),
    }
    assert_eq!(files(&d), ["run.mcap"]);
    let msgs = messages(&d.join("run.mcap"));
    let steps = msgs.iter().filter(|m| m.0 == "/joint_state").count();
    assert_eq!(steps, 1001, "the steps until the cancellation");
}

#[test]
fn outputs_are_checked_before_the_run() {
    let d = tmp("checked");
    let same = Outputs {
        mcap: Some(d.join("x")),
        summary: Some(d.join("x")),
        ..Outputs::default()
    };
    let valid = || short(Preset::Sim1).validate().unwrap();
    let e = Job::new(valid(), &same).unwrap_err();
    assert!(e.to_string().contains("two different outputs"), "{e}");
    let rate = Outputs {
        log_rate_hz: Some(0.0),
        ..outputs(&d)
    };
    assert!(matches!(
        Job::new(valid(), &rate),
        Err(Error::InvalidParam {
            field: "log_rate_hz",
            ..
        })
    ));
    let missing = Outputs {
        summary: Some(d.join("no-such-dir").join("s.json")),
        ..Outputs::default()
    };
    assert!(Job::new(valid(), &missing).is_err());
    assert!(files(&d).is_empty(), "nothing created: {:?}", files(&d));
    // A plot folder is created when missing.
    let deep = Outputs {
        plots: Some(d.join("a").join("b")),
        ..Outputs::default()
    };
    Job::new(valid(), &deep).unwrap();
    assert!(d.join("a").join("b").is_dir());
}

#[test]
fn a_log_replays_its_run_bit_for_bit() {
    let d = tmp("replay");
    for p in Preset::ALL {
        let mut spec = short(p);
        spec.noise = Some(delta_dyn::sim::Noise::from_q_std(1e-4));
        spec.seed = 9;
        let first = Outputs {
            mcap: Some(d.join("a.mcap")),
            ..Outputs::default()
        };
        let a = run(spec.clone(), &first, &Cancel::new()).unwrap();
        let replay = delta_log::spec_from_log(&d.join("a.mcap")).unwrap();
        assert_eq!(replay, spec);
        let second = Outputs {
            mcap: Some(d.join("b.mcap")),
            ..Outputs::default()
        };
        let b = run(replay, &second, &Cancel::new()).unwrap();
        let (ra, rb) = (a.report().unwrap(), b.report().unwrap());
        assert_eq!((ra.metrics, ra.window), (rb.metrics, rb.window), "{p:?}");
        assert_eq!(ra.guard_counts, rb.guard_counts);
        assert_eq!(ra.takeover_per_joint_s, rb.takeover_per_joint_s);
        let (ma, mb) = (messages(&d.join("a.mcap")), messages(&d.join("b.mcap")));
        assert!(ma.len() > 3 * 2000);
        assert!(ma == mb, "{p:?}: every logged message equal");
    }
}

/// Class 3 of the hostile-input issue (round three): an output on a file
/// the run reads, or inside the plots folder under a figure's name, is
/// refused before the run, naming both options; nothing is written.
#[test]
fn an_output_on_an_input_or_on_a_figure_is_refused_before_the_run() {
    use delta_run::options::Value;
    use delta_run::overrides::RunOverrides;
    let d = tmp("onto");
    let spec_file = d.join("run.toml");
    std::fs::write(&spec_file, short(Preset::Sim1).to_toml().unwrap()).unwrap();
    let before = std::fs::read(&spec_file).unwrap();
    let over = RunOverrides::default()
        .with("spec", Value::Path(spec_file.clone()))
        .and_then(|o| o.with("summary", Value::Path(d.join("./run.toml"))))
        .unwrap();
    let applied = over.apply().unwrap();
    let run = applied.spec.validate().unwrap();
    let e = Job::new(run.clone(), &applied.outputs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is read by this run (--spec, spec=)"), "{e}");
    assert!(e.contains("the summary: --summary, summary="), "{e}");
    assert_eq!(std::fs::read(&spec_file).unwrap(), before);
    // A summary named like a figure in the plots folder.
    let outputs = Outputs {
        summary: Some(d.join("figs").join("tau_pd.png")),
        plots: Some(d.join("figs")),
        ..Outputs::default()
    };
    let e = Job::new(run, &outputs).unwrap_err().to_string();
    assert!(e.contains("a figure of the plots folder"), "{e}");
    assert_eq!(files(&d), ["run.toml"]);
}
