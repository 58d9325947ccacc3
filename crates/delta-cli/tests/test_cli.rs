//! End-to-end tests of the `delta-cli` binary.
mod common;

use common::{bin, ok, run, tmp};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A user error: one line on stderr naming the problem, exit code 2, no
/// panic or backtrace.
fn user_error(args: &[&str], needle: &str) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{args:?}: {err}"
    );
    assert!(
        err.contains(needle),
        "{args:?}: expected `{needle}` in: {err}"
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(lines.len() <= 3, "{args:?}: a short message, got: {err}");
}

/// Sends `signal` (`-INT`, `-TERM`, …) to `child` and waits for its end.
fn signal_and_wait(child: std::process::Child, signal: &str) -> Output {
    Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    child.wait_with_output().unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn run_every_trajectory_and_controller() {
    let d = tmp("matrix");
    let wp = d.join("wp.csv");
    std::fs::write(
        &wp,
        "t,x,y,z\n0,0,0,-0.6769\n0.5,0.03,0.02,-0.68\n1,0,0,-0.6769\n",
    )
    .unwrap();
    let wps = format!("waypoints:{}", wp.display());
    for t in [
        "circle",
        "helix",
        "pick-place",
        "pick-place:1.5",
        wps.as_str(),
    ] {
        let out = ok(&[
            "run",
            "--trajectory",
            t,
            "--duration",
            "1s",
            "--controller",
            "pd",
        ]);
        assert!(out.contains("RMSE"), "{t}: {out}");
    }
    for c in [
        "slit2fnn",
        "t1fnn",
        "pd",
        "pid",
        "pd-gravity",
        "computed-torque",
    ] {
        let out = ok(&["run", "--controller", c, "--duration", "500ms"]);
        assert!(out.contains(&format!("controller {c}")), "{c}: {out}");
        assert!(out.contains("wall time"));
    }
}

#[test]
fn summary_fields_equal_the_library_metrics() {
    let d = tmp("summary");
    let s = d.join("run.json");
    ok(&["run", "--preset", "sim1", "--summary", s.to_str().unwrap()]);
    let v = json(&s);
    for f in [
        "scenario",
        "controller",
        "duration_s",
        "dt_s",
        "payload_kg",
        "rmse_joint_rad",
        "rmse_position_m",
        "max_abs_error_joint_rad",
        "takeover_time_s",
        "guard_counts",
        "wall_time_s",
    ] {
        assert!(v.get(f).is_some(), "summary lacks `{f}`: {v}");
    }
    assert_eq!(v["scenario"], "sim1");
    let lib = delta_dyn::sim::RunSpec::preset(delta_dyn::sim::Preset::Sim1)
        .validate()
        .unwrap()
        .run(
            &mut delta_dyn::sim::NullSink,
            &delta_dyn::sim::Cancel::new(),
        )
        .unwrap();
    for j in 0..3 {
        assert_eq!(
            v["rmse_joint_rad"][j].as_f64().unwrap(),
            lib.metrics.rmse.joint_rad[j]
        );
        assert_eq!(
            v["rmse_position_m"][j].as_f64().unwrap(),
            lib.metrics.rmse.position_m[j]
        );
    }
    assert_eq!(v["takeover_time_s"].as_f64(), lib.takeover_time_s);
    // PD has no takeover: null.
    ok(&[
        "run",
        "--controller",
        "pd",
        "--duration",
        "1s",
        "--summary",
        s.to_str().unwrap(),
    ]);
    assert!(json(&s)["takeover_time_s"].is_null());
}

#[test]
fn compare_writes_one_row_per_controller() {
    let d = tmp("compare");
    let (j, c) = (d.join("cmp.json"), d.join("cmp.csv"));
    let out = ok(&[
        "compare",
        "--controllers",
        "pd,computed-torque,slit2fnn",
        "--duration",
        "2s",
        "--json",
        j.to_str().unwrap(),
        "--csv",
        c.to_str().unwrap(),
    ]);
    assert!(
        out.contains("computed-torque") && out.contains("slit2fnn"),
        "{out}"
    );
    assert_eq!(json(&j).as_array().unwrap().len(), 3);
    assert_eq!(std::fs::read_to_string(&c).unwrap().lines().count(), 4);
}

#[test]
fn sweep_reports_failed_runs_in_their_rows() {
    let d = tmp("sweep");
    let out = d.join("rows.csv");
    ok(&[
        "sweep",
        "--controllers",
        "pd,slit2fnn",
        "--payloads",
        "0,2",
        "--kd",
        "5,1e308",
        "--duration",
        "500ms",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 8, "2 controllers x 2 payloads x 2 kd: {text}");
    // A K_D of 1e308 is allowed (≥ 0) and makes each of its runs fail.
    let failed = |r: &&&str| r.contains("the simulation failed");
    assert_eq!(
        rows.iter().filter(failed).count(),
        4,
        "the kd = 1e308 runs fail, saying why: {text}"
    );
    assert!(
        rows.iter()
            .filter(|r| !failed(r))
            .all(|r| r.split(',').nth(10).is_some_and(|v| !v.is_empty()))
    );
    let mc = d.join("mc.jsonl");
    ok(&[
        "sweep",
        "--monte-carlo",
        "6",
        "--payloads",
        "0..5",
        "--friction-scale",
        "0.5..2",
        "--duration",
        "300ms",
        "--out",
        mc.to_str().unwrap(),
    ]);
    let lines = std::fs::read_to_string(&mc).unwrap();
    assert_eq!(lines.lines().count(), 6);
    for l in lines.lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        let p = v["payload_kg"].as_f64().unwrap();
        assert!((0.0..=5.0).contains(&p) && v["error"].is_null(), "{l}");
    }
}

#[test]
fn defaults_are_accepted_back() {
    let d = tmp("defaults");
    let (r, c) = (d.join("robot.toml"), d.join("ctl.toml"));
    ok(&[
        "defaults",
        "--robot-file",
        r.to_str().unwrap(),
        "--controller-file",
        c.to_str().unwrap(),
    ]);
    let printed = ok(&["defaults"]);
    assert!(printed.contains("arm_length_m") && printed.contains("beta"));
    let out = ok(&[
        "run",
        "--duration",
        "1s",
        "--robot",
        r.to_str().unwrap(),
        "--controller-config",
        c.to_str().unwrap(),
    ]);
    let plain = ok(&["run", "--duration", "1s"]);
    let rmse = |s: &str| {
        s.lines()
            .find(|l| l.starts_with("RMSE"))
            .unwrap()
            .to_string()
    };
    assert_eq!(
        rmse(&out),
        rmse(&plain),
        "the defaults files reproduce the defaults"
    );
}

#[test]
fn bad_inputs_give_one_clear_line() {
    let d = tmp("errors");
    let bad_toml = d.join("bad.toml");
    std::fs::write(&bad_toml, "arm_length_m = \"long\"\n").unwrap();
    let invalid = d.join("invalid.toml");
    std::fs::write(&invalid, "arm_length_m = -0.3\n").unwrap();
    let csv = d.join("bad.csv");
    std::fs::write(&csv, "t,x,y,z\n0,0,0,-0.6769\n1,x,0,-0.6\n").unwrap();
    let far = d.join("far.csv");
    std::fs::write(&far, "0,0,0,-0.6769\n1,0.9,0,-0.6769\n").unwrap();
    let csvs = format!("waypoints:{}", csv.display());
    let fars = format!("waypoints:{}", far.display());
    let missing = d.join("no-such-dir").join("run.mcap");
    user_error(
        &["run", "--trajectory", "square"],
        "unknown trajectory `square`",
    );
    user_error(&["run", "--controller", "lqr"], "invalid value 'lqr'");
    user_error(&["run", "--payload", "2lb"], "2lb");
    user_error(&["run", "--payload", "-1kg"], "--payload");
    user_error(&["run", "--duration", "8 parsecs"], "duration");
    user_error(
        &["run", "--robot", "/no/such/robot.toml"],
        "/no/such/robot.toml",
    );
    user_error(
        &["run", "--robot", bad_toml.to_str().unwrap()],
        "arm_length_m",
    );
    user_error(
        &["run", "--robot", invalid.to_str().unwrap()],
        "arm_length_m",
    );
    user_error(&["run", "--trajectory", &csvs], "line 3");
    user_error(&["run", "--trajectory", &fars], "leaves the workspace");
    user_error(
        &["run", "--out", missing.to_str().unwrap()],
        "does not exist",
    );
    user_error(&["inspect", csv.to_str().unwrap()], "not an MCAP file");
    assert!(!missing.exists());
}

#[test]
fn mcap_reads_back_with_its_schemas_and_the_summary_metrics() {
    let d = tmp("mcap");
    let (log, sum) = (d.join("run.mcap"), d.join("run.json"));
    ok(&[
        "run",
        "--duration",
        "2s",
        "--out",
        log.to_str().unwrap(),
        "--summary",
        sum.to_str().unwrap(),
    ]);
    let bytes = std::fs::read(&log).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty(), "chunked");
    let mut counts = std::collections::BTreeMap::<String, (String, String, String, u64)>::new();
    let (mut first, mut last) = (u64::MAX, 0);
    let mut se = [0.0f64; 3];
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let s = m.channel.schema.as_ref().unwrap();
        let e = counts.entry(m.channel.topic.clone()).or_insert((
            s.name.clone(),
            s.encoding.clone(),
            m.channel.message_encoding.clone(),
            0,
        ));
        e.3 += 1;
        first = first.min(m.log_time);
        last = last.max(m.log_time);
        let v: serde_json::Value = if m.channel.message_encoding == "cdr" {
            delta_log::cdr::to_json(&m.channel.topic, &m.data).unwrap()
        } else {
            serde_json::from_slice(&m.data).unwrap()
        };
        if m.channel.topic == "/joint_state" {
            for j in 0..3 {
                se[j] += (v["q_ref"][j].as_f64().unwrap() - v["q"][j].as_f64().unwrap()).powi(2);
            }
        }
        if m.channel.topic == "/robot" {
            assert!(v["entities"][0]["lines"].as_array().unwrap().len() >= 2);
        }
    }
    for (topic, schema, encodings) in [
        (
            "/joint_state",
            "slit2fnn/msg/JointState",
            ("ros2msg", "cdr"),
        ),
        ("/torque", "slit2fnn/msg/Torque", ("ros2msg", "cdr")),
        ("/tcp", "slit2fnn/msg/ToolCentrePoint", ("ros2msg", "cdr")),
        ("/learning", "slit2fnn/msg/Learning", ("ros2msg", "cdr")),
        ("/robot", "foxglove.SceneUpdate", ("jsonschema", "json")),
        ("/tf", "foxglove.FrameTransform", ("jsonschema", "json")),
        (
            "/path/actual",
            "foxglove.PosesInFrame",
            ("jsonschema", "json"),
        ),
    ] {
        let (s, enc, menc, n) = &counts[topic];
        assert_eq!(
            (s.as_str(), (enc.as_str(), menc.as_str())),
            (schema, encodings),
            "{topic}"
        );
        assert!(*n > 0);
    }
    assert_eq!(
        counts["/joint_state"].3, 2000,
        "one message per control step"
    );
    assert_eq!(
        (first, last),
        (0, 1_999_000_000),
        "log time is simulation time"
    );
    let v = json(&sum);
    for j in 0..3 {
        let r = (se[j] / 2000.0).sqrt();
        assert!(
            (r - v["rmse_joint_rad"][j].as_f64().unwrap()).abs() < 1e-12,
            "joint {j}: {r} vs {}",
            v["rmse_joint_rad"][j]
        );
    }
    let meta = &summary.metadata_indexes;
    assert_eq!(meta.len(), 1);
    let m = mcap::read::metadata(&bytes, &meta[0]).unwrap();
    assert!(m.metadata.contains_key("spec") && m.metadata.contains_key("command_line"));
    // inspect recomputes the same metrics, and --log-rate decimates.
    let ins = ok(&["inspect", log.to_str().unwrap(), "--json"]);
    let iv: serde_json::Value = serde_json::from_str(&ins).unwrap();
    assert!(
        (iv["rmse_joint_rad"][0].as_f64().unwrap() - v["rmse_joint_rad"][0].as_f64().unwrap())
            .abs()
            < 1e-12
    );
    let slow = d.join("slow.mcap");
    ok(&[
        "run",
        "--duration",
        "2s",
        "--log-rate",
        "100",
        "--out",
        slow.to_str().unwrap(),
    ]);
    let iv: serde_json::Value =
        serde_json::from_str(&ok(&["inspect", slow.to_str().unwrap(), "--json"])).unwrap();
    assert_eq!(iv["channels"]["/joint_state"][1], 200);
}

