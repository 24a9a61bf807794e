//! Deforming shapes: the chain moves outline vertices. Straight edges (and curves, flattened in
//! rest space first) are split adaptively wherever the deformed midpoint strays more than the
//! tolerance from the deformed chord, so edges bend smoothly without multiplying nodes where the
//! map is flat. A chain with a pull (a vertex map whose rings run along the outline) subdivides
//! edges uniformly instead, into pieces at most [`PULL_EDGE`] units long.

use super::{Drawing, Seg, Subpath};
use crate::deform::{Chain, DeformError};
use crate::geom::Point;

/// Longest edge, in user units, when a pull forces uniform subdivision.
pub const PULL_EDGE: f64 = 4.0;

/// Points of a cubic, flattened so that no chord strays more than `tol` from the curve.
fn flatten_cubic(p0: Point, c1: Point, c2: Point, p3: Point, tol: f64, out: &mut Vec<Point>) {
    // Control-polygon flatness bound: the curve lies within 3/4 of the control points' distance
    // from the chord.
    let chord = p3 - p0;
    let len = chord.length().max(1e-12);
    let dist = |q: Point| ((q - p0).cross(chord) / len).abs();
    if 0.75 * dist(c1).max(dist(c2)) <= tol || (p3 - p0).length() < 1e-9 && (c1 - p0).length() < tol
    {
        out.push(p3);
        return;
    }
    let m = |a: Point, b: Point| a.midpoint(b);
    let (a, b, c) = (m(p0, c1), m(c1, c2), m(c2, p3));
    let (d, e) = (m(a, b), m(b, c));
    let f = m(d, e);
    flatten_cubic(p0, a, d, f, tol, out);
    flatten_cubic(f, e, c, p3, tol, out);
}

/// The rest outline of a subpath as a polyline (start first; closed outlines do not repeat it).
fn polyline(sp: &Subpath, tol: f64) -> Vec<Point> {
    let mut pts = vec![sp.start];
    let mut last = sp.start;
    for seg in &sp.segs {
        match *seg {
            Seg::Line(p) => pts.push(p),
            Seg::Cubic(a, b, p) => flatten_cubic(last, a, b, p, tol, &mut pts),
        }
        last = seg.end();
    }
    if sp.closed && pts.len() > 1 && pts.last() == pts.first() {
        pts.pop();
    }
    pts
}

/// Appends the deformed edge from `a` to `b` (each a rest point with its image; f(a) not
/// appended) to `out`, split where it bends.
fn adaptive(
    chain: &Chain,
    (a, fa): (Point, Point),
    (b, fb): (Point, Point),
    tol: f64,
    depth: u32,
    out: &mut Vec<Point>,
) -> Result<(), DeformError> {
    let m = a.midpoint(b);
    let fm = chain.map_point(m)?;
    if depth < 16 && fm.distance(fa.midpoint(fb)) > tol {
        adaptive(chain, (a, fa), (m, fm), tol, depth + 1, out)?;
        adaptive(chain, (m, fm), (b, fb), tol, depth + 1, out)?;
    } else {
        out.push(fb);
    }
    Ok(())
}

