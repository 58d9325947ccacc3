//! The subcommands, one file each: its arguments and what it does with
//! them. Each parses its options into the run path's types, calls
//! `delta_run` and prints.

pub mod compare;
pub mod defaults;
pub mod export;
pub mod inspect;
pub mod pil;
pub mod reproduce;
pub mod retrofit;
pub mod run;
pub mod sweep;

use crate::cli::Command;
use crate::fail::Fail;
use delta_dyn::Error;
use delta_dyn::sim::Cancel;
use std::io::Write;

/// Runs a subcommand; returns the exit code.
pub fn dispatch(cmd: Command, cancel: &Cancel) -> Result<i32, Fail> {
    match cmd {
        Command::Run(a) => run::run(a, cancel),
        Command::Compare(a) => compare::compare(a, cancel),
        Command::Sweep(a) => sweep::sweep(a, cancel),
        Command::Reproduce(a) => reproduce::reproduce(a, cancel),
        Command::Retrofit(a) => retrofit::retrofit(a, cancel),
        Command::Pil(a) => pil::pil(a, cancel),
        Command::Defaults(a) => defaults::defaults(a),
        Command::Export(a) => export::export(a),
        Command::Inspect(a) => inspect::inspect(a),
    }
}

/// Who writes the logs, for their `run` metadata.
pub fn source() -> String {
    concat!("delta-cli ", env!("CARGO_PKG_VERSION")).to_string()
}

/// Prints `v` as pretty JSON on standard output.
pub fn print_json(v: &impl serde::Serialize) -> Result<(), Fail> {
    let mut b = serde_json::to_vec_pretty(v).map_err(|e| Fail::run(Error::Sink(e.to_string())))?;
    b.push(b'\n');
    std::io::stdout().write_all(&b).map_err(|source| {
        Fail::run(Error::Io {
            path: "<stdout>".into(),
            source,
        })
    })
}
