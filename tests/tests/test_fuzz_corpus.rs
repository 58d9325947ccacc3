//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/`)
//! through its target's checks, on stable, as ordinary tests: a crash the
//! fuzzer found and whose input was committed stays fixed.
use slit2fnn_tests::fuzz_checks;
use std::path::Path;

fn replay(target: &str, check: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.unwrap().path();
        let bytes = std::fs::read(&p).unwrap();
        let r = std::panic::catch_unwind(|| check(&bytes));
        assert!(r.is_ok(), "{target}: {} breaks a property", p.display());
        n += 1;
    }
    assert!(n > 0, "{target}: no corpus files in {}", dir.display());
}

#[test]
fn controller_corpus() {
    replay("controller", fuzz_checks::controller);
}

#[test]
fn descriptions_corpus() {
    replay("descriptions", fuzz_checks::descriptions);
}

#[test]
fn waypoints_corpus() {
    replay("waypoints", fuzz_checks::waypoints);
}

#[test]
fn units_corpus() {
    replay("units", fuzz_checks::units);
}

#[test]
fn inspect_corpus() {
    replay("inspect", fuzz_checks::inspect);
}

#[test]
fn sweep_record_corpus() {
    replay("sweep_record", fuzz_checks::sweep_record);
}
