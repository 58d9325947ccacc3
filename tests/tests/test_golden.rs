//! Golden runs recorded from the code before the run-path redesign: the
//! summaries of sims 1–3 with all six controllers (every number, bit for
//! bit), and the first and last 100 samples of sim 3 with SLIT2FNN, both
//! as the run streams them and as the MCAP log stores them.
//!
//! The files in `tests/golden/` were written by this test with
//! `SLIT2FNN_RECORD_GOLDEN=1` before the redesign; without it the test
//! compares today's runs against them. Re-record only with a commit that
//! says why the numbers changed.
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Cancel, NullSink, Preset, Recorder, RunSpec, Sample, Sink, Tee};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

const EDGE: usize = 100;

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(name)
}

fn recording() -> bool {
    std::env::var_os("SLIT2FNN_RECORD_GOLDEN").is_some()
}

/// Writes `v` when recording; otherwise returns the recorded value.
fn check(name: &str, v: Value) -> Value {
    let path = golden(name);
    if recording() {
        // One line per entry: small files whose diffs show the entry.
        let lines: Vec<String> = match &v {
            Value::Array(a) => a
                .iter()
                .map(|x| serde_json::to_string(x).unwrap())
                .collect(),
            Value::Object(m) => m
                .iter()
                .map(|(k, x)| format!("{}: {}", Value::from(k.as_str()), x))
                .collect(),
            other => vec![other.to_string()],
        };
        let (open, close) = if v.is_object() {
            ("{", "}")
        } else {
            ("[", "]")
        };
        std::fs::write(&path, format!("{open}\n{}\n{close}\n", lines.join(",\n"))).unwrap();
        return v;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The report's fields that do not depend on the machine (everything but
/// the wall time and the real-time factor).
fn stable(mut report: Value) -> Value {
    let m = report.as_object_mut().unwrap();
    m.remove("wall_time_s");
    m.remove("real_time_factor");
    report
}

/// `golden` ⊆ `actual`, every number equal to the bit.
fn assert_contains(what: &str, golden: &Value, actual: &Value) {
    match (golden, actual) {
        (Value::Object(g), Value::Object(a)) => {
            for (k, gv) in g {
                let av = a.get(k).unwrap_or_else(|| panic!("{what}: no field `{k}`"));
                assert_contains(&format!("{what}.{k}"), gv, av);
            }
        }
        (Value::Array(g), Value::Array(a)) => {
            assert_eq!(g.len(), a.len(), "{what}: length");
            for (i, (gv, av)) in g.iter().zip(a).enumerate() {
                assert_contains(&format!("{what}[{i}]"), gv, av);
            }
        }
        (Value::Number(g), Value::Number(a)) => {
            let (g, a) = (g.as_f64().unwrap(), a.as_f64().unwrap());
            assert!(
                g.to_bits() == a.to_bits(),
                "{what}: {a:e} differs from the golden {g:e}"
            );
        }
        _ => assert_eq!(golden, actual, "{what}"),
    }
}

fn v3(v: &delta_dyn::Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn sample_json(s: &Sample) -> Value {
    json!({
        "t": s.t, "q": v3(&s.q), "q_ref": v3(&s.q_ref), "qd": v3(&s.qd), "qd_ref": v3(&s.qd_ref),
        "x": v3(&s.x), "x_ref": v3(&s.x_ref), "tau": v3(&s.tau), "tau_pd": v3(&s.tau_pd),
        "tau_nn": v3(&s.tau_nn), "payload_kg": s.payload_kg, "controller": s.controller,
        "learning": s.learning.map(|l| l.iter().map(|j| json!({
            "q": j.q, "c_e": j.c_e, "c_de": j.c_de, "alpha_ratio": j.alpha_ratio, "f": j.f,
            "guards": serde_json::to_value(j.guards).unwrap(),
        })).collect::<Vec<_>>()),
    })
}

fn edges<T: Clone>(v: &[T]) -> Vec<T> {
    v[..EDGE]
        .iter()
        .chain(&v[v.len() - EDGE..])
        .cloned()
        .collect()
}

#[test]
fn summaries_of_every_preset_and_controller_are_unchanged() {
    let mut all = serde_json::Map::new();
    for sim in Preset::ALL {
        for kind in ControllerKind::ALL {
            let spec = RunSpec {
                controller: kind.default_spec(),
                ..RunSpec::preset(sim)
            };
            let r = spec
                .validate()
                .unwrap()
                .run(&mut NullSink, &Cancel::new())
                .unwrap();
            all.insert(
                format!("{}/{}", sim.name(), kind.name()),
                stable(serde_json::to_value(&r).unwrap()),
            );
        }
    }
    let actual = Value::Object(all);
    let g = check("summaries.json", actual.clone());
    assert_eq!(g.as_object().unwrap().len(), 18);
    assert_contains("summaries", &g, &actual);
}

/// The numeric channels of an MCAP log, per message: topic, log time (ns)
/// and the decoded message. They were JSON when the goldens were recorded
/// and are CDR since: decoded to the same JSON (`delta_log::cdr::to_json`),
/// every number compared to the bit.
fn logged(path: &Path) -> Vec<Value> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| {
            ["/joint_state", "/torque", "/tcp", "/learning"].contains(&m.channel.topic.as_str())
        })
        .map(|m| {
            json!({
                "topic": m.channel.topic,
                "log_time_ns": m.log_time,
                "message": if m.channel.message_encoding == "cdr" {
                    delta_log::cdr::to_json(&m.channel.topic, &m.data).unwrap()
                } else {
                    serde_json::from_slice::<Value>(&m.data).unwrap()
                },
            })
        })
        .collect()
}

#[test]
fn sim3_slit2fnn_samples_and_log_are_unchanged() {
    let run = RunSpec::preset(Preset::Sim3).validate().unwrap();
    let dir = std::env::temp_dir().join(format!("slit2fnn-golden-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sim3.mcap");
    let mut log = delta_log::McapSink::create(&path, delta_log::LogOptions::for_run(&run)).unwrap();
    let mut rec = Recorder::new();
    {
        let mut tee = Tee(vec![&mut rec as &mut dyn Sink, &mut log]);
        run.run(&mut tee, &Cancel::new()).unwrap();
    }
    log.finish().unwrap();
    assert_eq!(rec.samples.len(), 8000);
    let samples = Value::Array(edges(&rec.samples).iter().map(sample_json).collect());
    let g = check("sim3-slit2fnn-samples.json", samples.clone());
    assert_contains("samples", &g, &samples);

    // Four numeric messages per step: the first and last 100 steps.
    let msgs = logged(&path);
    assert_eq!(msgs.len(), 4 * 8000);
    let msgs = Value::Array(edges(
        &msgs
            .chunks(4)
            .map(|c| Value::Array(c.to_vec()))
            .collect::<Vec<_>>(),
    ));
    let g = check("sim3-slit2fnn-mcap.json", msgs.clone());
    assert_contains("mcap", &g, &msgs);
    let _ = std::fs::remove_dir_all(&dir);
}
