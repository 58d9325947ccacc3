//! Writes the files made from the one table of run options:
//! `docs/OPTIONS.md` and the generated block of the Python stub.
//!
//! ```sh
//! cargo run -p slit2fnn-tools --bin gen            # write them
//! cargo run -p slit2fnn-tools --bin gen -- --check # exit 1 if one is stale
//! ```

use slit2fnn_tools::{OPTIONS_DOC, STUB, options_doc, stub_block, with_block};
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let check = std::env::args().skip(1).any(|a| a == "--check");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let stub_path = root.join(STUB);
    let stub = match std::fs::read_to_string(&stub_path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {}: {e}", stub_path.display());
            return ExitCode::FAILURE;
        }
    };
    let new_stub = match with_block(&stub, &stub_block()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {}: {e}", stub_path.display());
            return ExitCode::FAILURE;
        }
    };
    let mut stale = Vec::new();
    for (path, text) in [
        (root.join(OPTIONS_DOC), options_doc()),
        (stub_path, new_stub),
    ] {
        let now = std::fs::read_to_string(&path).unwrap_or_default();
        if now == text {
            continue;
        }
        if check {
            stale.push(path.display().to_string());
        } else if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::FAILURE;
        } else {
            println!("wrote {}", path.display());
        }
    }
    if stale.is_empty() {
        return ExitCode::SUCCESS;
    }
    eprintln!(
        "stale: {} (run `cargo run -p slit2fnn-tools --bin gen`)",
        stale.join(", ")
    );
    ExitCode::FAILURE
}
