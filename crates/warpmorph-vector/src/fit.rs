//! Cubic Bézier curves fitted to a polyline's vertices (Schneider's algorithm, Graphics Gems
//! 1990: least-squares cubics with fixed end tangents, Newton reparametrisation, split at the
//! worst vertex until every vertex lies within the tolerance). Vertices where the outline turns
//! sharply are kept as corners; elsewhere the pieces join with one tangent, so the result is
//! smooth where the vertices were.

use super::{Seg, Subpath};
use warpmorph_core::geom::{Point, Vec2};

/// Turning angle (radians) above which a vertex is a corner: about 40°.
const CORNER: f64 = 0.7;

fn unit(v: Vec2) -> Vec2 {
    let l = v.length();
    if l > 0.0 {
        v * (1.0 / l)
    } else {
        Vec2::new(0.0, 0.0)
    }
}

fn bez(c: &[Point; 4], t: f64) -> Point {
    let s = 1.0 - t;
    let (a, b, cc, d) = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t);
    Point::new(
        a * c[0].x + b * c[1].x + cc * c[2].x + d * c[3].x,
        a * c[0].y + b * c[1].y + cc * c[2].y + d * c[3].y,
    )
}

/// First and second derivatives at `t`.
fn derivs(c: &[Point; 4], t: f64) -> (Vec2, Vec2) {
    let s = 1.0 - t;
    let d1 = (c[1] - c[0]) * (3.0 * s * s)
        + (c[2] - c[1]) * (6.0 * s * t)
        + (c[3] - c[2]) * (3.0 * t * t);
    let d2 =
        ((c[2] - c[1]) - (c[1] - c[0])) * (6.0 * s) + ((c[3] - c[2]) - (c[2] - c[1])) * (6.0 * t);
    (d1, d2)
}

/// The least-squares cubic through `p` (first and last fixed) with end tangents `t1`, `t2`
/// (pointing inwards) at parameters `u`.
fn generate(p: &[Point], u: &[f64], t1: Vec2, t2: Vec2) -> [Point; 4] {
    let (first, last) = (p[0], p[p.len() - 1]);
    let (mut c00, mut c01, mut c11, mut x0, mut x1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (q, &t) in p.iter().zip(u) {
        let s = 1.0 - t;
        let (b0, b1, b2, b3) = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t);
        let (a1, a2) = (t1 * b1, t2 * b2);
        c00 += a1.dot(a1);
        c01 += a1.dot(a2);
        c11 += a2.dot(a2);
        let tmp = *q
            - Point::new(
                first.x * (b0 + b1) + last.x * (b2 + b3),
                first.y * (b0 + b1) + last.y * (b2 + b3),
            );
        x0 += a1.dot(tmp);
        x1 += a2.dot(tmp);
    }
    let det = c00 * c11 - c01 * c01;
    let chord = last.distance(first);
    let (mut al, mut ar) = if det.abs() > 1e-12 * (c00 * c11).max(1e-300) {
        ((x0 * c11 - x1 * c01) / det, (c00 * x1 - c01 * x0) / det)
    } else {
        (chord / 3.0, chord / 3.0)
    };
    // Degenerate or backwards handles: Wu and Barsky's heuristic.
    let eps = 1e-6 * chord;
    if !(al > eps && ar > eps && al.is_finite() && ar.is_finite()) {
        al = chord / 3.0;
        ar = chord / 3.0;
    }
    [first, first + t1 * al, last + t2 * ar, last]
}

/// The largest squared distance from a vertex to the curve at its parameter, and where.
fn max_error(p: &[Point], c: &[Point; 4], u: &[f64]) -> (f64, usize) {
    let mut worst = (0.0, p.len() / 2);
    for i in 1..p.len() - 1 {
        let d = bez(c, u[i]).distance(p[i]).powi(2);
        if d >= worst.0 {
            worst = (d, i);
        }
    }
    worst
}

fn reparametrise(p: &[Point], c: &[Point; 4], u: &mut [f64]) {
    for (q, t) in p.iter().zip(u.iter_mut()) {
        let (d1, d2) = derivs(c, *t);
        let diff = bez(c, *t) - *q;
        let num = diff.dot(d1);
        let den = d1.dot(d1) + diff.dot(d2);
        if den.abs() > 1e-12 {
            *t = (*t - num / den).clamp(0.0, 1.0);
        }
    }
}

fn chord_params(p: &[Point]) -> Vec<f64> {
    let mut u = vec![0.0];
    for w in p.windows(2) {
        u.push(u.last().unwrap() + w[0].distance(w[1]));
    }
    let total = *u.last().unwrap();
    if total > 0.0 {
        for v in &mut u {
            *v /= total;
        }
    }
    u
}

/// Cubics through the run `p` (at least two vertices) with inward end tangents `t1`, `t2`,
/// every vertex within `tol` of them, appended to `out`.
fn fit_run(p: &[Point], t1: Vec2, t2: Vec2, tol: f64, depth: u32, out: &mut Vec<[Point; 4]>) {
    let n = p.len();
    if n == 2 {
        let d = p[0].distance(p[1]) / 3.0;
        out.push([p[0], p[0] + t1 * d, p[1] + t2 * d, p[1]]);
        return;
    }
    let mut u = chord_params(p);
    let mut c = generate(p, &u, t1, t2);
    let (mut err, mut split) = max_error(p, &c, &u);
    let tol2 = tol * tol;
    if err > tol2 && err < 400.0 * tol2 {
        for _ in 0..24 {
            reparametrise(p, &c, &mut u);
            c = generate(p, &u, t1, t2);
            (err, split) = max_error(p, &c, &u);
            if err <= tol2 {
                break;
            }
        }
    }
    if err <= tol2 || depth > 40 {
        out.push(c);
        return;
    }
    let split = split.clamp(1, n - 2);
    let centre = unit(p[split - 1] - p[split + 1]);
    fit_run(&p[..=split], t1, centre, tol, depth + 1, out);
    fit_run(&p[split..], -centre, t2, tol, depth + 1, out);
}

