//! Feature points and their descriptors: Shi–Tomasi corners on an image pyramid (scale-aware),
//! each with an orientation (the intensity centroid of its patch) and a descriptor (an 8x8
//! grid of samples around it, rotated with it, normalised to zero mean and unit length, so
//! that descriptors compare by normalised cross-correlation).

use crate::flow::Plane;
use rayon::prelude::*;

/// A feature point.
#[derive(Clone, Debug)]
pub struct Feature {
    /// x in full-resolution pixels.
    pub x: f32,
    /// y in full-resolution pixels.
    pub y: f32,
    /// Pyramid level it was found on (its scale is 2^level).
    pub level: usize,
    /// Corner strength (the structure tensor's smaller eigenvalue, normalised per level).
    pub strength: f32,
    /// The normalised descriptor.
    pub descriptor: [f32; DESCRIPTOR],
}

/// Descriptor length: an 8 x 8 grid.
pub const DESCRIPTOR: usize = 64;

/// Levels of the pyramid searched.
const LEVELS: usize = 3;

/// Radius of the descriptor's patch, in pixels of its level.
const RADIUS: f32 = 10.0;

/// Shi–Tomasi response of each pixel (window 5x5).
fn response(p: &Plane) -> Plane {
    let (gx, gy) = p.gradients();
    let (w, h) = (p.w, p.h);
    let mut xx = Plane::new(w, h);
    let mut xy = Plane::new(w, h);
    let mut yy = Plane::new(w, h);
    for i in 0..w * h {
        xx.data[i] = gx.data[i] * gx.data[i];
        xy.data[i] = gx.data[i] * gy.data[i];
        yy.data[i] = gy.data[i] * gy.data[i];
    }
    let (xx, xy, yy) = (xx.blur(), xy.blur(), yy.blur());
    let mut r = Plane::new(w, h);
    for i in 0..w * h {
        let (a, b, c) = (xx.data[i], xy.data[i], yy.data[i]);
        let tr = 0.5 * (a + c);
        let det = a * c - b * b;
        r.data[i] = tr - (tr * tr - det).max(0.0).sqrt();
    }
    r
}

/// The features of an image's grey plane: up to `per_level` of the strongest local maxima of
/// each level (3x3 non-maximum suppression, sub-pixel by a parabola), with descriptors.
pub fn features(plane: &Plane, per_level: usize) -> Vec<Feature> {
    let mut levels = vec![plane.blur()];
    for _ in 1..LEVELS {
        let next = levels.last().expect("one").halve().blur();
        if next.w < 32 || next.h < 32 {
            break;
        }
        levels.push(next);
    }
    let found: Vec<Vec<Feature>> = levels
        .par_iter()
        .enumerate()
        .map(|(level, img)| {
            let r = response(img);
            let margin = (RADIUS * std::f32::consts::SQRT_2).ceil() as usize + 2;
            let mut peaks = Vec::new();
            let top = r.data.iter().copied().fold(0.0f32, f32::max);
            for y in margin..img.h.saturating_sub(margin) {
                for x in margin..img.w.saturating_sub(margin) {
                    let v = r.data[y * img.w + x];
                    if v <= 0.01 * top {
                        continue;
                    }
                    let (xi, yi) = (x as isize, y as isize);
                    let mut is_max = true;
                    'n: for dy in -1..=1isize {
                        for dx in -1..=1isize {
                            if (dx, dy) != (0, 0) {
                                let o = r.at(xi + dx, yi + dy);
                                // Ties go to the first in scan order.
                                if o > v || (o == v && (dy < 0 || (dy == 0 && dx < 0))) {
                                    is_max = false;
                                    break 'n;
                                }
                            }
                        }
                    }
                    if is_max {
                        peaks.push((v, x, y));
                    }
                }
            }
            peaks.sort_by(|a, b| b.0.total_cmp(&a.0).then((a.2, a.1).cmp(&(b.2, b.1))));
            peaks.truncate(per_level);
            let scale = (1usize << level) as f32;
            peaks
                .into_iter()
                .map(|(v, x, y)| {
                    let (xi, yi) = (x as isize, y as isize);
                    let para = |m: f32, c: f32, p: f32| {
                        let d = m - 2.0 * c + p;
                        if d < 0.0 {
                            (0.5 * (m - p) / d).clamp(-0.5, 0.5)
                        } else {
                            0.0
                        }
                    };
                    let sx = para(r.at(xi - 1, yi), v, r.at(xi + 1, yi));
                    let sy = para(r.at(xi, yi - 1), v, r.at(xi, yi + 1));
                    let (lx, ly) = (x as f32 - sx, y as f32 - sy);
                    Feature {
                        x: (lx + 0.5) * scale - 0.5,
                        y: (ly + 0.5) * scale - 0.5,
                        level,
                        strength: v / top,
                        descriptor: describe(img, lx, ly),
                    }
                })
                .collect()
        })
        .collect();
    found.into_iter().flatten().collect()
}

/// The descriptor of the point (x, y) of a level image.
fn describe(img: &Plane, x: f32, y: f32) -> [f32; DESCRIPTOR] {
    // Orientation: from the point to its patch's intensity centroid.
    let (mut mx, mut my) = (0.0f32, 0.0f32);
    let r = RADIUS as isize;
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy <= r * r {
                let v = img.sample(x + dx as f32, y + dy as f32);
                mx += dx as f32 * v;
                my += dy as f32 * v;
            }
        }
    }
    let ang = my.atan2(mx);
    let (s, c) = ang.sin_cos();
    let mut d = [0.0f32; DESCRIPTOR];
    let step = 2.0 * RADIUS / 8.0;
    for j in 0..8 {
        for i in 0..8 {
            let (u, v) = ((i as f32 - 3.5) * step, (j as f32 - 3.5) * step);
            // The grid turned with the orientation; each sample the mean of a 2x2 spread.
            let (px, py) = (x + c * u - s * v, y + s * u + c * v);
            let q = step / 4.0;
            d[j * 8 + i] = 0.25
                * (img.sample(px - q, py - q)
                    + img.sample(px + q, py - q)
                    + img.sample(px - q, py + q)
                    + img.sample(px + q, py + q));
        }
    }
    let mean = d.iter().sum::<f32>() / DESCRIPTOR as f32;
    let mut norm = 0.0f32;
    for v in d.iter_mut() {
        *v -= mean;
        norm += *v * *v;
    }
    let norm = norm.sqrt().max(1e-6);
    for v in d.iter_mut() {
        *v /= norm;
    }
    d
}
