//! Vector shapes: outlines of lines and cubic Béziers with their paint, read from SVG (usvg:
//! transforms resolved), deformed vertex by vertex, drawn anti-aliased (tiny-skia), written back
//! as SVG. Shapes use SVG user units, where pixel (0, 0) covers [0, 1]² (images use pixel centres
//! at integers: the two differ by half a pixel, see [`crate::overlay::to_svg_units`]).

pub mod align;
pub mod clip;
pub mod correspond;
pub mod deform;
pub mod fit;
mod guard;
pub mod overlay;
pub mod paint;
pub mod render;
pub mod svg;
mod svg_tree;
mod svg_write;
pub mod tween;

pub use deform::deform_drawing;
pub use render::render;
pub use svg::{parse_svg, read_svg, write_svg};
pub use tween::Tween;

use paint::{Paint, StrokeStyle};
use warpmorph_core::geom::Point;

/// One piece of an outline, from the previous point.
///
/// ```
/// use warpmorph_core::Point;
/// use warpmorph_vector::Seg;
/// let s = Seg::Cubic(Point::new(1.0, 0.0), Point::new(2.0, 1.0), Point::new(3.0, 0.0));
/// assert_eq!(s.end(), Point::new(3.0, 0.0));
/// ```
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
///
/// ```
/// use warpmorph_core::Point;
/// use warpmorph_vector::Subpath;
/// let square = Subpath::polyline(&[Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(4.0, 4.0), Point::new(0.0, 4.0)], true);
/// assert_eq!(square.segs.len(), 3);
/// assert!(square.closed);
/// let circle = Subpath::circle(Point::new(10.0, 10.0), 5.0);
/// assert!(circle.flatten(0.1).iter().all(|p| (p.distance(Point::new(10.0, 10.0)) - 5.0).abs() < 0.2));
/// ```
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
///
/// ```
/// let red: warpmorph_vector::Rgba = warpmorph_vector::parse_colour("#ff0000").unwrap();
/// assert_eq!(red, [1.0, 0.0, 0.0, 1.0]);
/// ```
pub type Rgba = [f32; 4];

/// How a shape is painted.
///
/// ```
/// use warpmorph_vector::paint::Paint;
/// use warpmorph_vector::Style;
/// let s = Style::filled([0.0, 0.5, 1.0, 1.0]);
/// assert_eq!(s.fill, Some(Paint::Solid([0.0, 0.5, 1.0, 1.0])));
/// assert!(Style::stroked([0.0, 0.0, 0.0, 1.0], 2.0).stroke.is_some());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Fill, if filled (its opacity folded into its colours).
    pub fill: Option<Paint>,
    /// Even-odd instead of non-zero fill rule.
    pub even_odd: bool,
    /// Stroke, if stroked.
    pub stroke: Option<StrokeStyle>,
    /// The stroke is painted before the fill (`paint-order: stroke`).
    pub stroke_first: bool,
    /// Edges anti-aliased (`shape-rendering` other than `crispEdges`).
    pub anti_alias: bool,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            fill: None,
            even_odd: false,
            stroke: None,
            stroke_first: false,
            anti_alias: true,
        }
    }
}

impl Style {
    /// The paint moved by the affine map `t` (gradients, images and stroke geometry).
    pub fn transform(&mut self, t: &warpmorph_core::geom::Affine) {
        if let Some(p) = &mut self.fill {
            p.transform(t);
        }
        if let Some(s) = &mut self.stroke {
            s.paint.transform(t);
            s.transform = s.transform.then(t);
        }
    }

    /// A solid fill of colour `c`.
    pub fn filled(c: Rgba) -> Style {
        Style {
            fill: Some(Paint::Solid(c)),
            ..Style::default()
        }
    }

    /// A solid stroke of colour `c` and width `w` in canvas units.
    pub fn stroked(c: Rgba, w: f32) -> Style {
        Style {
            stroke: Some(StrokeStyle::solid(c, w)),
            ..Style::default()
        }
    }
}

