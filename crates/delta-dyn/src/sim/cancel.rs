//! Stopping a run from outside: a token the caller keeps and the run
//! checks at every control step (no process-global flag).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cancellation token: clones share one flag. A run given a token stops
/// at the next control step after [`cancel`](Self::cancel) with
/// [`Error::Interrupted`](crate::error::Error::Interrupted); what it streamed so
/// far is the caller's to keep (a log finished truncated) or drop.
///
/// ```
/// let token = delta_dyn::sim::Cancel::new();
/// let handler = token.clone(); // e.g. moved into a Ctrl-C handler
/// handler.cancel();
/// assert!(token.is_cancelled());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token that has not been cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every run holding a clone of this token to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
