//! The benches' shared random field: 62 points over a square image, each moved up to ±15 px,
//! plus the 8 border points (70 in all), from a fixed LCG so that every run sees the same field.

use warpmorph_core::geom::Point;
use warpmorph_core::mesh::border_points;

pub use warpmorph_core::testutil::Lcg;

/// The 70 points (source, moved) of a `size`² image, drawn from `rng` (seed 99 in the benches).
pub fn random_70(size: u32, rng: &mut Lcg) -> (Vec<Point>, Vec<Point>) {
    let span = size as f64 - 80.0;
    let mut src: Vec<Point> = (0..62)
        .map(|_| Point::new(40.0 + rng.unit() * span, 40.0 + rng.unit() * span))
        .collect();
    let mut dst: Vec<Point> = src
        .iter()
        .map(|p| {
            Point::new(
                p.x + (rng.unit() - 0.5) * 30.0,
                p.y + (rng.unit() - 0.5) * 30.0,
            )
        })
        .collect();
    src.extend(border_points(size, size));
    dst.extend(border_points(size, size));
    (src, dst)
}
