//! Tests of [`super`].

use super::*;

fn coverage(points: &[Point], tris: &[[u32; 3]], w: usize, h: usize) -> Vec<u32> {
    let r = MeshRaster::new(points, tris, w, h);
    let mut count = vec![0u32; w * h];
    for b in 0..r.band_count() {
        r.for_each_span(b, |_, y, x0, x1| {
            for c in &mut count[y * w + x0..y * w + x1] {
                *c += 1;
            }
        });
    }
    count
}

#[test]
fn fixed_point_rounding_is_f64_round() {
    let mut rng = crate::testutil::Lcg::new(5);
    for k in 0..100_000 {
        let v = (rng.unit() - 0.5) * [2.0, 64.0, 1e6, 1e12][k % 4];
        // Halves and their neighbours too.
        let v = if k % 7 == 0 {
            (v * 2.0).round() / 2.0
        } else {
            v
        } / FIX as f64;
        for v in [
            v,
            f64::from_bits(v.to_bits().wrapping_add(1)),
            f64::from_bits(v.to_bits().wrapping_sub(1)),
        ] {
            let want = ((v * FIX as f64).round() as i64, 0);
            assert_eq!(fix(Point::new(v, 0.0)), want, "{v}");
        }
    }
}

#[test]
fn floor_division_is_exact() {
    let mut rng = crate::testutil::Lcg::new(3);
    for k in 0..200_000 {
        let scale = [10.0, 1e4, 1e9, 2e15][k % 4];
        let b = 1 + (rng.unit() * scale) as i64;
        let a = ((rng.unit() - 0.5) * 2.0 * scale * (2e15 / scale).min(1e3)) as i64;
        // Near-multiples too, where the f64 quotient rounds across an integer.
        let a = if k % 3 == 0 {
            (a / b) * b - (k % 5) as i64 + 2
        } else {
            a
        };
        assert_eq!(floor_div(a, b), a.div_euclid(b), "{a} / {b}");
    }
}

#[test]
fn two_triangles_of_a_rectangle_cover_each_centre_once() {
    let (w, h) = (7usize, 5usize);
    let p = [
        Point::new(0.0, 0.0),
        Point::new(6.0, 0.0),
        Point::new(6.0, 4.0),
        Point::new(0.0, 4.0),
    ];
    for tris in [[[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]] {
        assert!(coverage(&p, &tris, w, h).iter().all(|&c| c == 1));
    }
}

#[test]
fn a_lone_triangle_keeps_its_closed_boundary() {
    // Right triangle with legs on pixel centres: every centre with x + y <= 4 is inside.
    let p = [
        Point::new(0.0, 0.0),
        Point::new(4.0, 0.0),
        Point::new(0.0, 4.0),
    ];
    let c = coverage(&p, &[[0, 1, 2]], 6, 6);
    for y in 0..6 {
        for x in 0..6 {
            assert_eq!(c[y * 6 + x], (x + y <= 4) as u32, "({x},{y})");
        }
    }
}

use crate::mesh::{border_points, delaunay};
use crate::testutil::Lcg;

fn random_points(rng: &mut Lcg, n: usize, w: u32, h: u32, gap: f64) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    while out.len() < n {
        let p = Point::new(
            1.0 + rng.unit() * (w as f64 - 3.0),
            1.0 + rng.unit() * (h as f64 - 3.0),
        );
        if out.iter().all(|q| q.distance(p) >= gap) {
            out.push(p);
        }
    }
    out
}

