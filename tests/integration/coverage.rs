//! The mesh rasteriser visits every pixel centre of the closed mesh exactly once.

use crate::common::{random_points, Rng};
use warpmorph::geom::Point;
use warpmorph::io::points::border_points;
use warpmorph::mesh::delaunay;
use warpmorph::raster::MeshRaster;

fn counts(points: &[Point], tris: &[[u32; 3]], w: usize, h: usize) -> Vec<u32> {
    let r = MeshRaster::new(points, tris, w, h);
    let mut c = vec![0u32; w * h];
    for b in 0..r.band_count() {
        r.for_each_span(b, |_, y, x0, x1| {
            for v in &mut c[y * w + x0..y * w + x1] {
                *v += 1;
            }
        });
    }
    c
}

#[test]
fn random_meshes_with_the_border_cover_every_pixel_once() {
    let mut rng = Rng::new(7);
    for case in 0..40 {
        let w = 20 + (rng.next_u64() % 90) as u32;
        let h = 20 + (rng.next_u64() % 90) as u32;
        let n = 3 + (rng.next_u64() % 60) as usize;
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
        let c = counts(&all, &tris, w as usize, h as usize);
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
    let mut rng = Rng::new(11);
    for case in 0..40 {
        let (w, h) = (64u32, 48u32);
        let n = 3 + (rng.next_u64() % 40) as usize;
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
        let c = counts(&pts, &tris, w as usize, h as usize);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let want = in_closed_hull(Point::new(x as f64, y as f64), &pts, &tris) as u32;
                assert_eq!(c[y * w as usize + x], want, "case {case}: pixel ({x}, {y})");
            }
        }
    }
}
