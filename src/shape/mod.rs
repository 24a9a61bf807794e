//! Vector shapes: outlines of lines and cubic Béziers with their paint, read from SVG (usvg:
//! transforms resolved), deformed vertex by vertex, drawn anti-aliased (tiny-skia), written back
//! as SVG. Shapes use SVG user units, where pixel (0, 0) covers [0, 1]² (images use pixel centres
//! at integers: the two differ by half a pixel, see [`crate::overlay::to_svg_units`]).

pub mod align;
pub mod clip;
pub mod correspond;
pub mod deform;
pub mod render;
pub mod svg;
pub mod tween;

use crate::geom::Point;

/// One piece of an outline, from the previous point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seg {
    /// A straight line to the point.
    Line(Point),
    /// A cubic Bézier with two control points to the end point.
    Cubic(Point, Point, Point),
}

impl Seg {
    /// The end point.
    pub fn end(&self) -> Point {
        match *self {
            Seg::Line(p) | Seg::Cubic(_, _, p) => p,
        }
    }
}

/// A connected outline: a start point and segments, closed or open.
#[derive(Clone, Debug, PartialEq)]
pub struct Subpath {
    /// The first point.
    pub start: Point,
    /// The segments after it.
    pub segs: Vec<Seg>,
    /// Whether the outline returns to its start.
    pub closed: bool,
}

/// RGBA colour with components in [0, 1], straight alpha.
pub type Rgba = [f32; 4];

/// How a shape is painted.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Fill colour, if filled.
    pub fill: Option<Rgba>,
    /// Even-odd instead of non-zero fill rule.
    pub even_odd: bool,
    /// Stroke colour and width, if stroked.
    pub stroke: Option<(Rgba, f32)>,
}

/// A shape: outlines (several per shape, holes included) and paint.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The element's id, if any.
    pub id: String,
    /// Its outlines.
    pub subpaths: Vec<Subpath>,
    /// Its paint.
    pub style: Style,
}

/// A drawing: a canvas size and shapes in document order.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    /// Canvas width in user units (= pixels when rendered).
    pub width: f32,
    /// Canvas height.
    pub height: f32,
    /// The shapes, back to front.
    pub shapes: Vec<Shape>,
}

/// Most points [`Subpath::flatten`] makes of one outline's curves (about a million).
pub const MAX_FLATTENED: usize = 1 << 20;

/// The points of a cubic Bézier from `p0` to `p3`, flattened so that no chord strays more than
/// `tol` from the curve (split in halves until the control polygon's flatness bound holds),
/// appended to `out` (`p0` not included, `p3` last).
pub fn flatten_cubic(p0: Point, c1: Point, c2: Point, p3: Point, tol: f64, out: &mut Vec<Point>) {
    flatten_cubic_at(p0, c1, c2, p3, tol.max(1e-6), 0, out)
}

fn flatten_cubic_at(
    p0: Point,
    c1: Point,
    c2: Point,
    p3: Point,
    tol: f64,
    depth: u32,
    out: &mut Vec<Point>,
) {
    // The curve lies within 3/4 of the control points' largest distance from the chord (from the
    // chord's ends, when it is a point).
    let chord = p3 - p0;
    let len = chord.length();
    let dist = |q: Point| {
        if len < 1e-12 {
            q.distance(p0)
        } else {
            ((q - p0).cross(chord) / len).abs()
        }
    };
    // At most 2^12 pieces a curve: one that would need more is far larger than the canvas.
    if depth >= 12 || 0.75 * dist(c1).max(dist(c2)) <= tol || !len.is_finite() {
        out.push(p3);
        return;
    }
    let m = |a: Point, b: Point| a.midpoint(b);
    let (a, b, c) = (m(p0, c1), m(c1, c2), m(c2, p3));
    let (d, e) = (m(a, b), m(b, c));
    let f = m(d, e);
    flatten_cubic_at(p0, a, d, f, tol, depth + 1, out);
    flatten_cubic_at(f, e, c, p3, tol, depth + 1, out);
}

impl Subpath {
    /// Its points and control points, in order.
    pub fn points(&self) -> impl Iterator<Item = Point> + '_ {
        std::iter::once(self.start).chain(self.segs.iter().flat_map(|s| {
            match *s {
                Seg::Line(p) => [Some(p), None, None],
                Seg::Cubic(a, b, p) => [Some(a), Some(b), Some(p)],
            }
            .into_iter()
            .flatten()
        }))
    }

    /// The outline as a polyline within `tol` of its curves, from its start; a closed outline
    /// ends back at its start. At most [`MAX_FLATTENED`] points: past them, curves keep only
    /// their end points (an outline that needs more reaches far beyond any canvas).
    pub fn flatten(&self, tol: f64) -> Vec<Point> {
        let mut pts = vec![self.start];
        let mut last = self.start;
        for seg in &self.segs {
            match *seg {
                Seg::Cubic(c1, c2, p) if pts.len() < MAX_FLATTENED => {
                    flatten_cubic(last, c1, c2, p, tol, &mut pts)
                }
                _ => pts.push(seg.end()),
            }
            last = seg.end();
        }
        if self.closed && last != self.start {
            pts.push(self.start);
        }
        pts
    }

    /// The outline made of straight lines through `pts` (the first is its start).
    pub fn polyline(pts: &[Point], closed: bool) -> Subpath {
        Subpath {
            start: pts[0],
            segs: pts[1..].iter().map(|&p| Seg::Line(p)).collect(),
            closed,
        }
    }
}
