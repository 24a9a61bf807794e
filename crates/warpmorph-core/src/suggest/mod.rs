//! Suggested correspondences: feature points found in both images, matched by descriptor (a
//! ratio test and a mutual check), verified geometrically (RANSAC on a similarity, then each
//! match against its neighbours), refined to sub-pixel (Lucas–Kanade on a window), spread over
//! the image by a bucket grid, and thinned until the morph mesh folds nowhere.

mod features;

pub use features::{features, Feature, DESCRIPTOR};

use crate::flow::Plane;
use crate::geom::Point;
use crate::mesh::{border_points, Mesh};
use image::RgbaImage;
use rayon::prelude::*;

/// The settings of a suggestion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuggestSettings {
    /// How many pairs to suggest (at most).
    pub count: usize,
}

impl Default for SuggestSettings {
    fn default() -> Self {
        SuggestSettings { count: 80 }
    }
}

/// Fewest pairs worth suggesting.
pub const MIN_PAIRS: usize = 8;

/// Why no suggestion could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SuggestError {
    /// The images share too little.
    #[error("the images share too little to match: {found} pairs survived the checks (at least {MIN_PAIRS} are needed); place points by hand, or use feature lines")]
    TooFew {
        /// How many survived.
        found: usize,
    },
    /// An image too small to look for features in.
    #[error("the images must be at least 48x48 pixels to find features in")]
    TooSmall,
}

/// Suggested pairs: `a[i]` in the first image is `b[i]` in the second.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pairs {
    /// Points in the first image.
    pub a: Vec<Point>,
    /// The same features in the second.
    pub b: Vec<Point>,
}

/// A candidate match: indices of the features and their descriptor correlation.
#[derive(Clone, Copy, Debug)]
struct Match {
    a: Point,
    b: Point,
    score: f32,
}

/// Suggests up to `s.count` pairs between `a` and `b` (of any sizes).
pub fn suggest(a: &RgbaImage, b: &RgbaImage, s: &SuggestSettings) -> Result<Pairs, SuggestError> {
    if a.width().min(a.height()) < 48 || b.width().min(b.height()) < 48 {
        return Err(SuggestError::TooSmall);
    }
    let (pa, pb) = (Plane::luma(a), Plane::luma(b));
    let per_level = (s.count * 12).clamp(400, 1500);
    let (fa, fb) = rayon::join(|| features(&pa, per_level), || features(&pb, per_level));
    let matches = mutual_matches(&fa, &fb);
    let matches = ransac_similarity(&matches, (b.width(), b.height()));
    let matches = locally_consistent(&matches);
    let matches = refine(&pa.blur(), &pb.blur(), &matches);
    let chosen = spread(&matches, (a.width(), a.height()), s.count);
    let pairs = unfold(chosen, (a.width(), a.height()), (b.width(), b.height()));
    if pairs.a.len() < MIN_PAIRS {
        return Err(SuggestError::TooFew {
            found: pairs.a.len(),
        });
    }
    Ok(pairs)
}

fn ncc(x: &[f32; DESCRIPTOR], y: &[f32; DESCRIPTOR]) -> f32 {
    x.iter().zip(y).map(|(p, q)| p * q).sum()
}

/// For each feature, its best and second-best correlations in the other set.
fn best_two(from: &[Feature], to: &[Feature]) -> Vec<(usize, f32, f32)> {
    from.par_iter()
        .map(|f| {
            let (mut bi, mut b1, mut b2) = (usize::MAX, -2.0f32, -2.0f32);
            for (j, g) in to.iter().enumerate() {
                let c = ncc(&f.descriptor, &g.descriptor);
                if c > b1 {
                    (b2, b1, bi) = (b1, c, j);
                } else if c > b2 {
                    b2 = c;
                }
            }
            (bi, b1, b2)
        })
        .collect()
}

/// Matches that pass the ratio test (distance to the best under 0.85 of the second's) and the
/// mutual check (each is the other's best).
fn mutual_matches(fa: &[Feature], fb: &[Feature]) -> Vec<Match> {
    if fa.is_empty() || fb.is_empty() {
        return Vec::new();
    }
    let ab = best_two(fa, fb);
    let ba = best_two(fb, fa);
    let dist = |c: f32| (2.0 - 2.0 * c).max(0.0).sqrt();
    ab.iter()
        .enumerate()
        .filter(|&(i, &(j, c1, c2))| {
            j != usize::MAX && ba[j].0 == i && c1 > 0.6 && dist(c1) < 0.85 * dist(c2)
        })
        .map(|(i, &(j, c1, _))| Match {
            a: Point::new(fa[i].x as f64, fa[i].y as f64),
            b: Point::new(fb[j].x as f64, fb[j].y as f64),
            score: c1,
        })
        .collect()
}

/// A similarity z -> m·z + t in complex numbers: (m, t) as ((mr, mi), (tx, ty)).
type Similarity = ((f64, f64), (f64, f64));

fn apply(s: &Similarity, p: Point) -> Point {
    let ((mr, mi), (tx, ty)) = *s;
    Point::new(mr * p.x - mi * p.y + tx, mi * p.x + mr * p.y + ty)
}

