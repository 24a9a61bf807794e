//! Simulation checkpoints kept as files in a folder.

use std::hash::Hasher;
use std::path::PathBuf;
use warpmorph_core::physics::CheckpointStore;

/// Checkpoints as files `sim-KEY-FRAME.ckpt` in a folder, written atomically; `key` names the
/// simulation (its [`warpmorph_core::physics::SimRun::fingerprint`]), so runs of different
/// simulations share a folder and a stale one is never read. Each file starts with a header
/// (magic, key, frame, length, FNV-1a of the bytes), so one cut short or damaged is found and
/// ignored.
#[derive(Clone, Debug)]
pub struct DirStore {
    dir: PathBuf,
    key: u64,
}

const MAGIC: &[u8; 8] = b"WMCKPT2\0";
const HEADER: usize = 40;

fn checksum(bytes: &[u8]) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    h.finish()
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
    fn load(&self, frame: usize) -> Result<Option<Vec<u8>>, String> {
        let path = self.path(frame);
        let Ok(bytes) = std::fs::read(&path) else {
            return Ok(None);
        };
        let word = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().expect("8 bytes"));
        let ok = bytes.len() >= HEADER
            && &bytes[..8] == MAGIC
            && word(8) == self.key
            && word(16) == frame as u64
            && word(24) == (bytes.len() - HEADER) as u64
            && word(32) == checksum(&bytes[HEADER..]);
        if !ok {
            return Err(format!(
                "{}: a checkpoint cut short or damaged; ignored (the run starts from an earlier one)",
                path.display()
            ));
        }
        Ok(Some(bytes[HEADER..].to_vec()))
    }

    fn has(&self, frame: usize) -> bool {
        self.path(frame).exists()
    }

    fn save(&self, frame: usize, bytes: &[u8]) {
        let mut file = Vec::with_capacity(HEADER + bytes.len());
        file.extend_from_slice(MAGIC);
        for w in [self.key, frame as u64, bytes.len() as u64, checksum(bytes)] {
            file.extend_from_slice(&w.to_le_bytes());
        }
        file.extend_from_slice(bytes);
        // A checkpoint that cannot be written only costs a later run time.
        let _ = std::fs::create_dir_all(&self.dir)
            .and_then(|_| crate::atomic::write_atomic(&self.path(frame), &file));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_reads_back_and_a_cut_one_is_found() {
        let dir = std::env::temp_dir().join(format!("wm-ckpt-{}", std::process::id()));
        let store = DirStore::new(&dir, 0x1234);
        assert_eq!(store.load(24), Ok(None));
        store.save(24, b"state bytes");
        assert_eq!(store.load(24), Ok(Some(b"state bytes".to_vec())));
        let path = store.path(24);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        let e = store.load(24).unwrap_err();
        assert!(e.contains("cut short or damaged"), "{e}");
        // Another simulation's key does not read it.
        std::fs::write(&path, &bytes).unwrap();
        let other = DirStore::new(&dir, 0x9999);
        assert_eq!(other.load(24), Ok(None));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
