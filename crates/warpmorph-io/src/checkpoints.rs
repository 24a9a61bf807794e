//! Simulation checkpoints kept as files in a folder.

use std::path::PathBuf;
use warpmorph_core::physics::CheckpointStore;

/// Checkpoints as files `sim-KEY-FRAME.ckpt` in a folder, written atomically; `key` names the
/// simulation (a fingerprint of what it is), so runs of different simulations share a folder.
#[derive(Clone, Debug)]
pub struct DirStore {
    dir: PathBuf,
    key: u64,
}

impl DirStore {
    /// The checkpoints of simulation `key` in `dir` (made when the first one is written).
    pub fn new(dir: impl Into<PathBuf>, key: u64) -> DirStore {
        DirStore {
            dir: dir.into(),
            key,
        }
    }

    fn path(&self, frame: usize) -> PathBuf {
        self.dir
            .join(format!("sim-{:016x}-{frame:06}.ckpt", self.key))
    }
}

impl CheckpointStore for DirStore {
    fn load(&self, frame: usize) -> Option<Vec<u8>> {
        std::fs::read(self.path(frame)).ok()
    }

    fn has(&self, frame: usize) -> bool {
        self.path(frame).exists()
    }

    fn save(&self, frame: usize, bytes: &[u8]) {
        // A checkpoint that cannot be written only costs a later run time.
        let _ = std::fs::create_dir_all(&self.dir)
            .and_then(|_| crate::atomic::write_atomic(&self.path(frame), bytes));
    }
}
