//! Vertex correspondence between two outlines. Outlines of the same curve structure pair
//! segment by segment, so their Bézier control points can be interpolated directly (the
//! lecture's S(u, v) = (1 - b(v))P(u) + b(v)Q(u): a circle stays a circle). Otherwise both are
//! resampled by arc length to one vertex count (pieces at most `max_segment` long), made to run
//! the same way round, and the cyclic start (and, unless forbidden, the direction) that minimises
//! the summed squared distance between paired vertices is chosen by trying every one.

use super::{Seg, Subpath};
use warpmorph_core::geom::Point;

/// Outlines of more segments than this are not aligned segment by segment (resampled instead).
pub const SAME_STRUCTURE_MAX: usize = 2000;

/// Whether two outlines can be interpolated segment by segment as they stand.
pub fn same_structure(a: &Subpath, b: &Subpath) -> bool {
    a.closed == b.closed
        && a.segs.len() == b.segs.len()
        && a.segs
            .iter()
            .zip(&b.segs)
            .all(|(x, y)| std::mem::discriminant(x) == std::mem::discriminant(y))
}

/// The closed outline started at its `r`-th segment end instead (the same outline).
pub fn rotate_subpath(sp: &Subpath, r: usize) -> Subpath {
    let n = sp.segs.len();
    if r % n == 0 {
        return sp.clone();
    }
    let start = sp.segs[r % n - 1].end();
    Subpath {
        start,
        segs: (0..n).map(|k| sp.segs[(r + k) % n]).collect(),
        closed: sp.closed,
    }
}

/// The outline traversed the other way (control points swap within each cubic).
pub fn reverse_subpath(sp: &Subpath) -> Subpath {
    let mut nodes = vec![sp.start];
    nodes.extend(sp.segs.iter().map(|s| s.end()));
    let n = sp.segs.len();
    let segs = (0..n)
        .rev()
        .map(|k| match sp.segs[k] {
            Seg::Line(_) => Seg::Line(nodes[k]),
            Seg::Cubic(c1, c2, _) => Seg::Cubic(c2, c1, nodes[k]),
        })
        .collect();
    Subpath {
        start: *nodes.last().unwrap(),
        segs,
        closed: sp.closed,
    }
}

fn control_cost(a: &Subpath, b: &Subpath) -> f64 {
    let pts = |s: &Subpath| -> Vec<Point> {
        std::iter::once(s.start)
            .chain(s.segs.iter().flat_map(|g| match *g {
                Seg::Line(p) => vec![p],
                Seg::Cubic(c1, c2, p) => vec![c1, c2, p],
            }))
            .collect()
    };
    pts(a)
        .iter()
        .zip(pts(b))
        .map(|(p, q)| (*p - q).dot(*p - q))
        .sum()
}

/// A closed outline with its closing edge as an explicit line (so its segments form a full cycle).
pub fn explicit_close(sp: &Subpath) -> Subpath {
    let mut out = sp.clone();
    if sp.closed && sp.segs.last().is_some_and(|s| s.end() != sp.start) {
        out.segs.push(Seg::Line(sp.start));
    }
    out
}

/// `a` and `b` with explicit closing edges, `b` rotated (and, when allowed, reversed) to the
/// same-structure arrangement closest to `a` (closed outlines; open ones are only ever
/// reversed). `None` when no arrangement has `a`'s structure.
pub fn align_same_structure(
    a: &Subpath,
    b: &Subpath,
    allow_reverse: bool,
) -> Option<(Subpath, Subpath)> {
    // Every rotation is tried against every control point: quadratic, so outlines of many
    // segments are matched by resampling instead.
    if a.segs.len().max(b.segs.len()) > SAME_STRUCTURE_MAX {
        return None;
    }
    let (a, b) = (&explicit_close(a), &explicit_close(b));
    let mut candidates = vec![b.clone()];
    if allow_reverse {
        candidates.push(reverse_subpath(b));
    }
    let mut best: Option<(f64, Subpath)> = None;
    for c in candidates {
        let rotations = if b.closed { b.segs.len() } else { 1 };
        for r in 0..rotations {
            let cand = rotate_subpath(&c, r);
            if !same_structure(a, &cand) {
                continue;
            }
            let cost = control_cost(a, &cand);
            if best.as_ref().is_none_or(|(c0, _)| cost < *c0) {
                best = Some((cost, cand));
            }
        }
    }
    best.map(|(_, s)| (a.clone(), s))
}

/// How closely [`dense`] follows curves, in user units.
pub const DENSE_TOLERANCE: f64 = 0.01;

/// A dense polyline along the outline, within [`DENSE_TOLERANCE`] of its curves (closed
/// outlines end back at their start).
pub fn dense(sp: &Subpath) -> Vec<Point> {
    sp.flatten(DENSE_TOLERANCE)
}