/// Whether the outline turns by more than [`CORNER`] at `b` (coming from `a`, going to `c`).
fn is_corner(a: Point, b: Point, c: Point) -> bool {
    let (u, v) = (unit(b - a), unit(c - b));
    u.cross(v).atan2(u.dot(v)).abs() > CORNER
}

/// The outline through `pts` (a closed one does not repeat its start) as cubics that pass
/// within `tol` of every vertex, with corners where it turns sharply.
pub fn fit_outline(pts: &[Point], closed: bool, tol: f64) -> Subpath {
    // Drop repeated vertices (they have no direction).
    let mut p: Vec<Point> = Vec::with_capacity(pts.len());
    for &q in pts {
        if p.last() != Some(&q) {
            p.push(q);
        }
    }
    if closed && p.len() > 1 && p.first() == p.last() {
        p.pop();
    }
    let n = p.len();
    if n < 3 {
        return Subpath::polyline(if p.is_empty() { pts } else { &p }, closed);
    }
    let at = |i: isize| p[i.rem_euclid(n as isize) as usize];
    let corner = |i: usize| {
        if !closed && (i == 0 || i == n - 1) {
            return true;
        }
        is_corner(at(i as isize - 1), p[i], at(i as isize + 1))
    };
    let corners: Vec<usize> = (0..n).filter(|&i| corner(i)).collect();
    // A closed outline without corners starts at vertex 0 with a centred tangent there.
    let smooth_closed = closed && corners.is_empty();
    let stops: Vec<usize> = if smooth_closed { vec![0] } else { corners };
    let tangent_out = |i: usize| {
        if corner(i) && !smooth_closed {
            unit(at(i as isize + 1) - p[i])
        } else {
            unit(at(i as isize + 1) - at(i as isize - 1))
        }
    };
    let tangent_in = |i: usize| {
        if corner(i) && !smooth_closed {
            unit(at(i as isize - 1) - p[i])
        } else {
            unit(at(i as isize - 1) - at(i as isize + 1))
        }
    };
    let mut cubics = Vec::new();
    let runs = if closed { stops.len() } else { stops.len() - 1 };
    for k in 0..runs {
        let (s, e) = (stops[k], stops[(k + 1) % stops.len()]);
        let mut run: Vec<Point> = Vec::new();
        let mut i = s;
        loop {
            run.push(p[i]);
            if i == e && run.len() > 1 {
                break;
            }
            i = (i + 1) % n;
            if i == e {
                run.push(p[i]);
                break;
            }
        }
        fit_run(&run, tangent_out(s), tangent_in(e), tol, 0, &mut cubics);
    }
    let start = cubics.first().map_or(p[0], |c| c[0]);
    Subpath {
        start,
        segs: cubics
            .iter()
            .map(|c| {
                // Straight pieces stay lines.
                let chord = c[3] - c[0];
                let len = chord.length();
                let off = |q: Point| ((q - c[0]).cross(chord) / len.max(1e-300)).abs();
                if len > 0.0 && off(c[1]) < 1e-9 * len.max(1.0) && off(c[2]) < 1e-9 * len.max(1.0) {
                    Seg::Line(c[3])
                } else {
                    Seg::Cubic(c[1], c[2], c[3])
                }
            })
            .collect(),
        closed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest distance from `q` to the outline (flattened finely).
    fn distance_to(sp: &Subpath, q: Point) -> f64 {
        let pts = sp.flatten(0.001);
        pts.windows(2)
            .map(|w| q.distance_to_segment(w[0], w[1]))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_sampled_circle_becomes_a_few_cubics_within_the_tolerance() {
        let pts: Vec<Point> = (0..70)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 70.0;
                Point::new(100.0 + 110.0 * a.cos(), 100.0 + 110.0 * a.sin())
            })
            .collect();
        let sp = fit_outline(&pts, true, 0.1);
        assert!(sp.segs.len() <= 8, "{} segments", sp.segs.len());
        for &q in &pts {
            assert!(distance_to(&sp, q) <= 0.1, "{q:?}");
        }
    }

    #[test]
    fn corners_stay_sharp_and_straight_edges_straight() {
        // A square sampled every 5 units.
        let mut pts = Vec::new();
        for (a, b) in [
            ((0.0, 0.0), (40.0, 0.0)),
            ((40.0, 0.0), (40.0, 40.0)),
            ((40.0, 40.0), (0.0, 40.0)),
            ((0.0, 40.0), (0.0, 0.0)),
        ] {
            for k in 0..8 {
                let t = k as f64 / 8.0;
                pts.push(Point::new(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
            }
        }
        let sp = fit_outline(&pts, true, 0.1);
        assert_eq!(sp.segs.len(), 4, "{:?}", sp.segs);
        assert!(sp.segs.iter().all(|s| matches!(s, Seg::Line(_))));
        for &q in &pts {
            assert!(distance_to(&sp, q) <= 1e-9);
        }
    }
}