/// The least-squares similarity sending `m.a` to `m.b` over `ms`.
fn fit_similarity(ms: &[&Match]) -> Option<Similarity> {
    let n = ms.len() as f64;
    if ms.len() < 2 {
        return None;
    }
    let (ca, cb) = ms
        .iter()
        .fold((Point::new(0.0, 0.0), Point::new(0.0, 0.0)), |(x, y), m| {
            (
                Point::new(x.x + m.a.x / n, x.y + m.a.y / n),
                Point::new(y.x + m.b.x / n, y.y + m.b.y / n),
            )
        });
    let (mut num_r, mut num_i, mut den) = (0.0, 0.0, 0.0);
    for m in ms {
        let (ax, ay) = (m.a.x - ca.x, m.a.y - ca.y);
        let (bx, by) = (m.b.x - cb.x, m.b.y - cb.y);
        // b ≈ m·a: m = Σ b·conj(a) / Σ |a|².
        num_r += bx * ax + by * ay;
        num_i += by * ax - bx * ay;
        den += ax * ax + ay * ay;
    }
    if den <= 1e-9 {
        return None;
    }
    let (mr, mi) = (num_r / den, num_i / den);
    let t = (
        cb.x - (mr * ca.x - mi * ca.y),
        cb.y - (mi * ca.x + mr * ca.y),
    );
    Some(((mr, mi), t))
}

/// The matches consistent with one similarity (RANSAC, 400 deterministic draws), within 4 %
/// of B's diagonal: the same subject bent or posed differently still passes; a match across
/// the image does not.
fn ransac_similarity(ms: &[Match], size_b: (u32, u32)) -> Vec<Match> {
    if ms.len() < MIN_PAIRS {
        return ms.to_vec();
    }
    let tol = (0.04 * (size_b.0 as f64).hypot(size_b.1 as f64)).max(4.0);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let inliers = |s: &Similarity| -> Vec<usize> {
        (0..ms.len())
            .filter(|&k| apply(s, ms[k].a).distance(ms[k].b) <= tol)
            .collect()
    };
    let mut best: Vec<usize> = Vec::new();
    for _ in 0..400 {
        let (i, j) = (next(ms.len()), next(ms.len()));
        if i == j || ms[i].a.distance(ms[j].a) < 10.0 {
            continue;
        }
        if let Some(s) = fit_similarity(&[&ms[i], &ms[j]]) {
            let inl = inliers(&s);
            if inl.len() > best.len() {
                best = inl;
            }
        }
    }
    // Refit on the inliers once.
    let chosen: Vec<&Match> = best.iter().map(|&k| &ms[k]).collect();
    if let Some(s) = fit_similarity(&chosen) {
        best = inliers(&s);
    }
    best.into_iter().map(|k| ms[k]).collect()
}

