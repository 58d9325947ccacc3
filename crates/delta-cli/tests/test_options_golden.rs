//! Every run option's meaning, as the command line gives it: the run
//! description (`run --print-spec`), the runs of a sweep (`sweep
//! --emit-specs`) or the one-line error and exit code of each argument
//! list below, against `tests/golden/options.json`, recorded from the
//! code before the options were declared in one table. A redesign of how
//! options are read must leave every entry as it was.
//!
//! `SLIT2FNN_RECORD_GOLDEN=1` records the file again; re-record only in a
//! commit that says which meaning changed and why.
mod common;

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/options.json")
}

/// The argument lists, `{dir}` standing for the test's folder (which
/// holds `robot.toml`, `ctl.toml`, `run.toml` and `points.csv`). A `run`
/// prints its description (`--print-spec`), but one marked `!` is run:
/// its checks come before the run.
const CASES: &[&str] = &[
    "run",
    "run --preset sim1",
    "run --preset sim2",
    "run --preset sim3",
    "run --preset sim3 --controller pd --kp 100",
    "run --preset sim3 --controller pd --kp 100 --kd 6",
    "run --trajectory helix --payload 2kg --payload-at 4s",
    "run --trajectory circle",
    "run --trajectory pick-place",
    "run --trajectory pick-place:1.5s",
    "run --trajectory pick-place:2",
    "run --trajectory waypoints:{dir}/points.csv",
    "run --payload 500g",
    "run --payload 2 --payload-at 0s",
    "run --preset sim3 --payload 3kg",
    "run --preset sim3 --payload-at 2s",
    "run --preset sim3 --payload 0kg",
    "run --duration 2s --dt 500us --substeps 3",
    "run --duration 1500ms --dt 2ms",
    "run --preset sim2 --switch-at 4s",
    "run --switch-at 1s",
    "run --noise 1e-4 --seed 7",
    "run --noise 0",
    "run --seed 18446744073709551615",
    "run --name mine",
    "run --preset sim1 --name mine",
    "run --controller slit2fnn --beta 4 --kp 100 --kd 6",
    "run --controller t1fnn --beta 3 --kd 4",
    "run --controller pid --kp 90",
    "run --controller pd-gravity --kd 7",
    "run --controller computed-torque",
    "run --controller none",
    "run --controller-config {dir}/ctl.toml",
    "run --controller pid --controller-config {dir}/ctl.toml",
    "run --controller-config {dir}/ctl.toml --kp 111",
    "run --robot {dir}/robot.toml",
    "run --spec {dir}/run.toml",
    "run --spec {dir}/run.toml --beta 2 --duration 3s",
    "run --torque-limit 7Nm",
    "run --torque-limit 7 --slew 2000Nm/s --encoder-counts 16384 --delay 2",
    "run --no-saturation-report",
    "run --delay 1 --no-saturation-report",
    "run --drive pd",
    "run --drive pid --drive-ticks 4 --drive-kp 90 --drive-kd 6",
    "run --drive pd-gravity --controller none",
    "run --drive computed-torque",
    "run --drive-kp 50",
    "run --drive-ticks 2",
    "run --preset sim3 --drive pd --torque-limit 7Nm --encoder-counts 16384 --delay 1",
    "run --preset sim2 --drive pd",
    "run --drive pid --drive-ki 40",
    "run --drive pid --drive-kp 90 --drive-ki 40 --drive-kd 6",
    "run --friction-scale 2 --mass-scale 1.25",
    "run --controller computed-torque --mass-scale 1.25",
    // Bad input, run (not printed): exit code 2 and one line naming the flag.
    "!run --dt 0",
    "!run --dt 2s",
    "!run --duration -1s",
    "!run --duration 0",
    "!run --payload -1kg",
    "!run --payload 1lb",
    "!run --payload-at 9s",
    "!run --preset sim3 --duration 2s",
    "!run --preset sim3 --payload-at -1s",
    "!run --switch-at 20s",
    "!run --switch-at -1s",
    "!run --substeps 0",
    "!run --substeps 1001",
    "!run --substeps x",
    "!run --duration 1000000s --dt 1us",
    "!run --noise -1",
    "!run --noise nan",
    "!run --seed -1",
    "!run --torque-limit -1",
    "!run --torque-limit 0Nm",
    "!run --slew 0",
    "!run --encoder-counts 1",
    "!run --encoder-counts 2000000000",
    "!run --delay 2000",
    "!run --drive-ticks 0",
    "!run --drive-ticks 101",
    "!run --drive computed-torque --drive-kp 3",
    "!run --drive-ki 40",
    "!run --drive pid --drive-ki -1",
    "!run --mass-scale 0",
    "!run --drive slit2fnn",
    "!run --drive none",
    "!run --controller computed-torque --kp 5",
    "!run --controller pd --beta 2",
    "!run --controller nope",
    "!run --kp -1",
    "!run --controller pd --kd nan",
    "!run --beta -2",
    "!run --trajectory bogus",
    "!run --trajectory pick-place:0.001",
    "!run --trajectory pick-place:x",
    "!run --trajectory waypoints:{dir}/missing.csv",
    "!run --robot {dir}/missing.toml",
    "!run --spec {dir}/missing.toml",
    "!run --preset sim1 --spec {dir}/run.toml",
    "!run --preset sim4",
    // Sweeps: the runs they expand to.
    "sweep --preset sim1 --controllers pd,slit2fnn --payloads 0,2 --noise-std 0,1e-4 --kp 80,100",
    "sweep --preset sim3 --monte-carlo 3 --payloads 0..5 --friction-scale 0.5..2 --mass-scale 0.8..1.2 --noise-std 0..1e-4 --beta 1..3 --kd 4..6",
    "sweep --preset sim3 --controllers pd-gravity,computed-torque --mass-scale 0.8,1.2 --friction-scale 2",
    "sweep --controllers t1fnn --beta 2,3 --seed 9 --duration 1s",
    "sweep --preset sim1 --monte-carlo 2 --kp 50..150 --payloads 1,2,3",
    "sweep --controllers pd --payloads 0..5",
    "sweep --controllers pd --payloads -1,2",
    "sweep --controllers pd --friction-scale 0,1",
    "sweep --controllers pd --monte-carlo 0 --payloads 0..1",
    "sweep --controllers pd,slit2fnn --beta 1,2",
];

