//! The `run` metadata record: the exact run description and who wrote it.

use std::collections::BTreeMap;

/// Key of the exact run description (JSON) in the `run` metadata record.
pub const SPEC_KEY: &str = "spec";

/// The `run` metadata record of a log: the exact run description as JSON
/// (`spec`, which [`spec_from_log`](crate::spec_from_log) reads back to
/// replay the run bit for bit), the same as TOML for people (`spec_toml`),
/// the controller's name, `source` (who wrote it) and the version. Callers
/// add their own keys (the CLI its command line).
pub fn run_metadata(spec: &delta_dyn::sim::RunSpec, source: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::from([
        (SPEC_KEY.to_string(), spec.to_json()),
        (
            "controller".to_string(),
            spec.controller.kind().name().to_string(),
        ),
        ("source".to_string(), source.to_string()),
        ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ]);
    if let Ok(t) = spec.to_toml() {
        m.insert("spec_toml".to_string(), t);
    }
    m
}
