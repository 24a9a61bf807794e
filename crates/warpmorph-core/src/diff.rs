//! Pixel comparison of two images: per-channel absolute differences, summary metrics, heat map.

use image::{Rgba, RgbaImage};

/// The comparison of two images of one size.
#[derive(Clone, Debug, PartialEq)]
pub struct DiffReport {
    /// Largest per-channel difference (0..=255).
    pub max: u8,
    /// Mean per-channel difference over all RGBA channels.
    pub mean: f64,
    /// Peak signal-to-noise ratio in dB over all RGBA channels (infinite when identical).
    pub psnr: f64,
    /// Pixels with some channel differing by more than the tolerance.
    pub differing: usize,
    /// All pixels.
    pub pixels: usize,
    /// The tolerance the count used.
    pub tolerance: u8,
}

impl DiffReport {
    /// Whether at most `max_differing` pixels differ beyond the tolerance.
    pub fn passes(&self, max_differing: usize) -> bool {
        self.differing <= max_differing
    }
}

/// Compares `expected` with `actual` channel by channel. `None` when their sizes differ.
///
/// ```
/// use warpmorph_core::compare;
/// let a = image::RgbaImage::from_pixel(4, 4, image::Rgba([10, 10, 10, 255]));
/// let mut b = a.clone();
/// b.put_pixel(1, 1, image::Rgba([14, 10, 10, 255]));
/// let r = compare(&a, &b, 1).unwrap();
/// assert_eq!((r.differing, r.max), (1, 4));
/// assert!(compare(&a, &image::RgbaImage::new(2, 2), 1).is_none());
/// ```
pub fn compare(expected: &RgbaImage, actual: &RgbaImage, tolerance: u8) -> Option<DiffReport> {
    if expected.dimensions() != actual.dimensions() {
        return None;
    }
    let (mut max, mut sum, mut sq, mut differing) = (0u8, 0u64, 0u64, 0usize);
    for (p, q) in expected.pixels().zip(actual.pixels()) {
        let mut worst = 0u8;
        for c in 0..4 {
            let d = p[c].abs_diff(q[c]);
            worst = worst.max(d);
            sum += d as u64;
            sq += (d as u64) * (d as u64);
        }
        max = max.max(worst);
        differing += (worst > tolerance) as usize;
    }
    let n = expected.as_raw().len().max(1) as f64;
    let mse = sq as f64 / n;
    Some(DiffReport {
        max,
        mean: sum as f64 / n,
        psnr: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0f64 * 255.0 / mse).log10()
        },
        differing,
        pixels: (expected.width() * expected.height()) as usize,
        tolerance,
    })
}

/// A picture of where and how much two images differ: the expected image dimmed to a quarter in
/// grey, and every pixel beyond the tolerance coloured from dark red (just over) through orange to
/// white (the largest difference found).
pub fn heatmap(expected: &RgbaImage, actual: &RgbaImage, tolerance: u8) -> Option<RgbaImage> {
    let report = compare(expected, actual, tolerance)?;
    let span = (report.max.saturating_sub(tolerance)).max(1) as f32;
    Some(RgbaImage::from_fn(
        expected.width(),
        expected.height(),
        |x, y| {
            let (p, q) = (expected.get_pixel(x, y), actual.get_pixel(x, y));
            let worst = (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap();
            if worst <= tolerance {
                let g = (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) / 4.0;
                let g = (g * p[3] as f32 / 255.0) as u8;
                return Rgba([g, g, g, 255]);
            }
            let v = (worst - tolerance) as f32 / span;
            let ramp = |lo: f32, hi: f32| ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
            let r = 128.0 + 127.0 * ramp(0.0, 0.33);
            let g = 255.0 * ramp(0.33, 0.8);
            let b = 255.0 * ramp(0.8, 1.0);
            Rgba([r as u8, g as u8, b as u8, 255])
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_known_difference() {
        let a = RgbaImage::from_pixel(2, 2, Rgba([10, 10, 10, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 1, Rgba([13, 10, 10, 255]));
        let r = compare(&a, &b, 0).unwrap();
        assert_eq!((r.max, r.differing, r.pixels), (3, 1, 4));
        assert!((r.mean - 3.0 / 16.0).abs() < 1e-12);
        let mse: f64 = 9.0 / 16.0;
        assert!((r.psnr - 10.0 * (65025.0 / mse).log10()).abs() < 1e-9);
        assert_eq!(compare(&a, &b, 3).unwrap().differing, 0);
        assert!(compare(&a, &a, 0).unwrap().psnr.is_infinite());
        assert!(compare(&a, &RgbaImage::new(3, 2), 0).is_none());
        let h = heatmap(&a, &b, 0).unwrap();
        assert_eq!(h.get_pixel(1, 1).0, [255, 255, 255, 255]);
        assert_eq!(h.get_pixel(0, 0).0[1], h.get_pixel(0, 0).0[0]);
    }
}