/// The matches whose displacement agrees with the median of their 8 nearest neighbours' (in
/// A) within 3 px plus a quarter of that median's length.
fn locally_consistent(ms: &[Match]) -> Vec<Match> {
    let disp: Vec<(f64, f64)> = ms.iter().map(|m| (m.b.x - m.a.x, m.b.y - m.a.y)).collect();
    (0..ms.len())
        .filter(|&i| {
            let mut near: Vec<(f64, usize)> = (0..ms.len())
                .filter(|&j| j != i)
                .map(|j| (ms[i].a.distance(ms[j].a), j))
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            near.truncate(8);
            if near.len() < 3 {
                return false;
            }
            let median = |k: fn(&(f64, f64)) -> f64| {
                let mut v: Vec<f64> = near.iter().map(|&(_, j)| k(&disp[j])).collect();
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let (mx, my) = (median(|d| d.0), median(|d| d.1));
            let off = (disp[i].0 - mx).hypot(disp[i].1 - my);
            off <= 3.0 + 0.25 * mx.hypot(my)
        })
        .map(|i| ms[i])
        .collect()
}

/// Each match's B position refined by Lucas–Kanade (translation, a 15x15 window, at full
/// resolution); matches that drift more than 3 px, or whose window is flat, are dropped.
fn refine(pa: &Plane, pb: &Plane, ms: &[Match]) -> Vec<Match> {
    const R: isize = 7;
    let (gx, gy) = pb.gradients();
    ms.par_iter()
        .filter_map(|m| {
            let (ax, ay) = (m.a.x as f32, m.a.y as f32);
            let (mut bx, mut by) = (m.b.x as f32, m.b.y as f32);
            for _ in 0..12 {
                let (mut h11, mut h12, mut h22, mut e1, mut e2) = (0.0f32, 0.0, 0.0, 0.0, 0.0);
                for dy in -R..=R {
                    for dx in -R..=R {
                        let (ox, oy) = (dx as f32, dy as f32);
                        let t = pa.sample(ax + ox, ay + oy);
                        let (qx, qy) = (bx + ox, by + oy);
                        let i = pb.sample(qx, qy);
                        let (u, v) = (gx.sample(qx, qy), gy.sample(qx, qy));
                        let e = t - i;
                        h11 += u * u;
                        h12 += u * v;
                        h22 += v * v;
                        e1 += u * e;
                        e2 += v * e;
                    }
                }
                let det = h11 * h22 - h12 * h12;
                if det <= 1e-3 * (h11 + h22).powi(2).max(1e-9) {
                    return None;
                }
                let dx = (h22 * e1 - h12 * e2) / det;
                let dy = (h11 * e2 - h12 * e1) / det;
                bx += dx;
                by += dy;
                if dx * dx + dy * dy < 1e-4 {
                    break;
                }
            }
            let moved = (bx as f64 - m.b.x).hypot(by as f64 - m.b.y);
            let inside =
                bx >= 0.0 && by >= 0.0 && bx <= (pb.w - 1) as f32 && by <= (pb.h - 1) as f32;
            (moved <= 3.0 && inside).then_some(Match {
                b: Point::new(bx as f64, by as f64),
                ..*m
            })
        })
        .collect()
}

/// Up to `count` matches spread over A by a bucket grid: the best of every bucket first, then
/// the second best of every bucket, and so on; never two points within 4 px in either image.
fn spread(ms: &[Match], size: (u32, u32), count: usize) -> Vec<Match> {
    let g = ((count as f64).sqrt().ceil() as usize).max(1);
    let mut buckets: Vec<Vec<Match>> = vec![Vec::new(); g * g];
    for m in ms {
        let bx = ((m.a.x + 0.5) / size.0 as f64 * g as f64).clamp(0.0, g as f64 - 1.0) as usize;
        let by = ((m.a.y + 0.5) / size.1 as f64 * g as f64).clamp(0.0, g as f64 - 1.0) as usize;
        buckets[by * g + bx].push(*m);
    }
    for b in &mut buckets {
        b.sort_by(|p, q| {
            q.score
                .total_cmp(&p.score)
                .then(p.a.x.total_cmp(&q.a.x))
                .then(p.a.y.total_cmp(&q.a.y))
        });
    }
    let mut out: Vec<Match> = Vec::new();
    let deepest = buckets.iter().map(Vec::len).max().unwrap_or(0);
    'rounds: for round in 0..deepest {
        for b in &buckets {
            if let Some(m) = b.get(round) {
                if out
                    .iter()
                    .all(|o| o.a.distance(m.a) >= 4.0 && o.b.distance(m.b) >= 4.0)
                {
                    out.push(*m);
                    if out.len() == count {
                        break 'rounds;
                    }
                }
            }
        }
    }
    out
}

/// The pairs with the worst offender dropped until the morph mesh (with the 8 border points of
/// each image) folds nowhere.
fn unfold(mut ms: Vec<Match>, size_a: (u32, u32), size_b: (u32, u32)) -> Pairs {
    loop {
        let mut pa: Vec<Point> = ms.iter().map(|m| m.a).collect();
        let mut pb: Vec<Point> = ms.iter().map(|m| m.b).collect();
        let n = pa.len();
        pa.extend(border_points(size_a.0, size_a.1));
        // B's border points in B's frame; the morph meets them there after any resize.
        pb.extend(border_points(size_b.0, size_b.1));
        let Ok(mesh) = Mesh::for_morph(pa.clone(), pb.clone()) else {
            // Degenerate (too few or collinear): drop the last and try again.
            if ms.pop().is_none() {
                return Pairs::default();
            }
            continue;
        };
        let folds = mesh.fold_overs();
        if folds.is_empty() {
            pa.truncate(n);
            pb.truncate(n);
            return Pairs { a: pa, b: pb };
        }
        let mut count = vec![0usize; n];
        for t in &folds {
            for &v in t {
                if (v as usize) < n {
                    count[v as usize] += 1;
                }
            }
        }
        // The worst offender: most folded triangles, then the weakest match.
        let worst = (0..n)
            .max_by(|&i, &j| {
                count[i]
                    .cmp(&count[j])
                    .then(ms[j].score.total_cmp(&ms[i].score))
                    .then(j.cmp(&i))
            })
            .expect("a folded triangle has a user point");
        if count[worst] == 0 {
            // Only border points fold: nothing of ours to drop.
            pa.truncate(n);
            pb.truncate(n);
            return Pairs { a: pa, b: pb };
        }
        ms.remove(worst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_fit_recovers_a_similarity() {
        let s: Similarity = ((0.9, 0.2), (5.0, -3.0));
        let ms: Vec<Match> = [(0.0, 0.0), (10.0, 3.0), (-4.0, 8.0)]
            .iter()
            .map(|&(x, y)| {
                let a = Point::new(x, y);
                Match {
                    a,
                    b: apply(&s, a),
                    score: 1.0,
                }
            })
            .collect();
        let refs: Vec<&Match> = ms.iter().collect();
        let f = fit_similarity(&refs).unwrap();
        assert!((f.0 .0 - 0.9).abs() < 1e-12 && (f.1 .1 + 3.0).abs() < 1e-12);
    }
}
