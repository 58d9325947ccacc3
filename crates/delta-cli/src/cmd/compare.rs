//! `compare`: several controllers on one scenario.

use crate::args::{ScenarioArgs, TuningArgs};
use crate::{Fail, INTERRUPTED, table};
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::Cancel;
use delta_files::AtomicFile;
use delta_run::{Comparison, Row, SweepPoint};
use std::path::PathBuf;

pub fn compare(
    a: &ScenarioArgs,
    tuning: &TuningArgs,
    kinds: &[ControllerKind],
    json: Option<PathBuf>,
    csv: Option<PathBuf>,
    cancel: &Cancel,
) -> Result<i32, Fail> {
    let input = |e| Fail::input(e, a);
    let over = a.overrides(Default::default()).map_err(input)?;
    let base = over.spec().map_err(input)?;
    let c = Comparison::new(
        &base,
        kinds,
        over.controller_config.as_ref(),
        &tuning.tuning(),
    );
    c.validate().map_err(input)?;
    // The outputs are checked and opened before any run.
    delta_files::check_distinct_outputs(&[("--json", json.as_deref()), ("--csv", csv.as_deref())])
        .map_err(input)?;
    let open = |p: &Option<PathBuf>| p.as_deref().map(AtomicFile::create).transpose();
    let (json_file, csv_file) = (open(&json).map_err(input)?, open(&csv).map_err(input)?);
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
    if let (Some(f), Some(p)) = (csv_file, csv) {
        let rows: Vec<Row> = reports
            .iter()
            .enumerate()
            .map(|(i, r)| Row::new(i, &r.controller, &SweepPoint::default(), base.seed, Ok(r)))
            .collect();
        delta_run::write_rows_to(f, &p, delta_run::RowFormat::Csv, &rows).map_err(Fail::run)?;
    }
    Ok(0)
}