/// A shape: outlines (several per shape, holes included) and paint, in canvas coordinates.
///
/// ```
/// use warpmorph_core::{Affine, Point, Vec2};
/// use warpmorph_vector::{Shape, Style, Subpath};
/// let mut dot = Shape {
///     subpaths: vec![Subpath::circle(Point::new(5.0, 5.0), 2.0)],
///     style: Style::filled([0.0, 0.0, 0.0, 1.0]),
///     ..Shape::default()
/// };
/// dot.transform(&Affine::translate(Vec2::new(10.0, 0.0)));
/// assert_eq!(dot.subpaths[0].start.y, 5.0);
/// ```
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Shape {
    /// The element's id, if any.
    pub id: String,
    /// Its outlines.
    pub subpaths: Vec<Subpath>,
    /// Its paint.
    pub style: Style,
    /// The layer it is drawn into ([`Drawing::layers`]), or `None` for the canvas itself.
    pub layer: Option<usize>,
}

impl Shape {
    /// The shape moved by the affine map `t`: outlines and paint.
    pub fn transform(&mut self, t: &warpmorph_core::geom::Affine) {
        for sp in &mut self.subpaths {
            sp.transform(t);
        }
        self.style.transform(t);
    }
}

/// An outline that clips, with its fill rule.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><clipPath id="c"><circle cx="10" cy="10" r="4"/></clipPath><rect clip-path="url(#c)" x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "clip.svg", 1 << 20).unwrap();
/// let clip = d.layers[0].clip.as_ref().unwrap();
/// assert_eq!(clip.shapes.len(), 1);
/// assert!(!clip.shapes[0].even_odd);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ClipShape {
    /// Its outlines, in canvas coordinates.
    pub subpaths: Vec<Subpath>,
    /// Even-odd instead of non-zero.
    pub even_odd: bool,
    /// Edges anti-aliased.
    pub anti_alias: bool,
}

/// A clip path: the union of its shapes, itself clipped by another.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><clipPath id="c"><circle cx="10" cy="10" r="4"/></clipPath><rect clip-path="url(#c)" x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "clip.svg", 1 << 20).unwrap();
/// let img = warpmorph_vector::render(&d, None);
/// assert_eq!(img.get_pixel(10, 10).0, [255, 0, 0, 255]);
/// assert_eq!(img.get_pixel(6, 6).0[3], 0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// The shapes whose union is kept.
    pub shapes: Vec<ClipShape>,
    /// A clip path of the clip path.
    pub clip: Option<Box<Clip>>,
}

/// A mask: a drawing whose luminance (or alpha) scales the layer, inside a region.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><mask id="m"><rect x="0" y="0" width="10" height="20" fill="white"/></mask><rect mask="url(#m)" x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "mask.svg", 1 << 20).unwrap();
/// assert!(d.layers[0].mask.as_ref().is_some_and(|m| m.luminance));
/// let img = warpmorph_vector::render(&d, None);
/// assert_eq!(img.get_pixel(7, 10).0, [255, 0, 0, 255]);
/// assert_eq!(img.get_pixel(12, 10).0[3], 0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    /// Luminance (the default) or alpha.
    pub luminance: bool,
    /// The region outside which the mask is zero, in canvas coordinates.
    pub region: Vec<Subpath>,
    /// What the mask draws (on a canvas of the drawing's size).
    pub content: Box<Drawing>,
    /// A mask of the mask.
    pub mask: Option<Box<Mask>>,
}

/// A group drawn apart and then composited: for group opacity, a clip path or a mask.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><g opacity="0.5"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></g></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "group.svg", 1 << 20).unwrap();
/// assert_eq!(d.layers.len(), 1);
/// assert_eq!(d.layers[0].opacity, 0.5);
/// assert_eq!(d.shapes[0].layer, Some(0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// The layer it is composited into, or `None` for the canvas.
    pub parent: Option<usize>,
    /// The group's id, if any.
    pub id: String,
    /// Its opacity (the whole group at once, not per element).
    pub opacity: f32,
    /// Its clip path.
    pub clip: Option<Clip>,
    /// Its mask.
    pub mask: Option<Mask>,
}

