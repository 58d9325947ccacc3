//! MCAP logs of `delta-dyn` runs (and of runs on robots of any joint
//! count, [`joints_log`]) that open in Foxglove, written whole or
//! not at all (through `delta-files`), and read back. Used by `delta-cli`
//! and the Python module, so both write the same logs.

pub mod cdr;
pub mod compression;
pub(crate) mod encoder;
pub mod errors;
pub mod inspect;
pub mod joints_log;
pub(crate) mod json_template;
pub mod log_options;
pub(crate) mod mcap_tail;
pub mod messages;
pub mod metadata;
pub(crate) mod scene;
pub mod schemas;
pub(crate) mod seek_buf;
pub mod sink;
pub mod writer;

pub use compression::LogCompression;
pub use inspect::{Inspection, inspect, spec_from_log};
pub use log_options::LogOptions;
pub use metadata::{SPEC_KEY, run_metadata};
pub use sink::McapSink;