/// `d` deformed by `chain`. An identity chain returns the drawing unchanged (curves stay
/// curves); otherwise outlines come back as polylines within `tol` of the deformed outline.
pub fn deform_drawing(d: &Drawing, chain: &Chain, tol: f64) -> Result<Drawing, DeformError> {
    if chain.0.iter().all(|x| x.is_identity()) {
        return Ok(d.clone());
    }
    let tol = tol.max(1e-3);
    let mut out = d.clone();
    let pointwise = !chain
        .0
        .iter()
        .any(|x| matches!(x, crate::deform::Deformer::Pull(_)));
    if pointwise {
        for shape in &mut out.shapes {
            for sp in &mut shape.subpaths {
                let rest = polyline(sp, tol / 4.0);
                let mut pts = vec![chain.map_point(rest[0])?];
                let n = rest.len();
                let edges = if sp.closed { n } else { n - 1 };
                for k in 0..edges {
                    let (a, b) = (rest[k], rest[(k + 1) % n]);
                    let (fa, fb) = (*pts.last().unwrap(), chain.map_point(b)?);
                    adaptive(chain, (a, fa), (b, fb), tol, 0, &mut pts)?;
                }
                if sp.closed {
                    pts.pop();
                }
                *sp = Subpath {
                    start: pts[0],
                    segs: pts[1..].iter().map(|&p| Seg::Line(p)).collect(),
                    closed: sp.closed,
                };
            }
        }
        return Ok(out);
    }
    // Uniform subdivision, one vertex graph for the whole drawing (pull rings follow outlines).
    let mut verts: Vec<Point> = Vec::new();
    let mut neighbours: Vec<Vec<u32>> = Vec::new();
    let mut ranges = Vec::new();
    for shape in &d.shapes {
        for sp in &shape.subpaths {
            let rest = polyline(sp, tol / 4.0);
            let first = verts.len();
            let n = rest.len();
            let edges = if sp.closed { n } else { n - 1 };
            verts.push(rest[0]);
            for k in 0..edges {
                let (a, b) = (rest[k], rest[(k + 1) % n]);
                let pieces = ((a.distance(b) / PULL_EDGE).ceil() as usize).max(1);
                for i in 1..=pieces {
                    verts.push(a.lerp(b, i as f64 / pieces as f64));
                }
            }
            if sp.closed {
                verts.pop();
            }
            let count = verts.len() - first;
            for i in 0..count {
                let mut nb = Vec::new();
                if i > 0 || sp.closed {
                    nb.push((first + (i + count - 1) % count) as u32);
                }
                if i + 1 < count || sp.closed {
                    nb.push((first + (i + 1) % count) as u32);
                }
                nb.dedup();
                neighbours.push(nb);
            }
            ranges.push((first, count));
        }
    }
    let moved = chain.apply(&verts, &neighbours)?;
    let mut r = ranges.into_iter();
    for shape in &mut out.shapes {
        for sp in &mut shape.subpaths {
            let (first, count) = r.next().expect("one range per subpath");
            let pts = &moved[first..first + count];
            *sp = Subpath {
                start: pts[0],
                segs: pts[1..].iter().map(|&p| Seg::Line(p)).collect(),
                closed: sp.closed,
            };
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deform::{Deformer, PolylineDeform, Pull};
    use crate::geom::Vec2;
    use crate::shape::{Shape, Style};

    fn square() -> Drawing {
        let sp = Subpath {
            start: Point::new(10.0, 10.0),
            segs: vec![
                Seg::Line(Point::new(90.0, 10.0)),
                Seg::Line(Point::new(90.0, 30.0)),
                Seg::Line(Point::new(10.0, 30.0)),
            ],
            closed: true,
        };
        Drawing {
            width: 100.0,
            height: 40.0,
            shapes: vec![Shape {
                id: String::new(),
                subpaths: vec![sp],
                style: Style {
                    fill: Some([0.0, 0.0, 0.0, 1.0]),
                    even_odd: false,
                    stroke: None,
                },
            }],
        }
    }

    #[test]
    fn identity_chains_leave_shapes_exactly_as_they_were() {
        let d = square();
        let line = vec![Point::new(0.0, 20.0), Point::new(100.0, 20.0)];
        let chain = Chain(vec![Deformer::Polyline(
            PolylineDeform::new(line.clone(), line).unwrap(),
        )]);
        assert_eq!(deform_drawing(&d, &chain, 0.25).unwrap(), d);
    }

    #[test]
    fn bending_splits_straight_edges_until_they_follow_the_map() {
        let d = square();
        let rest = vec![
            Point::new(0.0, 20.0),
            Point::new(50.0, 20.0),
            Point::new(100.0, 20.0),
        ];
        let moved = vec![
            Point::new(0.0, 20.0),
            Point::new(50.0, 0.0),
            Point::new(100.0, 20.0),
        ];
        let chain = Chain(vec![Deformer::Polyline(
            PolylineDeform::new(rest, moved).unwrap(),
        )]);
        let out = deform_drawing(&d, &chain, 0.25).unwrap();
        let sp = &out.shapes[0].subpaths[0];
        assert!(sp.segs.len() > 4, "{} segments", sp.segs.len());
        // The top edge (10 above the polyline) follows the bend up to about y = -10.
        let top = sp
            .segs
            .iter()
            .map(|s| s.end().y)
            .fold(f64::INFINITY, f64::min);
        assert!((-11.0..-9.0).contains(&top), "{top}");
    }

    #[test]
    fn a_pull_moves_the_nearest_outline_vertex_by_d() {
        let d = square();
        let chain = Chain(vec![Deformer::Pull(
            Pull::new(
                Point::new(50.0, 10.0),
                Vec2::new(0.0, -8.0),
                3.0,
                1.0,
                false,
            )
            .unwrap(),
        )]);
        let out = deform_drawing(&d, &chain, 0.25).unwrap();
        let pts: Vec<Point> = std::iter::once(out.shapes[0].subpaths[0].start)
            .chain(out.shapes[0].subpaths[0].segs.iter().map(|s| s.end()))
            .collect();
        assert!(pts.contains(&Point::new(50.0, 2.0)), "{pts:?}");
    }
}
