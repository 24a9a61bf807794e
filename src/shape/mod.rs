//! Vector shapes: outlines of lines and cubic Béziers with their paint, read from SVG (usvg:
//! transforms resolved), deformed vertex by vertex, drawn anti-aliased (tiny-skia), written back
//! as SVG. Shapes use SVG user units, where pixel (0, 0) covers [0, 1]² (images use pixel centres
//! at integers: the two differ by half a pixel, see [`crate::overlay::to_svg_units`]).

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