/// A drawing: a canvas size, shapes in document order, and the layers they are drawn in.
///
/// ```
/// use warpmorph_core::Point;
/// use warpmorph_vector::{Drawing, Shape, Style, Subpath};
/// let shape = Shape {
///     subpaths: vec![Subpath::circle(Point::new(8.0, 8.0), 4.0)],
///     style: Style::filled([0.0, 0.0, 1.0, 1.0]),
///     ..Shape::default()
/// };
/// let d = Drawing::new(16.0, 16.0, vec![shape]);
/// let img = warpmorph_vector::render(&d, Some([1.0, 1.0, 1.0, 1.0]));
/// assert_eq!(img.get_pixel(8, 8).0, [0, 0, 255, 255]);
/// assert_eq!(img.get_pixel(0, 0).0, [255, 255, 255, 255]);
/// ```
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Drawing {
    /// Canvas width in user units (= pixels when rendered).
    pub width: f32,
    /// Canvas height.
    pub height: f32,
    /// The shapes, back to front. The shapes of a layer (and of its sub-layers) are contiguous.
    pub shapes: Vec<Shape>,
    /// The layers shapes are drawn in (groups with opacity, clip paths or masks).
    pub layers: Vec<Layer>,
    /// What the reader met and does not draw (filters, patterns, blend modes), in words, once
    /// each.
    pub unsupported: Vec<String>,
}

impl Drawing {
    /// A drawing of `shapes` on a `width` x `height` canvas, with no layers.
    pub fn new(width: f32, height: f32, shapes: Vec<Shape>) -> Drawing {
        Drawing {
            width,
            height,
            shapes,
            ..Drawing::default()
        }
    }

    /// The drawing moved by the affine map `t`: outlines, gradients, images, stroke geometry,
    /// clip paths and masks (the canvas size is kept).
    pub fn transform(&mut self, t: &warpmorph_core::geom::Affine) {
        for subs in self.outlines_mut() {
            for sp in subs {
                sp.transform(t);
            }
        }
        fn paints(d: &mut Drawing, t: &warpmorph_core::geom::Affine) {
            for shape in &mut d.shapes {
                shape.style.transform(t);
            }
            for layer in &mut d.layers {
                let mut mask = layer.mask.as_mut();
                while let Some(m) = mask {
                    paints(&mut m.content, t);
                    mask = m.mask.as_deref_mut();
                }
            }
        }
        paints(self, t);
    }

    /// The layers from the canvas down to `layer`, outermost first (a layer index out of range,
    /// or a cycle of parents, ends the chain).
    pub fn layer_chain(&self, layer: Option<usize>) -> Vec<usize> {
        let mut out = Vec::new();
        let mut at = layer;
        while let Some(l) = at.filter(|&l| l < self.layers.len() && !out.contains(&l)) {
            out.push(l);
            at = self.layers[l].parent;
        }
        out.reverse();
        out
    }

    /// Every outline the drawing's geometry is made of: its shapes', its clip paths' and its
    /// masks' (what a deformer moves).
    pub fn outlines_mut(&mut self) -> Vec<&mut Vec<Subpath>> {
        let mut out: Vec<&mut Vec<Subpath>> =
            self.shapes.iter_mut().map(|s| &mut s.subpaths).collect();
        for layer in &mut self.layers {
            if let Some(c) = &mut layer.clip {
                clip_outlines(c, &mut out);
            }
            if let Some(m) = &mut layer.mask {
                mask_outlines(m, &mut out);
            }
        }
        out
    }
}

fn clip_outlines<'a>(c: &'a mut Clip, out: &mut Vec<&'a mut Vec<Subpath>>) {
    out.extend(c.shapes.iter_mut().map(|s| &mut s.subpaths));
    if let Some(inner) = &mut c.clip {
        clip_outlines(inner, out);
    }
}

fn mask_outlines<'a>(m: &'a mut Mask, out: &mut Vec<&'a mut Vec<Subpath>>) {
    out.push(&mut m.region);
    out.extend(m.content.outlines_mut());
    if let Some(inner) = &mut m.mask {
        mask_outlines(inner, out);
    }
}

/// Most points [`Subpath::flatten`] makes of one outline's curves (about a million).
pub const MAX_FLATTENED: usize = 1 << 20;

