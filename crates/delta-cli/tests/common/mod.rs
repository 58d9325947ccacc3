//! What the binary's test files share: the binary, a fresh folder per
//! test, a run with its output.
use std::path::PathBuf;
use std::process::{Command, Output};

/// The `delta-cli` binary built for the tests.
pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_delta-cli"))
}

/// An empty folder for the test `name`, unique to this test process.
pub(crate) fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("delta-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the binary with `args` to its end.
pub(crate) fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

/// Runs the binary with `args`, which must succeed; its standard output.
pub(crate) fn ok(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{args:?} failed: {err}");
    String::from_utf8(o.stdout).unwrap()
}