/// The test's input files, written the same way at recording and at
/// checking.
fn inputs(dir: &Path) {
    std::fs::write(
        dir.join("robot.toml"),
        "arm_mass_kg = 1.2\nplatform_mass_kg = 0.9\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("ctl.toml"),
        "[pd]\nkp = 90.0\nkd = 5.5\n[pid]\nki = 40.0\n[network.it2fnn]\nbeta = 2.5\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("points.csv"),
        "t,x,y,z\n0,0,0,-0.6769\n1,0.05,0,-0.7\n2,0,0.05,-0.7\n",
    )
    .unwrap();
    let spec = common::ok(&["run", "--preset", "sim3", "--beta", "3", "--print-spec"]);
    std::fs::write(dir.join("run.toml"), spec).unwrap();
}

/// What the command does with `case`: its description, runs or error.
fn outcome(dir: &Path, case: &str) -> Value {
    let d = dir.display().to_string();
    let checked = case.starts_with('!');
    let mut args: Vec<String> = case
        .trim_start_matches('!')
        .split_whitespace()
        .map(|a| a.replace("{dir}", &d))
        .collect();
    let sweep = args[0] == "sweep";
    let emitted = dir.join("runs.jsonl");
    let _ = std::fs::remove_file(&emitted);
    if sweep {
        args.extend(["--emit-specs".into(), emitted.display().to_string()]);
    } else if !checked {
        args.push("--print-spec".into());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = common::run(&args);
    let code = o.status.code().unwrap_or(-1);
    let stderr = String::from_utf8_lossy(&o.stderr).replace(&d, "{dir}");
    if code != 0 {
        // clap's usage lines follow its one error line: the first line
        // is the message.
        let first = stderr.lines().next().unwrap_or_default().to_string();
        return json!({ "code": code, "error": first });
    }
    if checked {
        // A case that is not refused runs: its table is not recorded.
        return json!({ "code": 0 });
    }
    if sweep {
        let text = std::fs::read_to_string(&emitted).unwrap();
        let runs: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(&l.replace(&d, "{dir}")).unwrap())
            .collect();
        json!({ "code": 0, "runs": runs })
    } else {
        let text = String::from_utf8(o.stdout).unwrap().replace(&d, "{dir}");
        json!({ "code": 0, "spec": text })
    }
}

#[test]
fn every_option_keeps_its_meaning() {
    let dir = common::tmp("options-golden");
    inputs(&dir);
    let actual: Vec<Value> = CASES
        .iter()
        .map(|c| json!({ "case": c, "outcome": outcome(&dir, c) }))
        .collect();
    if std::env::var_os("SLIT2FNN_RECORD_GOLDEN").is_some() {
        let lines: Vec<String> = actual
            .iter()
            .map(|v| serde_json::to_string(v).unwrap())
            .collect();
        std::fs::write(golden(), format!("[\n{}\n]\n", lines.join(",\n"))).unwrap();
        return;
    }
    let text = std::fs::read_to_string(golden()).unwrap();
    let recorded: Vec<Value> = serde_json::from_str(&text).unwrap();
    let mut differ = Vec::new();
    for r in &recorded {
        let case = r["case"].as_str().unwrap();
        let now = actual.iter().find(|a| a["case"] == case);
        match now {
            None => differ.push(format!("{case}: no longer tested")),
            Some(a) if a["outcome"] != r["outcome"] => differ.push(format!(
                "{case}:\n  recorded {}\n  now      {}",
                r["outcome"], a["outcome"]
            )),
            Some(_) => {}
        }
    }
    assert!(differ.is_empty(), "{}", differ.join("\n"));
}

/// The rows a sweep writes, as CSV and as JSON lines: the columns, their
/// order and the numbers, against `tests/golden/sweep-rows.*`.
#[test]
fn sweep_rows_keep_their_columns() {
    let dir = common::tmp("options-golden-rows");
    for ext in ["csv", "jsonl"] {
        let out = dir.join(format!("rows.{ext}"));
        let o = common::run(&[
            "sweep",
            "--preset",
            "sim1",
            "--duration",
            "50ms",
            "--controllers",
            "pd,slit2fnn",
            "--payloads",
            "0,1",
            "--noise-std",
            "0,1e-4",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // Rows are written as runs finish: compared in run order.
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        let header = (ext == "csv").then(|| lines.remove(0));
        let run = |l: &str| -> u64 {
            if ext == "csv" {
                l.split(',').next().unwrap().parse().unwrap()
            } else {
                serde_json::from_str::<Value>(l).unwrap()["run"]
                    .as_u64()
                    .unwrap()
            }
        };
        lines.sort_by_key(|l| run(l));
        let sorted: String = header
            .into_iter()
            .chain(lines)
            .map(|l| format!("{l}\n"))
            .collect();
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/sweep-rows.{ext}"));
        if std::env::var_os("SLIT2FNN_RECORD_GOLDEN").is_some() {
            std::fs::write(&path, &sorted).unwrap();
        } else {
            assert_eq!(sorted, std::fs::read_to_string(&path).unwrap(), "{ext}");
        }
    }
}
