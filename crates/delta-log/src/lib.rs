//! MCAP logs of `delta-dyn` runs that open in Foxglove, and files that
//! appear at their path only when complete. Used by `delta-cli` and the
//! Python module, so both write the same logs.

mod atomic;
pub mod cdr;
mod inspect;
mod json_template;
mod mcap_log;
mod mcap_tail;
pub mod messages;
mod seek_buf;

pub use atomic::*;
pub use inspect::*;
pub use mcap_log::*;