/// Length of a polyline.
pub fn length(pts: &[Point]) -> f64 {
    pts.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// `n` points at equal arc-length spacing along a polyline: for a closed one (ending at its
/// start) the start is not repeated; an open one includes both ends.
pub fn resample(pts: &[Point], n: usize, closed: bool) -> Vec<Point> {
    let total = length(pts);
    let steps = if closed { n } else { n - 1 }.max(1);
    let mut out = Vec::with_capacity(n);
    let (mut seg, mut seg_start) = (0usize, 0.0f64);
    for k in 0..n {
        let target = total * k as f64 / steps as f64;
        while seg + 2 < pts.len() && seg_start + pts[seg].distance(pts[seg + 1]) < target {
            seg_start += pts[seg].distance(pts[seg + 1]);
            seg += 1;
        }
        let l = pts[seg].distance(pts[seg + 1]).max(1e-300);
        out.push(pts[seg].lerp(pts[seg + 1], ((target - seg_start) / l).clamp(0.0, 1.0)));
    }
    out
}

/// Twice the signed area of a closed polygon (positive: clockwise on screen, y down), by the
/// shoelace formula.
pub fn area2(p: &[Point]) -> f64 {
    (0..p.len())
        .map(|i| p[i].to_vec2().cross(p[(i + 1) % p.len()].to_vec2()))
        .sum()
}

/// The centroid of a polygon's vertices.
pub fn centroid(p: &[Point]) -> Point {
    let n = p.len().max(1) as f64;
    Point::new(
        p.iter().map(|q| q.x).sum::<f64>() / n,
        p.iter().map(|q| q.y).sum::<f64>() / n,
    )
}

/// Summed squared distance between `a` and `b` rotated to start at `offset` (optionally reversed).
pub fn cost(a: &[Point], b: &[Point], offset: usize, reversed: bool) -> f64 {
    let n = b.len();
    (0..a.len())
        .map(|i| {
            let j = if reversed {
                (offset + n - i % n) % n
            } else {
                (offset + i) % n
            };
            let d = a[i] - b[j];
            d.dot(d)
        })
        .sum()
}

/// Below this many vertices the cyclic cross-correlation is summed directly; from it on, by FFT.
const FFT_FROM: usize = 128;

/// `corr[k] = Σ_i a_i · seq_{(i + k) mod n}` for every cyclic shift k (dot products of points).
fn cyclic_correlation(a: &[Point], seq: &[Point]) -> Vec<f64> {
    let n = a.len();
    if n < FFT_FROM {
        let (ax, ay): (Vec<f64>, Vec<f64>) = a.iter().map(|p| (p.x, p.y)).unzip();
        let (bx, by): (Vec<f64>, Vec<f64>) =
            seq.iter().chain(seq.iter()).map(|p| (p.x, p.y)).unzip();
        return (0..n)
            .map(|k| {
                let (sx, sy) = (&bx[k..k + n], &by[k..k + n]);
                ax.iter().zip(sx).map(|(p, q)| p * q).sum::<f64>()
                    + ay.iter().zip(sy).map(|(p, q)| p * q).sum::<f64>()
            })
            .collect();
    }
    // As complex numbers A = ax + i·ay, B = bx + i·by: Re(conj(A_i)·B_(i+k)) is the dot
    // product, and Σ_i conj(A_i)·B_(i+k) = IFFT(conj(FFT A)·FFT B)_k / n.
    use rustfft::{num_complex::Complex, FftPlanner};
    let mut planner = FftPlanner::<f64>::new();
    let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let mut fa: Vec<Complex<f64>> = a.iter().map(|p| Complex::new(p.x, p.y)).collect();
    let mut fb: Vec<Complex<f64>> = seq.iter().map(|p| Complex::new(p.x, p.y)).collect();
    fwd.process(&mut fa);
    fwd.process(&mut fb);
    let mut prod: Vec<Complex<f64>> = fa.iter().zip(&fb).map(|(x, y)| x.conj() * y).collect();
    inv.process(&mut prod);
    prod.iter().map(|c| c.re / n as f64).collect()
}

/// `b` reordered to best match `a` vertex for vertex: every cyclic start, and both directions
/// when `allow_reverse`. Returns the reordered copy, its start and whether it was reversed.
///
/// Σ|a_i - b_j|² = Σ|a|² + Σ|b|² - 2 Σ a_i·b_j, so only the cross term depends on the start: a
/// cyclic cross-correlation, summed directly for short outlines and by FFT (O(n log n)) for
/// long ones.
pub fn best_rotation(a: &[Point], b: &[Point], allow_reverse: bool) -> (Vec<Point>, usize, bool) {
    let n = b.len();
    assert_eq!(a.len(), n);
    let mut best = (f64::NEG_INFINITY, 0usize, false);
    for reversed in [false, true] {
        if reversed && !allow_reverse {
            continue;
        }
        // Order of b as read by a start of 0: forward b[i], reversed b[(n - i) % n].
        let seq: Vec<Point> = (0..n)
            .map(|i| if reversed { b[(n - i) % n] } else { b[i] })
            .collect();
        for (k, dot) in cyclic_correlation(a, &seq).into_iter().enumerate() {
            // Start offset in b's own indexing: forward k, reversed (n - k) % n.
            let offset = if reversed { (n - k) % n } else { k };
            if dot > best.0 {
                best = (dot, offset, reversed);
            }
        }
    }
    let (_, offset, reversed) = best;
    let out = (0..n)
        .map(|i| {
            if reversed {
                b[(offset + n - i) % n]
            } else {
                b[(offset + i) % n]
            }
        })
        .collect();
    (out, offset, reversed)
}

/// A pair of vertex lists of one length describing the two outlines, start and direction matched.
#[derive(Clone, Debug, PartialEq)]
pub struct Matched {
    /// Vertices of the first outline.
    pub a: Vec<Point>,
    /// The corresponding vertices of the second.
    pub b: Vec<Point>,
    /// Whether the outlines are closed.
    pub closed: bool,
}

/// Resamples and matches two outlines (see the module documentation).
pub fn match_outlines(a: &Subpath, b: &Subpath, max_segment: f64, allow_reverse: bool) -> Matched {
    let (da, db) = (dense(a), dense(b));
    let (la, lb) = (length(&da), length(&db));
    let n = ((la.max(lb) / max_segment.max(1e-3)).ceil() as usize).clamp(3, 100_000);
    let closed = a.closed && b.closed;
    let ra = resample(&da, n, closed);
    let mut rb = resample(&db, n, closed);
    if closed {
        // Same way round first, then the best start (and direction, if allowed).
        if area2(&ra).signum() != area2(&rb).signum() {
            rb.reverse();
        }
        rb = best_rotation(&ra, &rb, allow_reverse).0;
    } else if allow_reverse && cost(&ra, &rb, 0, false) > cost(&ra, &rb, n - 1, true) {
        rb.reverse();
    }
    Matched {
        a: ra,
        b: rb,
        closed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(p: &[(f64, f64)]) -> Subpath {
        Subpath {
            start: Point::new(p[0].0, p[0].1),
            segs: p[1..]
                .iter()
                .map(|&(x, y)| Seg::Line(Point::new(x, y)))
                .collect(),
            closed: true,
        }
    }

    #[test]
    fn a_hundred_thousand_vertex_match_finds_the_turn() {
        let ring = |n: usize, r: f64, phase: f64| -> Vec<Point> {
            (0..n)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / n as f64 + phase;
                    Point::new(r * t.cos() * (1.0 + 0.1 * (5.0 * t).sin()), r * t.sin())
                })
                .collect()
        };
        let (a, b) = (ring(100_000, 500.0, 0.0), ring(100_000, 520.0, 1.0));
        let (_, offset, reversed) = best_rotation(&a, &b, true);
        // b is a turned by one radian: the best start undoes the turn.
        let want = (100_000.0 - 100_000.0 / std::f64::consts::TAU) as usize;
        assert!(
            !reversed && offset.abs_diff(want) <= 2,
            "{offset} vs {want}"
        );
    }

    #[test]
    fn resampling_spaces_points_evenly_by_arc_length() {
        let sq = dense(&poly(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]));
        assert_eq!(length(&sq), 40.0);
        let r = resample(&sq, 8, true);
        assert_eq!(r.len(), 8);
        assert_eq!(r[1], Point::new(5.0, 0.0));
        assert_eq!(r[2], Point::new(10.0, 0.0));
        assert_eq!(r[5], Point::new(5.0, 10.0));
    }

    #[test]
    fn the_chosen_rotation_is_the_minimum_over_all_rotations() {
        let mut g = warpmorph_core::testutil::Lcg::new(3);
        let mut rnd = || g.unit();
        for case in 0..60 {
            // Short ones summed directly, long ones by FFT.
            let n = if case % 3 == 0 {
                FFT_FROM + (rnd() * 300.0) as usize
            } else {
                5 + (rnd() * 40.0) as usize
            };
            let a: Vec<Point> = (0..n)
                .map(|_| Point::new(rnd() * 100.0, rnd() * 100.0))
                .collect();
            let b: Vec<Point> = (0..n)
                .map(|_| Point::new(rnd() * 100.0, rnd() * 100.0))
                .collect();
            for allow in [false, true] {
                let (best, _, _) = best_rotation(&a, &b, allow);
                let chosen: f64 = a
                    .iter()
                    .zip(&best)
                    .map(|(p, q)| (*p - *q).dot(*p - *q))
                    .sum();
                let mut brute = f64::INFINITY;
                for rev in [false, true] {
                    if rev && !allow {
                        continue;
                    }
                    for off in 0..n {
                        let c: f64 = (0..n)
                            .map(|i| {
                                let j = if rev {
                                    (off + n - i) % n
                                } else {
                                    (off + i) % n
                                };
                                (a[i] - b[j]).dot(a[i] - b[j])
                            })
                            .sum();
                        brute = brute.min(c);
                    }
                }
                assert!(
                    (chosen - brute).abs() < 1e-9 * brute.max(1.0),
                    "n {n}: {chosen} vs {brute}"
                );
            }
        }
    }
}
