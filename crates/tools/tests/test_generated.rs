//! The files made from the table of run options are current: regenerated
//! and compared (run `cargo run -p slit2fnn-tools --bin gen` after changing
//! an option).
use slit2fnn_tools::{OPTIONS_DOC, STUB, options_doc, stub_block, with_block};
use std::path::Path;

fn read(rel: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_options_doc_is_current() {
    assert!(
        read(OPTIONS_DOC) == options_doc(),
        "{OPTIONS_DOC} is stale: run `cargo run -p slit2fnn-tools --bin gen`"
    );
}

#[test]
fn the_stub_is_current() {
    let stub = read(STUB);
    assert!(
        with_block(&stub, &stub_block()).unwrap() == stub,
        "{STUB} is stale: run `cargo run -p slit2fnn-tools --bin gen`"
    );
}

#[test]
fn every_keyword_of_a_run_is_in_the_stub() {
    let block = stub_block();
    for o in delta_run::options::OPTIONS.iter() {
        if let Some(k) = o.keyword.filter(|k| *k != "spec") {
            assert!(block.contains(&format!("    {k}: ")), "{k}");
        }
    }
}
