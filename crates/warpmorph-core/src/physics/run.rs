//! A simulation's states frame by frame, with checkpoints.

use super::sim::{Sim, SimError};
use crate::geom::Point;

/// Checkpoint spacing, in frames.
pub const CHECKPOINT_EVERY: usize = 24;

/// A simulation's states by frame, computed in order as they are asked for (each frame's
/// state depends on the one before), shared by the threads drawing frames; with a checkpoint
/// store, every [`CHECKPOINT_EVERY`]th state is kept there, and a run asked for a later
/// frame starts from the nearest checkpoint at or before it. Checkpoints hold the exact state,
/// so the states are the same bytes either way.
pub struct SimRun {
    start: Sim,
    inner: std::sync::Mutex<RunState>,
}

impl std::fmt::Debug for SimRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimRun")
            .field("start", &self.start)
            .finish_non_exhaustive()
    }
}

/// Where a [`SimRun`] keeps its checkpoints: the exact state of frame k as bytes
/// ([`Sim::snapshot`]), kept by the caller (files in a folder, memory) under the run's
/// [`SimRun::fingerprint`]. A checkpoint that cannot be stored only costs a later run time, so
/// storing reports nothing.
pub trait CheckpointStore: Send + Sync {
    /// The bytes stored for frame `frame`: `Ok(None)` when there are none, an error (in
    /// words, naming the file) when what is stored is damaged or cut short; the run then
    /// ignores it, with a warning.
    fn load(&self, frame: usize) -> Result<Option<Vec<u8>>, String>;
    /// Whether a checkpoint of `frame` is stored.
    fn has(&self, frame: usize) -> bool;
    /// Stores the bytes of frame `frame`.
    fn save(&self, frame: usize, bytes: &[u8]);
}

#[derive(Default)]
struct RunState {
    states: Vec<Option<std::sync::Arc<Vec<Point>>>>,
    current: Option<Sim>,
    checkpoints: Option<std::sync::Arc<dyn CheckpointStore>>,
    warnings: Vec<String>,
}

impl SimRun {
    /// The run of `sim` from its rest state.
    pub fn new(sim: Sim) -> SimRun {
        SimRun {
            start: sim,
            inner: std::sync::Mutex::new(RunState::default()),
        }
    }

    /// Writes and reads checkpoints (every [`CHECKPOINT_EVERY`] frames) through `store`.
    pub fn use_checkpoints(&self, store: std::sync::Arc<dyn CheckpointStore>) {
        self.lock().checkpoints = Some(store);
    }

    /// A fingerprint of everything that makes the run what it is (the program's version, the
    /// settings, the meshes, the pins, the start state): checkpoints are kept under it, so a
    /// stale or foreign one is never used.
    pub fn fingerprint(&self) -> u64 {
        self.start.fingerprint()
    }

    /// Warnings met so far (damaged checkpoints ignored), taken.
    pub fn warnings(&self) -> Vec<String> {
        std::mem::take(&mut self.lock().warnings)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, RunState> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The positions after `k` frames (0: at rest).
    pub fn positions(&self, k: usize) -> Result<std::sync::Arc<Vec<Point>>, SimError> {
        let mut st = self.lock();
        if let Some(Some(p)) = st.states.get(k) {
            return Ok(p.clone());
        }
        // Where to start: the run so far when it is before k, a checkpoint nearer k, or rest.
        let mut sim = match st.current.take() {
            Some(s) if s.frame <= k => s,
            _ => self.start.clone(),
        };
        if let Some(store) = st.checkpoints.clone() {
            let mut c = k / CHECKPOINT_EVERY * CHECKPOINT_EVERY;
            while c > sim.frame {
                match store.load(c) {
                    Ok(Some(bytes)) => {
                        let mut s = self.start.clone();
                        if s.restore(&bytes) && s.frame == c {
                            sim = s;
                            break;
                        }
                        st.warnings.push(format!(
                            "the checkpoint of frame {c} does not fit this simulation; ignored (the run starts from an earlier one)"
                        ));
                    }
                    Ok(None) => {}
                    Err(why) => st.warnings.push(why),
                }
                c -= CHECKPOINT_EVERY;
            }
        }
        if st.states.len() <= k {
            st.states.resize(k + 1, None);
        }
        if st.states[sim.frame].is_none() {
            st.states[sim.frame] = Some(std::sync::Arc::new(sim.px.clone()));
        }
        while sim.frame < k {
            sim.step()?;
            let f = sim.frame;
            st.states[f] = Some(std::sync::Arc::new(sim.px.clone()));
            if f % CHECKPOINT_EVERY == 0 {
                if let Some(store) = &st.checkpoints {
                    if !store.has(f) {
                        store.save(f, &sim.snapshot());
                    }
                }
            }
        }
        let p = st.states[k].clone().expect("state k was just computed");
        st.current = Some(sim);
        Ok(p)
    }
}
