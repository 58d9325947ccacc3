//! `delta-cli`: run, compare and sweep SLIT2FNN control scenarios of a Delta
//! robot, write MCAP logs for Foxglove and plots. It only parses options
//! into a run description and prints results: every run goes through
//! `delta_run`.
// A binary exports nothing: `pub` marks what sibling modules use.
#![allow(unreachable_pub)]

#[macro_use]
mod print;

mod cli;
mod cmd;
mod fail;
mod options;
mod table;

use clap::Parser;
use delta_dyn::sim::Cancel;

fn main() {
    print::detect_stdout_output(std::env::args_os().skip(1));
    let cli = cli::Cli::parse();
    // Ctrl-C (and SIGTERM, SIGHUP) stop the run at its next control step,
    // which then finishes what it writes; a second one exits at once,
    // removing the temporary files of what it was writing.
    let cancel = Cancel::new();
    let handler = cancel.clone();
    let _ = ctrlc::set_handler(move || {
        if handler.is_cancelled() {
            delta_files::remove_partial_files();
            std::process::exit(fail::INTERRUPTED);
        }
        handler.cancel();
    });
    let code = match cmd::dispatch(cli.command, &cancel) {
        Ok(code) => code,
        Err(f) => {
            errln!("error: {}", f.message);
            f.code
        }
    };
    std::process::exit(code);
}