/// The points of a cubic Bézier from `p0` to `p3`, flattened so that no chord strays more than
/// `tol` from the curve (split in halves until the control polygon's flatness bound holds),
/// appended to `out` (`p0` not included, `p3` last).
///
/// ```
/// use warpmorph_core::Point;
/// let mut pts = Vec::new();
/// let (p0, p3) = (Point::new(0.0, 0.0), Point::new(10.0, 0.0));
/// warpmorph_vector::flatten_cubic(p0, Point::new(3.0, 5.0), Point::new(7.0, 5.0), p3, 0.05, &mut pts);
/// assert_eq!(*pts.last().unwrap(), p3);
/// assert!(pts.len() > 4);
/// ```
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

    /// Every point and control point moved by `f`.
    pub fn map_points(&mut self, f: impl Fn(Point) -> Point) {
        self.start = f(self.start);
        for seg in &mut self.segs {
            *seg = match *seg {
                Seg::Line(p) => Seg::Line(f(p)),
                Seg::Cubic(a, b, p) => Seg::Cubic(f(a), f(b), f(p)),
            };
        }
    }

    /// The outline moved by the affine map `t` (exact for lines and cubics).
    pub fn transform(&mut self, t: &warpmorph_core::geom::Affine) {
        self.map_points(|p| t.apply(p));
    }

    /// A circle of centre `c` and radius `r` as four cubic Béziers (control points at
    /// 0.5523·r: radius error below 0.03 %), starting at its rightmost point, clockwise on screen.
    pub fn circle(c: Point, r: f64) -> Subpath {
        let k = 0.552_284_749_830_793_6 * r;
        let p = |x: f64, y: f64| Point::new(c.x + x, c.y + y);
        Subpath {
            start: p(r, 0.0),
            segs: vec![
                Seg::Cubic(p(r, k), p(k, r), p(0.0, r)),
                Seg::Cubic(p(-k, r), p(-r, k), p(-r, 0.0)),
                Seg::Cubic(p(-r, -k), p(-k, -r), p(0.0, -r)),
                Seg::Cubic(p(k, -r), p(r, -k), p(r, 0.0)),
            ],
            closed: true,
        }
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

/// A colour as straight RGBA in [0, 1]: `#rrggbb`, `#rgb`, `#rrggbbaa`, a CSS name (`white`),
/// `rgb(r, g, b)`, or `rrggbb` without its `#`.
///
/// ```
/// use warpmorph_vector::parse_colour;
/// assert_eq!(parse_colour("white").unwrap(), [1.0, 1.0, 1.0, 1.0]);
/// assert_eq!(parse_colour("#00f").unwrap(), [0.0, 0.0, 1.0, 1.0]);
/// assert!(parse_colour("not a colour").is_err());
/// ```
pub fn parse_colour(text: &str) -> Result<[f32; 4], String> {
    // rrggbb without its '#' too, as earlier versions took it.
    let bare = text.len() == 6 && text.bytes().all(|b| b.is_ascii_hexdigit());
    let spec = if bare {
        format!("#{text}")
    } else {
        text.to_string()
    };
    let c: svgtypes::Color = spec.trim().parse().map_err(|_| {
        format!("'{text}': expected a colour: #rrggbb, #rgb, a CSS name (white) or rgb(r, g, b)")
    })?;
    let f = |v: u8| v as f32 / 255.0;
    Ok([f(c.red), f(c.green), f(c.blue), f(c.alpha)])
}

/// The body of shapes: their filled outlines, flattened (unfilled strokes ride along but are
/// not part of it).
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "r.svg", 1 << 20).unwrap();
/// let polys = warpmorph_vector::filled_polygons(&d.shapes);
/// assert_eq!(polys.len(), 1);
/// assert!(polys[0].len() >= 4);
/// ```
pub fn filled_polygons(shapes: &[Shape]) -> Vec<Vec<Point>> {
    shapes
        .iter()
        .filter(|s| s.style.fill.is_some())
        .flat_map(|s| s.subpaths.iter())
        .map(|sp| sp.flatten(0.05))
        .filter(|p| p.len() >= 3)
        .collect()
}

impl From<svg::SvgError> for warpmorph_core::Error {
    fn from(e: svg::SvgError) -> Self {
        warpmorph_core::Error::other(e)
    }
}

impl From<tween::TweenError> for warpmorph_core::Error {
    fn from(e: tween::TweenError) -> Self {
        warpmorph_core::Error::other(e)
    }
}
