//! A writer on its own thread, fed through a bounded queue: the encoders of animated outputs
//! (GIF, APNG, video) run beside the rendering of the next frames, and a slow one holds the
//! renderer back instead of letting frames pile up in memory.

use crate::image::ImageIoError;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

/// Items waiting in a worker's queue, at most.
pub const QUEUE: usize = 2;

/// A thread that takes items in order, hands each to `step`, and at the end to `end` (which
/// puts the output in place). Dropped without [`Worker::finish`], it stops after the current
/// item and drops its state without `end` (temporary files go with it).
pub struct Worker<T: Send + 'static> {
    tx: Option<SyncSender<T>>,
    handle: Option<JoinHandle<Result<(), ImageIoError>>>,
    abort: Arc<AtomicBool>,
}

impl<T: Send + 'static> Worker<T> {
    /// Starts the thread with its state.
    pub fn spawn<S: Send + 'static>(
        state: S,
        step: impl Fn(&mut S, T) -> Result<(), ImageIoError> + Send + 'static,
        end: impl FnOnce(S) -> Result<(), ImageIoError> + Send + 'static,
    ) -> Worker<T> {
        let (tx, rx) = sync_channel::<T>(QUEUE);
        let abort = Arc::new(AtomicBool::new(false));
        let stop = abort.clone();
        let handle = std::thread::spawn(move || {
            let mut state = state;
            for item in rx {
                if stop.load(Ordering::Relaxed) {
                    return Ok(());
                }
                step(&mut state, item)?;
            }
            if stop.load(Ordering::Relaxed) {
                return Ok(());
            }
            end(state)
        });
        Worker {
            tx: Some(tx),
            handle: Some(handle),
            abort,
        }
    }

    /// Queues an item (waits while the queue is full). When the thread has failed, its error.
    pub fn send(&mut self, item: T) -> Result<(), ImageIoError> {
        let tx = self.tx.as_ref().expect("open until finished");
        if tx.send(item).is_err() {
            self.tx = None;
            return Err(self.join().err().unwrap_or_else(|| ImageIoError::Write {
                file: "output".into(),
                reason: "its writer stopped".into(),
            }));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<(), ImageIoError> {
        match self.handle.take() {
            Some(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            None => Ok(()),
        }
    }

    /// Waits for every queued item and the end.
    pub fn finish(mut self) -> Result<(), ImageIoError> {
        self.tx = None;
        self.join()
    }
}

impl<T: Send + 'static> Drop for Worker<T> {
    fn drop(&mut self) {
        if self.handle.is_some() {
            self.abort.store(true, Ordering::Relaxed);
            self.tx = None;
            let _ = self.join();
        }
    }
}