#[test]
fn random_meshes_with_the_border_cover_every_pixel_once() {
    let mut rng = Lcg::new(7);
    for case in 0..40 {
        let w = 20 + (rng.unit() * 90.0) as u32;
        let h = 20 + (rng.unit() * 90.0) as u32;
        let n = 3 + (rng.unit() * 60.0) as usize;
        let mut pts = random_points(&mut rng, n, w, h, 0.7);
        // Every few cases, put points exactly on pixel centres and on the frame edge.
        if case % 3 == 0 {
            for p in pts.iter_mut().step_by(2) {
                *p = Point::new(p.x.round(), p.y.round());
            }
            pts.push(Point::new(0.0, (h / 3) as f64));
            pts.push(Point::new((w / 3) as f64, (h - 1) as f64));
        }
        pts.sort_by(|a, b| (a.x, a.y).partial_cmp(&(b.x, b.y)).unwrap());
        pts.dedup();
        let mut all = pts.clone();
        for b in border_points(w, h) {
            if !all.contains(&b) {
                all.push(b);
            }
        }
        let tris = delaunay(&all).unwrap();
        let c = coverage(&all, &tris, w as usize, h as usize);
        let bad: Vec<usize> = (0..c.len()).filter(|&i| c[i] != 1).collect();
        assert!(
            bad.is_empty(),
            "case {case} ({w}x{h}, {} points): {} pixels not covered once, first at ({}, {}) with count {}",
            all.len(),
            bad.len(),
            bad[0] % w as usize,
            bad[0] / w as usize,
            c[bad[0]]
        );
    }
}

/// Whether p lies in the closed convex polygon spanned by `points` (exact for dyadic inputs).
fn in_closed_hull(p: Point, points: &[Point], tris: &[[u32; 3]]) -> bool {
    tris.iter().any(|t| {
        let v = t.map(|i| points[i as usize]);
        (0..3).all(|k| (v[(k + 1) % 3] - v[k]).cross(p - v[k]) >= 0.0)
    })
}

#[test]
fn random_meshes_without_border_cover_their_closed_hull_once() {
    let mut rng = Lcg::new(11);
    for case in 0..40 {
        let (w, h) = (64u32, 48u32);
        let n = 3 + (rng.unit() * 40.0) as usize;
        // Points on the 1/256 grid (what the rasteriser snaps to), half of them on whole pixels.
        let pts: Vec<Point> = random_points(&mut rng, n, w, h, 1.0)
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let q = if i % 2 == 0 { 1.0 } else { 256.0 };
                Point::new((p.x * q).round() / q, (p.y * q).round() / q)
            })
            .collect();
        let Ok(tris) = delaunay(&pts) else { continue };
        let c = coverage(&pts, &tris, w as usize, h as usize);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let want = in_closed_hull(Point::new(x as f64, y as f64), &pts, &tris) as u32;
                assert_eq!(c[y * w as usize + x], want, "case {case}: pixel ({x}, {y})");
            }
        }
    }
}

#[test]
fn meshes_reaching_far_out_still_cover_every_pixel_once() {
    let mut rng = Lcg::new(17);
    for (case, far) in [1e6, 1e10, 1e13, 1e30, 1e300].into_iter().enumerate() {
        let (w, h) = (61u32, 43u32);
        let mut pts = random_points(&mut rng, 25, w, h, 1.5);
        pts.extend([
            Point::new(-far, -far * 0.7),
            Point::new(far * 1.1, -far),
            Point::new(far, far * 0.9),
            Point::new(-far * 0.8, far),
        ]);
        // Spade cannot take 1e300: triangulate the shape at 1e6 and then move the far
        // vertices out (the same topology).
        let tri_pts: Vec<Point> = pts
            .iter()
            .map(|p| {
                if p.x.abs() > 1e5 {
                    Point::new(p.x.signum() * 1e6, p.y.signum() * 1e6)
                } else {
                    *p
                }
            })
            .collect();
        let tris = delaunay(&tri_pts).unwrap();
        let c = coverage(&pts, &tris, w as usize, h as usize);
        let bad = c.iter().filter(|&&n| n != 1).count();
        assert_eq!(
            bad, 0,
            "case {case} (far {far}): {bad} pixels not covered once"
        );
    }
    // A vertex that is not finite takes its triangles out, and nothing else.
    let pts = vec![
        Point::new(0.0, 0.0),
        Point::new(20.0, 0.0),
        Point::new(0.0, 20.0),
        Point::new(f64::NAN, 5.0),
    ];
    let c = coverage(&pts, &[[0, 1, 2], [1, 3, 2]], 21, 21);
    assert_eq!(c.iter().filter(|&&n| n > 1).count(), 0);
    assert_eq!(c[5 * 21 + 5], 1);
}
