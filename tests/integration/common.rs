//! Helpers shared by the integration tests.

use image::{Rgba, RgbaImage};
use std::path::{Path, PathBuf};
use warpmorph_core::geom::Point;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A file of `samples/`.
pub fn sample(name: &str) -> PathBuf {
    root().join("samples").join(name)
}

/// A small deterministic pseudo-random generator (xorshift64*), so tests need no extra crate.
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A colourful test image with structure at every scale.
pub fn pattern(w: u32, h: u32, alpha: bool) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let r = ((x * 255) / w.max(2).saturating_sub(1).max(1)) as u8;
        let g = ((y * 255) / h.max(2).saturating_sub(1).max(1)) as u8;
        let b = if (x / 7 + y / 5) % 2 == 0 { 230 } else { 20 };
        let a = if alpha {
            ((x * 37 + y * 11) % 256) as u8
        } else {
            255
        };
        Rgba([r, g, b, a])
    })
}

/// Random points strictly inside a `w` x `h` frame, at least `gap` apart.
pub fn random_points(rng: &mut Rng, n: usize, w: u32, h: u32, gap: f64) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    while out.len() < n {
        let p = Point::new(
            rng.range(1.0, w as f64 - 2.0),
            rng.range(1.0, h as f64 - 2.0),
        );
        if out.iter().all(|q| q.distance(p) >= gap) {
            out.push(p);
        }
    }
    out
}

/// Writes points in the point-file format.
pub fn write_points(path: &Path, pts: &[Point]) {
    let text: String = pts.iter().map(|p| format!("{} {}\n", p.x, p.y)).collect();
    std::fs::write(path, text).unwrap();
}

/// Runs `f` on a rayon pool of `n` threads.
pub fn on_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}
