//! Hostile but fair inputs to the binary, one test per class: each ends
//! with one clear line and the documented exit code (2 bad input, 1 run
//! failed), never a panic, a hang, a replaced special file or an output
//! left half-written.
mod common;

use common::{bin, ok, run, tmp};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Fails with `code`, one short line on stderr containing every needle,
/// no panic, no number of more than 12 digits in a row, within 20 s (a
/// refusal is one process start, far below it).
/// Returns the line.
fn refused(args: &[&str], code: i32, needles: &[&str]) -> String {
    let start = Instant::now();
    let o = run(args);
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line, got: {err}");
    assert!(
        lines[0].len() < 400,
        "{args:?}: a short line, got {} chars",
        lines[0].len()
    );
    let longest_digits = lines[0]
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest_digits <= 12, "{args:?}: unreadable number in {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected `{n}` in: {err}");
    }
    assert!(took < Duration::from_secs(20), "{args:?} took {took:?}");
    lines[0].to_string()
}

fn entries(d: &PathBuf) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

// Class 1: special files are not replaced.
#[cfg(unix)]
#[test]
fn outputs_keep_links_fifos_devices_and_modes() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let d = tmp("special");
    std::fs::write(d.join("real.json"), "old").unwrap();
    std::fs::set_permissions(d.join("real.json"), std::fs::Permissions::from_mode(0o600)).unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    let link = d.join("link.json");
    let o = run(&[
        "run",
        "--preset",
        "sim1",
        "--duration",
        "0.1s",
        "--summary",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let real = d.join("real.json");
    assert!(
        std::fs::read_to_string(&real)
            .unwrap()
            .contains("\"scenario\"")
    );
    assert_eq!(
        std::fs::metadata(&real).unwrap().permissions().mode() & 0o777,
        0o600
    );
    // A FIFO receives the log and stays a FIFO.
    let fifo = d.join("log.mcap");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let f = fifo.clone();
        std::thread::spawn(move || std::fs::read(f).unwrap())
    };
    let o = run(&[
        "run",
        "--preset",
        "sim1",
        "--duration",
        "0.2s",
        "--out",
        fifo.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = reader.join().unwrap();
    assert!(
        bytes.starts_with(b"\x89MCAP0\r\n"),
        "an MCAP log came through"
    );
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // A device stays a device; /dev/full's error is reported as such.
    let o = run(&[
        "run",
        "--preset",
        "sim1",
        "--duration",
        "0.1s",
        "--out",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    if std::path::Path::new("/dev/full").exists() {
        refused(
            &[
                "run",
                "--preset",
                "sim1",
                "--duration",
                "0.1s",
                "--summary",
                "/dev/full",
            ],
            1,
            &["/dev/full", "No space left"],
        );
        assert!(
            std::fs::metadata("/dev/full")
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
    assert_eq!(entries(&d), ["link.json", "log.mcap", "real.json"]);
}

// Class 2: no input reaches a panic; a closed stdout loses text, not files.
#[cfg(unix)]
#[test]
fn odd_names_and_a_closed_stdout_do_not_panic() {
    use std::os::unix::ffi::OsStrExt;
    let d = tmp("names");
    let name = d.join(std::ffi::OsStr::from_bytes(b"\xff\xfe.mcap"));
    let o = bin()
        .args(["run", "--preset", "sim1", "--duration", "0.1s", "--out"])
        .arg(&name)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(name.exists());
    // stdout closed before the table is printed: the summary still lands.
    let summary = d.join("s.json");
    let mut child = bin()
        .args([
            "compare",
            "--preset",
            "sim1",
            "--duration",
            "0.2s",
            "--json",
        ])
        .arg(&summary)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.status.success(), "{err}");
    assert!(summary.exists());
}

// Class 5 and 6: absurd counts and unbounded work are refused at once.
#[test]
fn unbounded_work_and_reads_are_refused_before_starting() {
    refused(
        &["run", "--duration", "1e12s"],
        2,
        &["control steps", "--duration"],
    );
    refused(&["run", "--dt", "1e-300s"], 2, &["control steps", "--dt"]);
    refused(
        &["run", "--substeps", "4294967295"],
        2,
        &["substeps", "--substeps"],
    );
    refused(
        &["run", "--substeps", "900", "--duration", "2000s"],
        2,
        &["plant steps"],
    );
    refused(&["run", "--robot", "/dev/zero"], 2, &["/dev/zero", "MiB"]);
    refused(
        &[
            "sweep",
            "--monte-carlo",
            "1000000000",
            "--out",
            "/tmp/never.csv",
        ],
        2,
        &["1e8"],
    );
    assert!(!std::path::Path::new("/tmp/never.csv").exists());
}

// Class 10: one path for two outputs.
#[test]
fn two_outputs_on_one_path_are_refused_naming_both() {
    let d = tmp("same");
    let x = d.join("x.json");
    let x = x.to_str().unwrap();
    refused(
        &[
            "compare",
            "--preset",
            "sim1",
            "--duration",
            "0.1s",
            "--json",
            x,
            "--csv",
            x,
        ],
        2,
        &["--json", "--csv"],
    );
    refused(
        &[
            "run",
            "--preset",
            "sim1",
            "--duration",
            "0.1s",
            "--out",
            x,
            "--summary",
            x,
        ],
        2,
        &["--out", "--summary"],
    );
    refused(
        &["defaults", "--robot-file", x, "--spec-file", x],
        2,
        &["--robot-file", "--spec-file"],
    );
    // Late checks (class 9): an unwritable output fails before any run.
    let start = Instant::now();
    refused(
        &[
            "compare",
            "--preset",
            "sim1",
            "--json",
            "/nonexistent/x.json",
        ],
        2,
        &["/nonexistent"],
    );
    assert!(start.elapsed() < Duration::from_secs(5));
    assert!(entries(&d).is_empty());
}

// Class 11: a divergence says when, how large and why.
#[test]
fn a_divergence_names_its_time_and_cause() {
    for args in [
        &["run", "--payload", "1e6kg"][..],
        &["run", "--dt", "0.5s"][..],
        &["run", "--controller", "pd", "--kp", "1e308"][..],
    ] {
        refused(
            args,
            1,
            &["the simulation failed at t =", "N·m", "unstable"],
        );
    }
}

// Class 12 and 14: short numbers, and requests that could never happen.
#[test]
fn requests_past_the_end_and_odd_rates_are_refused() {
    refused(&["run", "--payload", "2000kg"], 1, &["simulation failed"]);
    refused(
        &["run", "--payload", "1kg", "--payload-at", "100s"],
        2,
        &["--payload-at", "inside the run"],
    );
    refused(
        &["run", "--switch-at", "8s"],
        2,
        &["--switch-at", "inside the run"],
    );
    refused(
        &[
            "run",
            "--preset",
            "sim3",
            "--duration",
            "3s",
            "--payload",
            "1kg",
        ],
        2,
        &["payload step", "--payload-at"],
    );
    refused(
        &[
            "run",
            "--duration",
            "1s",
            "--log-rate",
            "1e-300",
            "--out",
            "/tmp/never.mcap",
        ],
        2,
        &["log_rate_hz", "1e-300", "--log-rate"],
    );
    refused(&["run", "--payload=-1e300kg"], 2, &["-1e300", "--payload"]);
    // A cycle too short to be sampled at the control period.
    refused(
        &["run", "--trajectory", "pick-place:1e-9"],
        2,
        &["cycle_s", "1e-9", "ten control periods", "--trajectory"],
    );
    refused(
        &["run", "--trajectory", "pick-place:0.5", "--dt", "0.1s"],
        2,
        &["cycle_s", "--trajectory and --dt"],
    );
    // A sweep whose every run fails exits 1; the rows say why.
    let d = tmp("sweep");
    let out = d.join("n.csv");
    let o = run(&[
        "sweep",
        "--preset",
        "sim1",
        "--duration",
        "0.1s",
        "--kp",
        "1e308",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .contains("the simulation failed")
    );
}

#[test]
fn a_sweep_axis_value_its_runs_would_refuse_is_refused_before_any_run() {
    // Every axis, a grid value or a range's end out of what a run allows:
    // exit 2 before anything runs or is written, naming the flag.
    let d = tmp("sweep-axes");
    let out = d.join("rows.csv");
    let o = out.to_str().unwrap();
    for (args, words) in [
        (
            &["--noise-std=-1"][..],
            &["noise_std_rad", "-1", "--noise-std"][..],
        ),
        (
            &["--monte-carlo", "4", "--noise-std=-2..0.1"],
            &["-2", "--noise-std"],
        ),
        (&["--payloads=0,-3"], &["payload_kg", "-3", "--payloads"]),
        (&["--mass-scale", "0,1"], &["mass_scale", "--mass-scale"]),
        (
            &["--friction-scale=-1"],
            &["friction_scale", "--friction-scale"],
        ),
        (&["--beta", "0,2"], &["beta", "--beta"]),
        (
            &["--kp=-1,80", "--controllers", "pd,slit2fnn"],
            &["kp", "--kp"],
        ),
        (&["--kd=-5"], &["kd", "--kd"]),
    ] {
        let mut all = vec!["sweep", "--preset", "sim1", "--out", o];
        all.extend_from_slice(args);
        refused(&all, 2, words);
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // `--emit-specs` is checked the same way.
    let specs = d.join("specs.jsonl");
    refused(
        &[
            "sweep",
            "--preset",
            "sim1",
            "--beta",
            "0",
            "--emit-specs",
            specs.to_str().unwrap(),
        ],
        2,
        &["--beta"],
    );
    assert!(!specs.exists());
    // A range without a number of draws names the axis' flag and the way
    // out, not a field and a NaN.
    let line = refused(
        &["sweep", "--payloads", "0..5", "--out", o],
        2,
        &["--payloads", "0 to 5", "--monte-carlo N"],
    );
    assert!(!line.contains("NaN"), "{line}");
    // A too large Monte Carlo, or an empty one, names its flag.
    refused(
        &["sweep", "--monte-carlo", "1000000000", "--out", o],
        2,
        &["1e8", "--monte-carlo"],
    );
    refused(
        &[
            "sweep",
            "--monte-carlo",
            "0",
            "--payloads",
            "0..5",
            "--out",
            o,
        ],
        2,
        &["monte_carlo", "--monte-carlo"],
    );
    assert!(!out.exists());
}

#[test]
fn a_rows_file_of_no_known_format_is_refused_and_compare_csv_is_csv() {
    // A sweep's rows are CSV or JSON lines by the file's name: another
    // name was CSV without a word. Exit 2 before any run, nothing written.
    let d = tmp("row-format");
    for name in ["rows.txt", "rows.parquet", "rows.JSONX"] {
        let out = d.join(name);
        let line = refused(
            &[
                "sweep",
                "--preset",
                "sim1",
                "--duration",
                "0.05s",
                "--payloads",
                "0,1",
                "--out",
                out.to_str().unwrap(),
            ],
            2,
            &[name, ".csv", ".jsonl"],
        );
        assert!(!out.exists(), "{line}");
    }
    // `compare --csv` writes CSV whatever the name (it was JSON lines for
    // a name ending in .json).
    let csv = d.join("table.json");
    ok(&[
        "compare",
        "--preset",
        "sim1",
        "--duration",
        "0.05s",
        "--controllers",
        "pd",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        !header.starts_with('{') && header.contains(',') && header.contains("controller"),
        "{header}"
    );
}

#[test]
fn an_output_folder_that_cannot_be_made_is_bad_input_before_any_run() {
    // Under a regular file: exit 2, naming the path, at once.
    let d = tmp("folder-under-file");
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out");
    // Either output folder (reproduce's, the plots'): the path as given,
    // and which part of it is a file, in words, not the system's "File
    // exists" or "Not a directory".
    fn folder_at(p: &str) -> [Vec<&str>; 2] {
        let run = ["run", "--preset", "sim1", "--duration", "0.01", "--plots"];
        [vec!["reproduce", "--out", p], [&run[..], &[p]].concat()]
    }
    let (file_s, under_s) = (file.to_str().unwrap(), under.to_str().unwrap());
    for args in folder_at(under_s) {
        let line = refused(&args, 2, &[&format!("{file_s} is a file, not a folder")]);
        assert!(line.contains(under_s), "{line}");
    }
    for args in folder_at(file_s) {
        let line = refused(&args, 2, &["is a file, not a folder"]);
        assert!(line.starts_with(&format!("error: {file_s}: ")), "{line}");
        assert!(!line.contains("os error"), "{line}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

#[test]
fn a_figure_that_cannot_be_written_says_why_in_words() {
    // Class 8: a figure on a full device (a link to /dev/full among the
    // figures): the cause in words, not the image backend's debug text,
    // and the device still a device.
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let d = tmp("plots-full");
    let plots = d.join("figs");
    std::fs::create_dir_all(&plots).unwrap();
    std::os::unix::fs::symlink("/dev/full", plots.join("joint_errors.png")).unwrap();
    let p = plots.to_str().unwrap();
    let err = refused(
        &[
            "run",
            "--preset",
            "sim1",
            "--duration",
            "0.2s",
            "--plots",
            p,
        ],
        1,
        &["joint_errors.png", "No space left on device"],
    );
    assert!(
        !err.contains("ImageError") && !err.contains("IoError"),
        "{err}"
    );
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::metadata("/dev/full")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    assert!(
        std::fs::symlink_metadata(plots.join("joint_errors.png"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

#[test]
fn an_output_on_standard_output_is_not_mixed_with_the_table() {
    // `--out /dev/stdout > f` (or into a pipe): stdout carries the file
    // alone; the messages and the table go to stderr.
    let d = tmp("stdout-output");
    for (flag, name) in [("--out", "log.mcap"), ("--summary", "summary.json")] {
        let f = d.join(name);
        let o = bin()
            .args([
                "run",
                "--preset",
                "sim1",
                "--duration",
                "0.2s",
                flag,
                "/dev/stdout",
            ])
            .stdout(Stdio::from(std::fs::File::create(&f).unwrap()))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{flag}: {err}");
        assert!(err.contains("RMSE"), "{flag}: the table on stderr: {err}");
        let bytes = std::fs::read(&f).unwrap();
        if flag == "--out" {
            let ins = run(&["inspect", f.to_str().unwrap()]);
            assert!(
                ins.status.success(),
                "{}",
                String::from_utf8_lossy(&ins.stderr)
            );
        } else {
            let v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            assert!(v["rmse_joint_rad"].is_array(), "{v}");
        }
    }
}

#[test]
fn a_bad_unused_controller_section_is_refused_naming_it() {
    let d = tmp("unused-section");
    let f = d.join("ctl.toml");
    std::fs::write(&f, "[pid]\nkp = -5.0\n").unwrap();
    refused(
        &[
            "run",
            "--preset",
            "sim1",
            "--controller",
            "pd",
            "--controller-config",
            f.to_str().unwrap(),
        ],
        2,
        &["[pid]", "`kp` = -5"],
    );
}