/// The temporary file in `d` whose name starts with `prefix` (its random
/// rest unknown to the test, as to anyone else).
fn partial_file(d: &Path, prefix: &str) -> Option<PathBuf> {
    std::fs::read_dir(d)
        .ok()?
        .filter_map(|e| e.ok())
        .find(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
}

/// Waits (at most a minute) until that temporary file holds `bytes`:
/// `what` (the run, the sweep) is writing.
fn wait_for_partial(d: &Path, prefix: &str, bytes: u64, what: &str) {
    let t0 = std::time::Instant::now();
    while partial_file(d, prefix)
        .and_then(|p| std::fs::metadata(p).ok())
        .map_or(0, |m| m.len())
        < bytes
    {
        assert!(t0.elapsed().as_secs() < 60, "{what} never started writing");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

#[cfg(unix)]
#[test]
fn an_interrupted_log_is_never_corrupt() {
    let d = tmp("kill");
    for (signal, name) in [
        ("-KILL", "killed.mcap"),
        ("-INT", "interrupted.mcap"),
        ("-TERM", "terminated.mcap"),
        ("-HUP", "hungup.mcap"),
    ] {
        let log = d.join(name);
        let child = bin()
            .args(["run", "--duration", "600s", "--out", log.to_str().unwrap()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the run is writing its (temporary) log.
        let stem = name.trim_end_matches(".mcap");
        let prefix = format!(".{stem}.partial-");
        wait_for_partial(&d, &prefix, 100_000, "the run");
        let out = signal_and_wait(child, signal);
        let err = String::from_utf8_lossy(&out.stderr);
        if signal == "-KILL" {
            assert!(
                !log.exists(),
                "a killed run leaves nothing at the requested path"
            );
        } else {
            assert_eq!(out.status.code(), Some(130), "{err}");
            assert!(err.contains("valid log"), "{err}");
            let bytes = std::fs::read(&log).unwrap();
            let n = mcap::MessageStream::new(&bytes)
                .unwrap()
                .collect::<Result<Vec<_>, _>>()
                .unwrap()
                .len();
            assert!(
                n > 0 && mcap::Summary::read(&bytes).unwrap().is_some(),
                "a complete, readable file"
            );
            assert!(
                partial_file(&d, &prefix).is_none(),
                "{signal}: the temporary file is gone"
            );
        }
    }
}

/// Class 7 of the hostile-input issue: a sweep interrupted by any catchable
/// signal ends with its rows so far and no temporary file.
#[cfg(unix)]
#[test]
fn an_interrupted_sweep_leaves_its_rows_and_no_temporary_file() {
    for signal in ["-INT", "-TERM", "-HUP"] {
        let d = tmp(&format!("sweep{signal}"));
        let out = d.join("mc.csv");
        let child = bin()
            .args([
                "sweep",
                "--preset",
                "sim1",
                "--monte-carlo",
                "100000",
                "--out",
                out.to_str().unwrap(),
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_partial(&d, ".mc.partial-", 2_000, "the sweep");
        let o = signal_and_wait(child, signal);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{signal}: {err}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.lines().count() > 1, "{signal}: the rows done are kept");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            names.len(),
            2,
            "{signal}: only the output and its record remain: {names:?}"
        );
        let record = std::fs::read_to_string(d.join("mc.csv.sweep.json")).unwrap();
        assert!(record.contains(r#""state":"interrupted""#), "{record}");
    }
}

/// Class 2 of the hostile-input issue (round three): one writer per rows
/// file. A second sweep onto a rows file another sweep is writing is
/// refused before any run (exit 2), naming the first; a link planted at
/// the record is not followed.
#[cfg(unix)]
#[test]
fn a_second_sweep_onto_the_same_rows_file_is_refused_naming_the_first() {
    let d = tmp("sweep-lock");
    let out = d.join("rows.csv");
    let first = bin()
        .args(["sweep", "--preset", "sim1", "--monte-carlo", "100000"])
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let record = d.join("rows.csv.sweep.json");
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(&record).is_ok_and(|r| r.contains(r#""running""#)) {
        assert!(t0.elapsed().as_secs() < 60, "the sweep never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = run(&[
        "sweep",
        "--preset",
        "sim1",
        "--duration",
        "0.2s",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    let pid = first.id();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("another sweep (process {pid}, delta-cli sweep")),
        "{err}"
    );
    assert!(!err.contains("run 0"), "refused before any run: {err}");
    let o = signal_and_wait(first, "-INT");
    assert_eq!(o.status.code(), Some(130));
    // The first one's rows are its own.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines()
            .skip(1)
            .all(|l| l.contains(",slit2fnn,") || l.contains(",pd,"))
    );
    // A planted link at a new output's record.
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    std::os::unix::fs::symlink(&victim, d.join("new.csv.sweep.json")).unwrap();
    let o = run(&[
        "sweep",
        "--preset",
        "sim1",
        "--duration",
        "0.2s",
        "--out",
        d.join("new.csv").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sweep record"), "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(!d.join("new.csv").exists());
}

#[test]
fn reproduce_prints_the_tables_and_writes_logs_and_figures() {
    // The folder is created, as `reproduce --out repro/` on a fresh clone
    // needs.
    let d = tmp("reproduce").join("repro");
    let out = ok(&["reproduce", "--out", d.to_str().unwrap()]);
    assert!(
        out.contains("pd (paper)")
            && out.contains("improvement (paper)")
            && out.contains("takeover"),
        "{out}"
    );
    for f in [
        "sim1-pd.mcap",
        "sim1-slit2fnn.mcap",
        "sim2-pd+slit2fnn.mcap",
        "sim3-slit2fnn.mcap",
        "sim3-pd/joint_errors.png",
        "sim2-pd+slit2fnn/tau_nn.png",
        "sim1-slit2fnn/membership_functions.png",
        "sim3-slit2fnn/membership_functions.png",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    assert!(
        !d.join("sim1-pd/membership_functions.png").exists(),
        "PD learns nothing"
    );
    let rotated = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/reproduction/robot-paper-orientation.toml"
    );
    let r: serde_json::Value =
        serde_json::from_str(&ok(&["reproduce", "--json", "--robot", rotated])).unwrap();
    let pd = &r[0]["pd"]["ours"]["rmse_joint_rad"];
    assert!(
        pd[0].as_f64() > pd[2].as_f64() && pd[2].as_f64() > pd[1].as_f64(),
        "the paper's pattern j1 > j3 > j2: {pd}"
    );
    let v: serde_json::Value = serde_json::from_str(&ok(&["reproduce", "--json"])).unwrap();
    let sims = v.as_array().unwrap();
    assert_eq!(sims.len(), 3);
    assert!(
        sims[0]["slit2fnn"]["ours"]["rmse_joint_rad"]
            .as_array()
            .unwrap()
            .len()
            == 3
    );
    assert!(sims[0]["slit2fnn"]["paper"]["rmse_joint_rad"][0].as_f64() == Some(0.0077));
    assert!(sims[0]["slit2fnn"]["takeover_time_s"].as_f64().is_some());
}

/// The report fields that do not depend on the machine.
fn numbers(path: &Path) -> serde_json::Value {
    let mut v = json(path);
    let m = v.as_object_mut().unwrap();
    m.remove("wall_time_s");
    m.remove("real_time_factor");
    v
}

#[test]
fn every_preset_from_the_cli_equals_the_library() {
    let d = tmp("presets");
    for p in delta_dyn::sim::Preset::ALL {
        let s = d.join(format!("{}.json", p.name()));
        ok(&[
            "run",
            "--preset",
            p.name(),
            "--summary",
            s.to_str().unwrap(),
        ]);
        let lib = delta_dyn::sim::RunSpec::preset(p)
            .validate()
            .unwrap()
            .run(
                &mut delta_dyn::sim::NullSink,
                &delta_dyn::sim::Cancel::new(),
            )
            .unwrap();
        let mut want = serde_json::to_value(&lib).unwrap();
        let m = want.as_object_mut().unwrap();
        m.remove("wall_time_s");
        m.remove("real_time_factor");
        assert_eq!(numbers(&s), want, "{}", p.name());
    }
}

#[test]
fn a_log_replays_bit_for_bit_with_spec_from() {
    let d = tmp("replay");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    let (sa, sb) = (d.join("a.json"), d.join("b.json"));
    ok(&[
        "run",
        "--preset",
        "sim3",
        "--controller",
        "t1fnn",
        "--noise",
        "1e-4",
        "--seed",
        "5",
        "--duration",
        "3s",
        "--payload-at",
        "2s",
        "--beta",
        "3",
        "--out",
        a.to_str().unwrap(),
        "--summary",
        sa.to_str().unwrap(),
    ]);
    ok(&[
        "run",
        "--spec-from",
        a.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--summary",
        sb.to_str().unwrap(),
    ]);
    assert_eq!(numbers(&sa), numbers(&sb));
    assert_eq!(json(&sa)["controller"], "t1fnn");
    let msgs = |p: &Path| {
        let bytes = std::fs::read(p).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.channel.topic.clone(), m.log_time, m.data.to_vec())
            })
            .collect::<Vec<_>>()
    };
    let (ma, mb) = (msgs(&a), msgs(&b));
    assert!(ma.len() > 12_000 && ma == mb, "every logged sample equal");
    // Flags on top of a replay override it.
    let c = d.join("c.json");
    ok(&[
        "run",
        "--spec-from",
        a.to_str().unwrap(),
        "--duration",
        "1s",
        "--summary",
        c.to_str().unwrap(),
    ]);
    assert_eq!(json(&c)["duration_s"], 1.0);
}

#[test]
fn run_files_from_flags_and_defaults_run_the_same() {
    let d = tmp("specs");
    let spec = d.join("run.toml");
    let text = ok(&[
        "run",
        "--preset",
        "sim1",
        "--controller",
        "pid",
        "--kp",
        "90",
        "--print-spec",
    ]);
    assert!(
        text.contains("kind = \"pid\"") && text.contains("kp = 90.0"),
        "{text}"
    );
    std::fs::write(&spec, &text).unwrap();
    let (x, y) = (d.join("x.json"), d.join("y.json"));
    ok(&[
        "run",
        "--spec",
        spec.to_str().unwrap(),
        "--summary",
        x.to_str().unwrap(),
    ]);
    ok(&[
        "run",
        "--preset",
        "sim1",
        "--controller",
        "pid",
        "--kp",
        "90",
        "--summary",
        y.to_str().unwrap(),
    ]);
    assert_eq!(numbers(&x), numbers(&y));
    // `defaults --spec-file` writes a description `run --spec` accepts, equal
    // to the run with no options.
    let dflt = d.join("default.toml");
    ok(&["defaults", "--spec-file", dflt.to_str().unwrap()]);
    let (p, q) = (d.join("p.json"), d.join("q.json"));
    ok(&[
        "run",
        "--spec",
        dflt.to_str().unwrap(),
        "--duration",
        "1s",
        "--summary",
        p.to_str().unwrap(),
    ]);
    ok(&["run", "--duration", "1s", "--summary", q.to_str().unwrap()]);
    assert_eq!(numbers(&p), numbers(&q));
    user_error(
        &["run", "--preset", "sim1", "--spec", dflt.to_str().unwrap()],
        "cannot be used",
    );
    user_error(&["run", "--spec", "/no/such/run.toml"], "/no/such/run.toml");
    // A description run with a Python controller names it but cannot hold
    // it: refused as input, before the run.
    let ext = d.join("external.toml");
    std::fs::write(&ext, "[controller]\nkind = \"external\"\n").unwrap();
    user_error(
        &["run", "--spec", ext.to_str().unwrap()],
        "caller's own controller",
    );
    assert_eq!(
        run(&["run", "--spec", ext.to_str().unwrap()]).status.code(),
        Some(2)
    );
    ok(&[
        "run",
        "--spec",
        ext.to_str().unwrap(),
        "--controller",
        "pd",
        "--duration",
        "0.1s",
    ]);
}

#[test]
fn flags_are_independent_of_the_trajectory() {
    let d = tmp("flags");
    let s = d.join("s.json");
    // No sim 3 payload slips into a circle.
    ok(&[
        "run",
        "--trajectory",
        "circle",
        "--duration",
        "1s",
        "--summary",
        s.to_str().unwrap(),
    ]);
    assert_eq!(json(&s)["payload_kg"], 0.0);
    assert_eq!(json(&s)["scenario"], "circle");
    // --kp, --kd, --beta reach the controller: another result.
    let t = d.join("t.json");
    ok(&[
        "run",
        "--trajectory",
        "circle",
        "--duration",
        "1s",
        "--beta",
        "4",
        "--kp",
        "100",
        "--kd",
        "6",
        "--summary",
        t.to_str().unwrap(),
    ]);
    assert_ne!(json(&s)["rmse_joint_rad"], json(&t)["rmse_joint_rad"]);
    user_error(&["run", "--controller", "pd", "--beta", "4"], "beta");
    user_error(&["run", "--beta", "0"], "beta");
    let out = ok(&[
        "compare",
        "--preset",
        "sim1",
        "--duration",
        "1s",
        "--controllers",
        "pd,slit2fnn",
        "--kp",
        "100",
    ]);
    assert!(out.contains("pd") && out.contains("slit2fnn"), "{out}");
    // Bad input is exit code 2, for compare too.
    assert_eq!(run(&["run", "--duration", "-1s"]).status.code(), Some(2));
    assert_eq!(run(&["compare", "--dt", "0s"]).status.code(), Some(2));
    user_error(&["run", "--duration", "-1s"], "--duration");
}

#[test]
fn export_writes_the_library_model_for_the_given_robot_and_payload() {
    let d = tmp("export");
    let robot = d.join("robot.toml");
    std::fs::write(&robot, "arm_length_m = 0.32\nplatform_mass_kg = 0.8\n").unwrap();
    let xml = d.join("robot.xml");
    let (x, r) = (xml.to_str().unwrap(), robot.to_str().unwrap());
    ok(&["export", "--mjcf", x, "--robot", r, "--payload", "500g"]);
    let params = delta_dyn::model::DeltaParams::from_toml_file(&robot).unwrap();
    let want = delta_dyn::model::Delta::new(params)
        .unwrap()
        .to_mjcf(0.5)
        .unwrap();
    assert_eq!(std::fs::read_to_string(&xml).unwrap(), want);
    // The robot file and the payload are what the model holds.
    assert!(want.contains(r#"fromto="0 0 0 0.32 0 0""#), "{want}");
    assert!(want.contains(r#"<body name="payload"><inertial pos="0 0 0" mass="0.5""#));
    // The default robot without payload has no payload body.
    ok(&["export", "--mjcf", x]);
    let plain = std::fs::read_to_string(&xml).unwrap();
    assert!(!plain.contains("payload\""), "{plain}");
    user_error(
        &["export", "--mjcf", x, "--payload", "-1kg"],
        "set by --payload",
    );
    user_error(&["export", "--mjcf", d.to_str().unwrap()], "folder");
    // A failed export left the last good file.
    assert_eq!(std::fs::read_to_string(&xml).unwrap(), plain);
}

#[test]
fn retrofit_names_the_flag_of_a_bad_value() {
    user_error(
        &["retrofit", "--encoder-counts", "1"],
        "(set by --encoder-counts)",
    );
    user_error(&["retrofit", "--delay", "5000"], "(set by --delay)");
    user_error(
        &["retrofit", "--out", "never-made", "--log-rate", "5000"],
        "(set by --log-rate)",
    );
    user_error(
        &["retrofit", "--limit-fraction", "2"],
        "(set by --limit-fraction)",
    );
}

#[test]
fn an_interrupted_reproduce_leaves_complete_files_only() {
    // Each signal once the first log is on disk: exit 130, every log left
    // opens, no temporary file anywhere in the folder.
    for signal in ["-INT", "-TERM", "-HUP"] {
        let d = tmp(&format!("reproduce{signal}")).join("repro");
        let child = bin()
            .args(["reproduce", "--out", d.to_str().unwrap()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        let any_log = |d: &Path| {
            std::fs::read_dir(d).is_ok_and(|r| {
                r.flatten()
                    .any(|e| e.file_name().to_string_lossy().ends_with(".mcap"))
            })
        };
        while !any_log(&d) {
            assert!(t0.elapsed().as_secs() < 120, "reproduce never wrote a log");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let o = signal_and_wait(child, signal);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{signal}: {err}");
        let mut stack = vec![d.clone()];
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(&dir).unwrap().flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                assert!(
                    !name.starts_with('.'),
                    "{signal}: a temporary file {name} in {}",
                    dir.display()
                );
                if e.file_type().unwrap().is_dir() {
                    stack.push(e.path());
                } else if name.ends_with(".mcap") {
                    let ins = run(&["inspect", e.path().to_str().unwrap()]);
                    assert!(
                        ins.status.success(),
                        "{signal}: {name}: {}",
                        String::from_utf8_lossy(&ins.stderr)
                    );
                }
            }
        }
    }
}

/// Class 3 of the hostile-input issue (round three): an output on a file
/// the command reads, or on a figure's name in the plots folder, is
/// refused before the run (exit 2), naming both; the file is unchanged.
/// Class 9: a reproduction whose folder holds a file where a later run's
/// output goes is refused before its first run.
#[test]
fn an_output_that_lands_on_an_input_is_refused_before_the_run() {
    let d = tmp("onto");
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    std::fs::write(d.join("w.csv"), "t,x,y,z\n0,0,0,-0.85\n1,0.01,0,-0.85\n").unwrap();
    ok(&["defaults", "--spec-file", &p("run.toml")]);
    ok(&["defaults", "--robot-file", &p("robot.toml")]);
    ok(&["run", "--duration", "0.2s", "--out", &p("log.mcap")]);
    let cases: Vec<(Vec<String>, &str, &str)> = vec![
        (
            vec![
                "run".into(),
                "--spec".into(),
                p("run.toml"),
                "--summary".into(),
                p("./run.toml"),
            ],
            "run.toml",
            "(--spec, spec=)",
        ),
        (
            vec![
                "run".into(),
                "--spec-from".into(),
                p("log.mcap"),
                "--out".into(),
                p("log.mcap"),
            ],
            "log.mcap",
            "(--spec-from)",
        ),
        (
            vec![
                "run".into(),
                "--trajectory".into(),
                format!("waypoints:{}", p("w.csv")),
                "--duration".into(),
                "0.5s".into(),
                "--summary".into(),
                p("w.csv"),
            ],
            "w.csv",
            "(--trajectory, trajectory=)",
        ),
        (
            vec![
                "export".into(),
                "--robot".into(),
                p("robot.toml"),
                "--mjcf".into(),
                p("robot.toml"),
            ],
            "robot.toml",
            "(--robot)",
        ),
        (
            vec![
                "compare".into(),
                "--spec".into(),
                p("run.toml"),
                "--json".into(),
                p("run.toml"),
            ],
            "run.toml",
            "(--spec, spec=)",
        ),
        (
            vec![
                "sweep".into(),
                "--spec".into(),
                p("run.toml"),
                "--out".into(),
                p("run.toml"),
            ],
            "run.toml",
            "(--spec, spec=)",
        ),
    ];
    for (args, file, by) in cases {
        let before = std::fs::read(d.join(file)).unwrap();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(&format!("is read by this run {by}")),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert_eq!(std::fs::read(d.join(file)).unwrap(), before, "{args:?}");
    }
    // A summary inside the plots folder under a figure's name.
    let o = run(&[
        "run",
        "--duration",
        "0.2s",
        "--plots",
        &p("figs"),
        "--summary",
        &p("figs/tau_pd.png"),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("a figure of the plots folder"), "{err}");
    // A file where the last run's figures go: nothing is run.
    let r = d.join("repro");
    std::fs::create_dir_all(&r).unwrap();
    std::fs::write(r.join("sim3-slit2fnn"), "mine").unwrap();
    let t0 = std::time::Instant::now();
    let o = run(&["reproduce", "--out", r.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sim3-slit2fnn"), "{err}");
    assert!(!r.join("sim1-pd.mcap").exists(), "no run started");
    assert!(t0.elapsed().as_secs() < 20);
    assert_eq!(
        std::fs::read_to_string(r.join("sim3-slit2fnn")).unwrap(),
        "mine"
    );
}

/// Class 8 of the hostile-input issue (round three): text from a file (a
/// run's name, a crafted log's topic and schema names) reaches the
/// terminal with its control characters escaped.
#[test]
fn text_from_files_reaches_the_terminal_escaped() {
    let d = tmp("escape");
    let evil = "evil\u{1b}]0;pwned\u{7}\u{1b}[2J";
    let spec = d.join("run.toml");
    ok(&["defaults", "--spec-file", spec.to_str().unwrap()]);
    let text = std::fs::read_to_string(&spec).unwrap();
    let name = format!("name = {}\n", toml_string(evil));
    std::fs::write(&spec, format!("{name}{text}")).unwrap();
    let out = ok(&["run", "--spec", spec.to_str().unwrap()]);
    assert!(!out.contains('\u{1b}') && !out.contains('\u{7}'), "{out:?}");
    assert!(out.contains(r"evil\u{1b}]0;pwned\u{7}"), "{out}");
    // A log whose topic and schema names carry escape sequences.
    let log = d.join("crafted.mcap");
    {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&log).unwrap(),
        ))
        .unwrap();
        let schema = w.add_schema(evil, "jsonschema", b"{}").unwrap();
        let ch = w
            .add_channel(schema, &format!("/{evil}"), "json", &Default::default())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            },
            b"{}",
        )
        .unwrap();
        w.finish().unwrap();
    }
    let o = run(&["inspect", log.to_str().unwrap()]);
    for s in [&o.stdout, &o.stderr] {
        let s = String::from_utf8_lossy(s);
        assert!(!s.contains('\u{1b}') && !s.contains('\u{7}'), "{s:?}");
    }
}

/// A TOML basic string of `s`, control characters as `\uXXXX`.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        if c.is_control() {
            out.push_str(&format!("\\u{:04X}", c as u32));
        } else {
            out.push(c);
        }
    }
    out.push('"');
    out
}

/// Class 6 of the hostile-input issue (round three): a Monte Carlo of ten
/// million runs is made as the sweep goes, not held (it runs under a
/// 1.5 GB address-space limit, where expanding it first aborted), and
/// `--emit-specs` refuses what its folder cannot hold, before writing.
/// Class 7: the first Ctrl-C stops `--emit-specs` and leaves nothing.
#[cfg(unix)]
#[test]
fn sizes_one_flag_can_blow_up_are_streamed_or_refused_up_front() {
    let d = tmp("sizes");
    let out = d.join("mc.csv");
    let child = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 1500000 && exec {} sweep --preset sim1 --monte-carlo 10000000 --out {}",
            env!("CARGO_BIN_EXE_delta-cli"),
            out.display()
        ))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_partial(&d, ".mc.partial-", 2_000, "the sweep");
    let o = signal_and_wait(child, "-INT");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("of 10000000 runs done"), "{err}");
    // More than a RAM-backed folder can hold: refused with the estimate.
    let shm = Path::new("/dev/shm");
    if shm.is_dir() {
        let big = shm.join(format!("delta-cli-test-{}-big.jsonl", std::process::id()));
        let t0 = std::time::Instant::now();
        let o = run(&[
            "sweep",
            "--preset",
            "sim1",
            "--monte-carlo",
            "100000000",
            "--emit-specs",
            big.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("would take about") && err.contains("free"),
            "{err}"
        );
        assert!(t0.elapsed().as_secs() < 10 && !big.exists());
    }
    // Ctrl-C while the run descriptions are written.
    let specs = d.join("specs.jsonl");
    let child = bin()
        .args([
            "sweep",
            "--preset",
            "sim1",
            "--monte-carlo",
            "1000000",
            "--emit-specs",
        ])
        .arg(&specs)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_partial(&d, ".specs.partial-", 100_000, "the emit");
    let o = signal_and_wait(child, "-INT");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("nothing written to"), "{err}");
    assert!(!specs.exists() && partial_file(&d, ".specs.partial-").is_none());
}

/// Class 13 of the hostile-input issue (round three): a write that fails
/// on a full device is a system failure (exit 1), not bad input.
#[cfg(target_os = "linux")]
#[test]
fn a_full_device_is_a_system_failure() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    for args in [
        &["export", "--mjcf", "/dev/full"][..],
        &["sweep", "--preset", "sim1", "--emit-specs", "/dev/full"],
        &["defaults", "--spec-file", "/dev/full"],
    ] {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("/dev/full"), "{args:?}: {err}");
    }
}

/// Class 9 of the hostile-input issue (round three): what a run would
/// refuse once started is refused before it, naming the option: a control
/// period longer than the controllers take, a description whose
/// trajectory is a Python function (from a Python run's log) in a sweep.
#[test]
fn late_checks_come_before_the_run_and_name_the_option() {
    let o = run(&["run", "--dt", "2s", "--duration", "10s"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("the controllers' longest step (set by --dt)"),
        "{err}"
    );
    let d = tmp("late");
    let spec = d.join("python.toml");
    let text = String::from_utf8(run(&["run", "--print-spec"]).stdout).unwrap();
    let text = text.replacen(
        "[trajectory]\nkind = \"helix\"",
        "[trajectory]\nkind = \"external\"",
        1,
    );
    assert!(text.contains("kind = \"external\""));
    std::fs::write(&spec, text).unwrap();
    for extra in [&[][..], &["--controllers", "pd"]] {
        let out = d.join("rows.csv");
        let mut args = vec![
            "sweep",
            "--spec",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("the caller's own trajectory"), "{err}");
        assert!(!out.exists(), "no run started");
    }
}

/// Class 12 of the hostile-input issue (round three): errors name the
/// input. A value out of range in a run file names the file; a log with
/// two `run` records is refused, not read for the last; a run file with a
/// byte-order mark is read.
#[test]
fn errors_name_the_file_a_bad_value_came_from() {
    let d = tmp("named");
    let spec = d.join("run.toml");
    let text = String::from_utf8(run(&["run", "--print-spec"]).stdout).unwrap();
    let bad = text.replacen("dt_s = 0.001", "dt_s = 3.0", 1);
    assert_ne!(bad, text);
    std::fs::write(&spec, bad).unwrap();
    let o = run(&["run", "--spec", spec.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "(in the description read from {})",
            spec.display()
        )),
        "{err}"
    );
    // A JSON run file saved with a byte-order mark.
    let json = d.join("run.json");
    let text = String::from_utf8(run(&["run", "--print-spec"]).stdout).unwrap();
    std::fs::write(&spec, &text).unwrap();
    ok(&["defaults", "--spec-file", spec.to_str().unwrap()]);
    let log = d.join("one.mcap");
    ok(&["run", "--duration", "0.2s", "--out", log.to_str().unwrap()]);
    let spec_json = {
        let o = run(&["inspect", "--json", log.to_str().unwrap()]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["metadata"]["run.spec"].as_str().unwrap().to_string()
    };
    std::fs::write(&json, format!("\u{feff}{spec_json}")).unwrap();
    ok(&["run", "--spec", json.to_str().unwrap()]);
    // A log with two `run` records.
    let two = d.join("two.mcap");
    {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&two).unwrap(),
        ))
        .unwrap();
        for s in [spec_json.clone(), spec_json.replace("0.001", "0.002")] {
            w.write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata: [("spec".to_string(), s)].into(),
            })
            .unwrap();
        }
        w.finish().unwrap();
    }
    let o = run(&["run", "--spec-from", two.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("two metadata records are named \"run\""),
        "{err}"
    );
}
