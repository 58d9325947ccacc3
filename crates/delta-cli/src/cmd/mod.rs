//! The subcommands, one file each. Each parses its options into the run
//! path's types, calls `delta_run` and prints.

mod compare;
mod defaults;
mod export;
mod inspect;
mod reproduce;
mod retrofit;
mod run;
mod sweep;

use crate::{Command, Fail};
use delta_dyn::Error;
use delta_dyn::sim::Cancel;
use std::io::Write;

/// Runs a subcommand; returns the exit code.
pub fn dispatch(cmd: Command, cancel: &Cancel) -> Result<i32, Fail> {
    match cmd {
        Command::Run {
            scenario,
            tuning,
            controller,
            out,
            log_rate,
            log_compression,
            summary,
            plots,
            print_spec,
        } => run::run(
            &scenario,
            &tuning,
            controller,
            run::RunOutputs {
                out,
                log_rate,
                log_compression,
                summary,
                plots,
            },
            print_spec,
            cancel,
        ),
        Command::Compare {
            scenario,
            tuning,
            controllers,
            json,
            csv,
        } => compare::compare(&scenario, &tuning, &controllers, json, csv, cancel),
        Command::Sweep {
            scenario,
            controllers,
            payloads,
            friction_scale,
            mass_scale,
            noise_std,
            beta,
            kp,
            kd,
            monte_carlo,
            out,
            emit_specs,
        } => sweep::sweep(
            &scenario,
            &controllers,
            delta_run::SweepAxes {
                payload_kg: payloads,
                friction_scale,
                mass_scale,
                noise_std_rad: noise_std,
                beta,
                kp,
                kd,
            },
            monte_carlo,
            sweep::Target { out, emit_specs },
            cancel,
        ),
        Command::Retrofit {
            encoder_counts,
            delay,
            limit_fraction,
            json,
        } => retrofit::retrofit(encoder_counts, delay, limit_fraction, json, cancel),
        Command::Reproduce { out, json, robot } => {
            reproduce::reproduce(out.as_deref(), json, robot.as_deref(), cancel)
        }
        Command::Defaults {
            robot_file,
            controller_file,
            spec_file,
            preset,
        } => defaults::defaults(
            robot_file.as_deref(),
            controller_file.as_deref(),
            spec_file.as_deref(),
            preset,
        ),
        Command::Export {
            mjcf,
            robot,
            payload,
        } => export::export(&mjcf, robot.as_deref(), payload),
        Command::Inspect { file, json } => inspect::inspect(&file, json),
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
