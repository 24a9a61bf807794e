//! Where an operation's warnings and progress go: the library prints nothing.

use crate::error::Warning;

/// Where an operation's warnings and progress go.
///
/// ```
/// use warpmorph_core::report::{Collect, Report};
/// use warpmorph_core::error::Warning;
/// let report = Collect::default();
/// report.warn(&Warning::Note("a note".into()));
/// assert_eq!(report.0.lock().unwrap().len(), 1);
/// ```
pub trait Report: Sync {
    /// Something the user should know (the operation goes on).
    fn warn(&self, warning: &Warning);
    /// `done` of `total` frames are written.
    fn progress(&self, done: usize, total: usize) {
        let _ = (done, total);
    }
}

/// A report that drops everything.
pub struct Silent;

impl Report for Silent {
    fn warn(&self, _: &Warning) {}
}

/// A report that keeps the warnings (for tests and callers that show them later).
#[derive(Default)]
pub struct Collect(pub std::sync::Mutex<Vec<Warning>>);

impl Report for Collect {
    fn warn(&self, w: &Warning) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(w.clone());
    }
}
