//! `compare`: several controllers on one scenario.

use crate::fail::{Fail, Given, INTERRUPTED};
use crate::options::{CompareScope, OptionArgs, controller_kind};
use crate::table;
use clap::Args;
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::Cancel;
use delta_files::AtomicFile;
use delta_run::compare::Comparison;
use delta_run::sweep::{Row, RowFormat, SweepPoint};
use std::path::PathBuf;

/// `compare`'s arguments.
#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    options: OptionArgs<CompareScope>,
    /// Comma-separated controllers
    #[arg(long, value_delimiter = ',', value_parser = controller_kind(), default_values_t = ControllerKind::ALL)]
    controllers: Vec<ControllerKind>,
    /// Write the reports as JSON
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Write the table as CSV
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
}

pub fn compare(a: CompareArgs, cancel: &Cancel) -> Result<i32, Fail> {
    let given = Given {
        options: Some(&a.options.over),
        own: &[],
    };
    let input = |e| Fail::input(e, &given);
    let c = Comparison::new(&a.options.over, &a.controllers).map_err(input)?;
    c.validate().map_err(input)?;
    // The outputs are checked and opened before any run.
    delta_files::check_outputs(
        &[("--json", a.json.as_deref()), ("--csv", a.csv.as_deref())],
        &a.options.over.input_files(),
    )
    .map_err(input)?;
    let open = |p: &Option<PathBuf>| p.as_deref().map(AtomicFile::create).transpose();
    let (json_file, csv_file) = (open(&a.json).map_err(input)?, open(&a.csv).map_err(input)?);
    let Some(reports) = c.run(cancel).map_err(Fail::run)? else {
        errln!("interrupted");
        return Ok(INTERRUPTED);
    };
    for (k, unused) in &c.unused_tuning {
        errln!("note: --{} does not apply to {k}", unused.join(", --"));
    }
    table::print_comparison(&reports);
    if let Some(mut f) = json_file {
        let mut b = serde_json::to_vec_pretty(&reports)
            .map_err(|e| Fail::run(delta_dyn::Error::Sink(e.to_string())))?;
        b.push(b'\n');
        f.write_all(&b).map_err(Fail::run)?;
        f.commit().map_err(Fail::run)?;
    }
    if let (Some(f), Some(p)) = (csv_file, a.csv) {
        let rows: Vec<Row> = reports
            .iter()
            .zip(&c.specs)
            .enumerate()
            .map(|(i, (r, s))| Row::new(i, &r.controller, &SweepPoint::default(), s.seed, Ok(r)))
            .collect();
        delta_run::sweep::write_rows_to(f, &p, RowFormat::Csv, &rows).map_err(Fail::run)?;
    }
    Ok(0)
}
