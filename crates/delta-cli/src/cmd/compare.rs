//! `compare`: several controllers on one scenario.

use crate::args::{ScenarioArgs, TuningArgs};
use crate::{Fail, INTERRUPTED, table};
use delta_dyn::{Cancel, ControllerKind};
use delta_log::AtomicFile;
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
    let input = |e| Fail::input(e, Some(a));
    let over = a.overrides(Default::default()).map_err(input)?;
    let base = over.spec().map_err(input)?;
    let c = Comparison::new(
        &base,
        kinds,
        over.controller_config.as_ref(),
        &tuning.tuning(),
    );
    c.validate().map_err(input)?;
    let Some(reports) = c.run(cancel).map_err(Fail::run)? else {
        eprintln!("interrupted");
        return Ok(INTERRUPTED);
    };
    for (k, unused) in &c.unused_tuning {
        eprintln!("note: --{} does not apply to {k}", unused.join(", --"));
    }
    table::print_comparison(&reports);
    if let Some(p) = json {
        let mut b = serde_json::to_vec_pretty(&reports)
            .map_err(|e| Fail::run(delta_dyn::Error::Sink(e.to_string())))?;
        b.push(b'\n');
        AtomicFile::write(&p, &b).map_err(Fail::run)?;
    }
    if let Some(p) = csv {
        let rows: Vec<Row> = reports
            .iter()
            .enumerate()
            .map(|(i, r)| Row::new(i, &r.controller, &SweepPoint::default(), base.seed, Ok(r)))
            .collect();
        delta_run::write_rows(&p, &rows).map_err(Fail::run)?;
    }
    Ok(0)
}
