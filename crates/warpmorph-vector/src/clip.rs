//! Geometry far outside the canvas, cut down to what the canvas can show: rasterisers (tiny-skia
//! among them) overflow or panic on coordinates in the billions, and a fill or stroke far away
//! draws nothing anyway.

use super::Subpath;
use warpmorph_core::geom::Point;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Point,
    /// Largest corner.
    pub max: Point,
}

impl Bounds {
    /// The box of the outlines' points and control points, or `None` for no points.
    pub fn of(subpaths: &[Subpath]) -> Option<Bounds> {
        let mut b: Option<Bounds> = None;
        for sp in subpaths {
            for p in sp.points() {
                let q = Bounds { min: p, max: p };
                b = Some(match b {
                    None => q,
                    Some(b) => Bounds {
                        min: Point::new(b.min.x.min(p.x), b.min.y.min(p.y)),
                        max: Point::new(b.max.x.max(p.x), b.max.y.max(p.y)),
                    },
                });
            }
        }
        b
    }

    /// Whether `other` lies wholly inside this box.
    pub fn contains(&self, other: &Bounds) -> bool {
        other.min.x >= self.min.x
            && other.min.y >= self.min.y
            && other.max.x <= self.max.x
            && other.max.y <= self.max.y
    }

    /// Whether the boxes share a point.
    pub fn meets(&self, other: &Bounds) -> bool {
        other.max.x >= self.min.x
            && other.max.y >= self.min.y
            && other.min.x <= self.max.x
            && other.min.y <= self.max.y
    }
}

/// A closed polygon clipped to a box (Sutherland–Hodgman). Winding numbers inside the box are
/// kept, so fills (non-zero or even-odd) look the same inside it; the cut edges run along the
/// box's sides.
pub fn clip_polygon(pts: &[Point], b: &Bounds) -> Vec<Point> {
    let mut poly = pts.to_vec();
    type Side = (
        fn(Point, &Bounds) -> bool,
        fn(Point, Point, &Bounds) -> Point,
    );
    let sides: [Side; 4] = [
        (
            |p, b| p.x >= b.min.x,
            |a, c, b| {
                let t = (b.min.x - a.x) / (c.x - a.x);
                Point::new(b.min.x, a.y + (c.y - a.y) * t)
            },
        ),
        (
            |p, b| p.x <= b.max.x,
            |a, c, b| {
                let t = (b.max.x - a.x) / (c.x - a.x);
                Point::new(b.max.x, a.y + (c.y - a.y) * t)
            },
        ),
        (
            |p, b| p.y >= b.min.y,
            |a, c, b| {
                let t = (b.min.y - a.y) / (c.y - a.y);
                Point::new(a.x + (c.x - a.x) * t, b.min.y)
            },
        ),
        (
            |p, b| p.y <= b.max.y,
            |a, c, b| {
                let t = (b.max.y - a.y) / (c.y - a.y);
                Point::new(a.x + (c.x - a.x) * t, b.max.y)
            },
        ),
    ];
    for (inside, cut) in sides {
        if poly.is_empty() {
            break;
        }
        let mut out = Vec::with_capacity(poly.len() + 4);
        for k in 0..poly.len() {
            let (a, c) = (poly[k], poly[(k + 1) % poly.len()]);
            match (inside(a, b), inside(c, b)) {
                (true, true) => out.push(c),
                (true, false) => out.push(cut(a, c, b)),
                (false, true) => {
                    out.push(cut(a, c, b));
                    out.push(c);
                }
                (false, false) => {}
            }
        }
        poly = out;
    }
    poly
}

/// The pieces of a polyline inside a box (Liang–Barsky on each segment), as polylines.
pub fn clip_polyline(pts: &[Point], b: &Bounds) -> Vec<Vec<Point>> {
    let mut runs: Vec<Vec<Point>> = Vec::new();
    let mut current: Vec<Point> = Vec::new();
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let d = q - p;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut keep = true;
        for (den, num) in [
            (-d.x, p.x - b.min.x),
            (d.x, b.max.x - p.x),
            (-d.y, p.y - b.min.y),
            (d.y, b.max.y - p.y),
        ] {
            if den == 0.0 {
                if num < 0.0 {
                    keep = false;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        if !keep || t0 > t1 {
            if current.len() > 1 {
                runs.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let (a, c) = (p + d * t0, p + d * t1);
        if current.last() != Some(&a) {
            if current.len() > 1 {
                runs.push(std::mem::take(&mut current));
            }
            current = vec![a];
        }
        current.push(c);
        if t1 < 1.0 {
            runs.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        runs.push(current);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx() -> Bounds {
        Bounds {
            min: Point::new(0.0, 0.0),
            max: Point::new(10.0, 10.0),
        }
    }

    #[test]
    fn a_huge_triangle_is_cut_to_the_box() {
        let tri = [
            Point::new(5.0, 5.0),
            Point::new(1e30, 5.0),
            Point::new(5.0, 1e30),
        ];
        let c = clip_polygon(&tri, &bx());
        assert!(c
            .iter()
            .all(|p| p.x >= 0.0 && p.x <= 10.0 && p.y >= 0.0 && p.y <= 10.0));
        // The part inside the box: the square from (5, 5) to (10, 10).
        let area: f64 = (0..c.len())
            .map(|i| c[i].to_vec2().cross(c[(i + 1) % c.len()].to_vec2()))
            .sum::<f64>()
            / 2.0;
        assert!((area.abs() - 25.0).abs() < 1e-9, "{area}");
    }

    #[test]
    fn polylines_keep_only_their_pieces_inside() {
        let line = [
            Point::new(-5.0, 5.0),
            Point::new(15.0, 5.0),
            Point::new(15.0, 20.0),
        ];
        let runs = clip_polyline(&line, &bx());
        assert_eq!(
            runs,
            vec![vec![Point::new(0.0, 5.0), Point::new(10.0, 5.0)]]
        );
        assert!(clip_polyline(&[Point::new(20.0, 20.0), Point::new(30.0, 30.0)], &bx()).is_empty());
    }
}
