//! Drawing shapes into an image with tiny-skia, the way resvg draws SVG: fills and strokes with
//! solid, gradient and image paints, strokes in their element's own coordinates (so a viewBox
//! scales widths and dashes), groups with opacity, clip paths and masks drawn apart and then
//! composited.

use super::clip::{clip_polygon, clip_polyline, Bounds};
use super::paint::{Gradient, ImageQuality, LineCap, LineJoin, Spread};
use super::svg_tree::transform;
use super::{Clip, Drawing, Mask, Paint, Rgba, Seg, Shape, Subpath};
use image::RgbaImage;
use tiny_skia::{Color, FillRule, PathBuilder, Pixmap, Stroke, Transform};
use warpmorph_core::geom::{Affine, Point};

/// An anti-aliased solid paint of straight-alpha colour `c`.
pub(crate) fn paint(c: Color) -> tiny_skia::Paint<'static> {
    let mut p = tiny_skia::Paint::default();
    p.set_color(c);
    p.anti_alias = true;
    p
}

/// A colour of components in [0, 1] (out-of-range values clamped).
pub fn colour(c: Rgba) -> Color {
    let f = |v: f32| {
        if v.is_finite() {
            v.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    Color::from_rgba(f(c[0]), f(c[1]), f(c[2]), f(c[3])).unwrap_or(Color::BLACK)
}

/// A pixmap as straight-alpha RGBA8.
pub fn to_image(pm: &Pixmap) -> RgbaImage {
    let data: Vec<u8> = pm
        .pixels()
        .iter()
        .flat_map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        })
        .collect();
    RgbaImage::from_raw(pm.width(), pm.height(), data).expect("width x height pixels")
}

/// Straight-alpha RGBA8 as a premultiplied pixmap.
fn to_pixmap(img: &RgbaImage) -> Option<Pixmap> {
    let mut pm = Pixmap::new(img.width(), img.height())?;
    for (d, s) in pm.data_mut().chunks_exact_mut(4).zip(img.pixels()) {
        let a = s[3] as f64 / 255.0;
        for k in 0..3 {
            d[k] = (s[k] as f64 * a + 0.5) as u8;
        }
        d[3] = s[3];
    }
    Some(pm)
}

/// The tiny-skia path of outlines (`close`: whether closed outlines are closed).
fn path_of(subpaths: &[Subpath], close: bool) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for sp in subpaths {
        pb.move_to(sp.start.x as f32, sp.start.y as f32);
        let mut last = sp.start;
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => pb.line_to(p.x as f32, p.y as f32),
                Seg::Cubic(a, b, p) => match elevated_quad(last, a, b, p) {
                    // Drawn as the quadratic it was (font outlines): tiny-skia rasterises
                    // quadratics and cubics with different subdivisions.
                    Some(q) => pb.quad_to(q.x as f32, q.y as f32, p.x as f32, p.y as f32),
                    None => pb.cubic_to(
                        a.x as f32, a.y as f32, b.x as f32, b.y as f32, p.x as f32, p.y as f32,
                    ),
                },
            }
            last = seg.end();
        }
        if sp.closed && close {
            pb.close();
        }
    }
    pb.finish()
}

/// The control point of the quadratic whose degree elevation the cubic `p0 a b p3` is, if it
/// is one (to rounding).
pub(crate) fn elevated_quad(p0: Point, a: Point, b: Point, p3: Point) -> Option<Point> {
    let q1 = Point::new((3.0 * a.x - p0.x) / 2.0, (3.0 * a.y - p0.y) / 2.0);
    let q2 = Point::new((3.0 * b.x - p3.x) / 2.0, (3.0 * b.y - p3.y) / 2.0);
    let scale =
        p0.x.abs()
            .max(p0.y.abs())
            .max(p3.x.abs())
            .max(p3.y.abs())
            .max(1.0);
    (q1.distance(q2) <= 1e-9 * scale).then_some(q1)
}

/// How closely outlines cut to the canvas follow their curves.
const CLIP_FLATNESS: f64 = 0.05;

/// Outlines fit to draw on a `w` x `h` canvas with `margin` around it: those with a point that
/// is not finite dropped; `None` when nothing is left near the canvas. Outlines reaching far
/// beyond it (more than [`FAR`] canvas sizes) are cut to the margin (as polygons when `filled`,
/// as polylines otherwise), so far-out coordinates draw what they should without overflowing
/// the rasteriser; nearer ones are kept whole, so that dashes keep their phase.
fn near_canvas(
    subpaths: &[Subpath],
    w: u32,
    h: u32,
    margin: f64,
    filled: bool,
) -> Option<Vec<Subpath>> {
    let finite: Vec<Subpath> = subpaths
        .iter()
        .filter(|sp| sp.points().all(|p| p.is_finite()))
        .cloned()
        .collect();
    let bounds = Bounds::of(&finite)?;
    let guard = Bounds {
        min: Point::new(-margin, -margin),
        max: Point::new(w as f64 + margin, h as f64 + margin),
    };
    if !guard.meets(&bounds) {
        return None;
    }
    let far = margin + FAR * (w + h) as f64;
    let reach = Bounds {
        min: Point::new(-far, -far),
        max: Point::new(w as f64 + far, h as f64 + far),
    };
    if reach.contains(&bounds) {
        return Some(finite);
    }
    Some(if filled {
        finite
            .iter()
            .map(|sp| clip_polygon(&sp.flatten(CLIP_FLATNESS), &guard))
            .filter(|p| p.len() >= 3)
            .map(|p| Subpath::polyline(&p, true))
            .collect()
    } else {
        finite
            .iter()
            .flat_map(|sp| clip_polyline(&sp.flatten(CLIP_FLATNESS), &guard))
            .map(|p| Subpath::polyline(&p, false))
            .collect()
    })
}

/// How far outlines may reach beyond the canvas, in canvas sizes (width + height), before they
/// are cut to it.
const FAR: f64 = 8.0;

fn spread(s: Spread) -> tiny_skia::SpreadMode {
    match s {
        Spread::Pad => tiny_skia::SpreadMode::Pad,
        Spread::Reflect => tiny_skia::SpreadMode::Reflect,
        Spread::Repeat => tiny_skia::SpreadMode::Repeat,
    }
}

fn gradient_shader(
    g: &Gradient,
    radial: bool,
    to_space: &Affine,
) -> Option<tiny_skia::Shader<'static>> {
    let stops: Vec<tiny_skia::GradientStop> = g
        .stops
        .iter()
        .map(|s| tiny_skia::GradientStop::new(s.offset, colour(s.colour)))
        .collect();
    let ts = transform(&g.transform.then(to_space));
    let pt = |p: Point| tiny_skia::Point::from_xy(p.x as f32, p.y as f32);
    if radial {
        tiny_skia::RadialGradient::new(
            pt(g.start),
            g.start_radius.max(0.0),
            pt(g.end),
            g.radius.max(0.0),
            stops,
            spread(g.spread),
            ts,
        )
    } else {
        tiny_skia::LinearGradient::new(pt(g.start), pt(g.end), stops, spread(g.spread), ts)
    }
}

/// Draws `p` through `f` (which fills or strokes with a paint): `to_space` takes canvas
/// coordinates to those the path is drawn in.
fn with_paint(
    p: &Paint,
    anti_alias: bool,
    to_space: &Affine,
    f: &mut dyn FnMut(&tiny_skia::Paint),
) {
    let mut paint = tiny_skia::Paint {
        anti_alias,
        ..tiny_skia::Paint::default()
    };
    match p {
        Paint::Solid(c) => paint.set_color(colour(*c)),
        Paint::Linear(g) | Paint::Radial(g) => {
            match gradient_shader(g, matches!(p, Paint::Radial(_)), to_space) {
                Some(s) => paint.shader = s,
                // A degenerate gradient paints its last stop (as resvg does for one stop).
                None => match g.stops.last() {
                    Some(s) => paint.set_color(colour(s.colour)),
                    None => return,
                },
            }
        }
        Paint::Image(i) => {
            let Some(pm) = to_pixmap(&i.pixels) else {
                return;
            };
            let quality = match i.quality {
                ImageQuality::Nearest => tiny_skia::FilterQuality::Nearest,
                ImageQuality::Bilinear => tiny_skia::FilterQuality::Bilinear,
                ImageQuality::Bicubic => tiny_skia::FilterQuality::Bicubic,
            };
            paint.shader = tiny_skia::Pattern::new(
                pm.as_ref(),
                tiny_skia::SpreadMode::Pad,
                quality,
                i.opacity,
                transform(&i.to_canvas.then(to_space)),
            );
            f(&paint);
            return;
        }
    }
    f(&paint);
}

/// Renders `d` at one pixel per user unit over `background` (straight RGBA, or transparent).
/// Outlines reaching far beyond the canvas are cut to a box around it first (and dropped when
/// they miss it); outlines with a point that is not finite are not drawn. The canvas is at
/// least 1 x 1 and must be one a pixmap can hold (readers check it against the pixel limit).
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "r.svg", 1 << 20).unwrap();
/// let img = warpmorph_vector::render(&d, None);
/// assert_eq!(img.dimensions(), (40, 20));
/// assert_eq!(img.get_pixel(10, 10).0, [255, 0, 0, 255]);
/// ```
pub fn render(d: &Drawing, background: Option<Rgba>) -> RgbaImage {
    let side = |v: f32| {
        if v.is_finite() {
            v.ceil().clamp(1.0, 1e9) as u32
        } else {
            1
        }
    };
    let (w, h) = (side(d.width), side(d.height));
    let Some(mut pm) = Pixmap::new(w, h) else {
        return RgbaImage::new(1, 1);
    };
    if let Some(b) = background {
        pm.fill(colour(b));
    }
    draw(d, &mut pm);
    to_image(&pm)
}

/// Draws shapes that are in no layer onto `pm` over what it holds, in order, as [`render`]
/// draws them.
pub fn draw_shapes_onto(shapes: &[Shape], pm: &mut Pixmap) {
    for s in shapes {
        debug_assert!(
            s.layer.is_none(),
            "a shape of a layer needs its drawing's layers"
        );
        draw_shape(s, pm);
    }
}

/// Composites a premultiplied canvas-sized `layer` over `pm` with `opacity`, as a group with
/// opacity is composited.
pub fn composite_layer(pm: &mut Pixmap, layer: &Pixmap, opacity: f32) {
    let paint = tiny_skia::PixmapPaint {
        opacity: opacity.clamp(0.0, 1.0),
        blend_mode: tiny_skia::BlendMode::SourceOver,
        quality: tiny_skia::FilterQuality::Nearest,
    };
    pm.draw_pixmap(0, 0, layer.as_ref(), &paint, Transform::identity(), None);
}

/// Draws the drawing's shapes into `pm` (of the drawing's canvas size), layer by layer.
fn draw(d: &Drawing, pm: &mut Pixmap) {
    let (w, h) = (pm.width(), pm.height());
    let mut open: Vec<(usize, Pixmap)> = Vec::new();
    for shape in &d.shapes {
        let want = d.layer_chain(shape.layer);
        let keep = open
            .iter()
            .zip(&want)
            .take_while(|((a, _), b)| a == *b)
            .count();
        while open.len() > keep {
            close(d, &mut open, pm);
        }
        for &l in &want[keep..] {
            match Pixmap::new(w, h) {
                Some(layer) => open.push((l, layer)),
                None => return,
            }
        }
        let target = match open.last_mut() {
            Some((_, layer)) => layer,
            None => &mut *pm,
        };
        draw_shape(shape, target);
    }
    while !open.is_empty() {
        close(d, &mut open, pm);
    }
}

/// Composites the innermost open layer into the one around it (or the canvas).
fn close(d: &Drawing, open: &mut Vec<(usize, Pixmap)>, canvas: &mut Pixmap) {
    let (l, mut layer) = open.pop().expect("an open layer");
    let spec = &d.layers[l];
    if let Some(c) = &spec.clip {
        apply_clip(c, &mut layer);
    }
    if let Some(m) = &spec.mask {
        apply_mask(m, &mut layer);
    }
    let target = match open.last_mut() {
        Some((_, p)) => p,
        None => canvas,
    };
    let paint = tiny_skia::PixmapPaint {
        opacity: spec.opacity.clamp(0.0, 1.0),
        blend_mode: tiny_skia::BlendMode::SourceOver,
        quality: tiny_skia::FilterQuality::Nearest,
    };
    target.draw_pixmap(0, 0, layer.as_ref(), &paint, Transform::identity(), None);
}

/// Keeps what lies inside the clip path (resvg's way: the clip's shapes clear a black pixmap,
/// whose inverted alpha masks the layer).
fn apply_clip(c: &Clip, layer: &mut Pixmap) {
    let (w, h) = (layer.width(), layer.height());
    let Some(mut cover) = Pixmap::new(w, h) else {
        return;
    };
    cover.fill(Color::BLACK);
    for s in &c.shapes {
        let Some(parts) = near_canvas(&s.subpaths, w, h, 2.0, true) else {
            continue;
        };
        let Some(path) = path_of(&parts, true) else {
            continue;
        };
        let mut p = paint(Color::BLACK);
        p.anti_alias = s.anti_alias;
        p.blend_mode = tiny_skia::BlendMode::Clear;
        let rule = if s.even_odd {
            FillRule::EvenOdd
        } else {
            FillRule::Winding
        };
        cover.fill_path(&path, &p, rule, Transform::identity(), None);
    }
    if let Some(inner) = &c.clip {
        apply_clip(inner, layer);
    }
    let mut mask = tiny_skia::Mask::from_pixmap(cover.as_ref(), tiny_skia::MaskType::Alpha);
    mask.invert();
    layer.apply_mask(&mask);
}

/// Scales the layer by the mask's luminance (or alpha) inside its region.
fn apply_mask(m: &Mask, layer: &mut Pixmap) {
    let (w, h) = (layer.width(), layer.height());
    let Some(mut content) = Pixmap::new(w, h) else {
        return;
    };
    draw(&m.content, &mut content);
    if let Some(mut region) = tiny_skia::Mask::new(w, h) {
        if let Some(path) = near_canvas(&m.region, w, h, 2.0, true).and_then(|p| path_of(&p, true))
        {
            region.fill_path(&path, FillRule::Winding, true, Transform::identity());
        }
        content.apply_mask(&region);
    }
    if let Some(inner) = &m.mask {
        apply_mask(inner, layer);
    }
    let kind = if m.luminance {
        tiny_skia::MaskType::Luminance
    } else {
        tiny_skia::MaskType::Alpha
    };
    layer.apply_mask(&tiny_skia::Mask::from_pixmap(content.as_ref(), kind));
}

/// The largest factor by which `t` stretches a length.
fn stretch(t: &Affine) -> f64 {
    let [a, b, _, d, e, _] = t.m;
    // The largest singular value of [[a, b], [d, e]].
    let s = a * a + b * b + d * d + e * e;
    let q = ((a * a + b * b - d * d - e * e).powi(2) + 4.0 * (a * d + b * e).powi(2)).sqrt();
    ((s + q) / 2.0).sqrt()
}

fn draw_shape(shape: &Shape, pm: &mut Pixmap) {
    if shape.style.stroke_first {
        stroke_shape(shape, pm);
        fill_shape(shape, pm);
    } else {
        fill_shape(shape, pm);
        stroke_shape(shape, pm);
    }
}

fn fill_shape(shape: &Shape, pm: &mut Pixmap) {
    let st = &shape.style;
    let Some(fill) = &st.fill else {
        return;
    };
    let Some(parts) = near_canvas(&shape.subpaths, pm.width(), pm.height(), 2.0, true) else {
        return;
    };
    let Some(path) = path_of(&parts, true) else {
        return;
    };
    // A line (no area) is not filled (as resvg).
    let b = path.bounds();
    if b.width() == 0.0 || b.height() == 0.0 {
        return;
    }
    let rule = if st.even_odd {
        FillRule::EvenOdd
    } else {
        FillRule::Winding
    };
    with_paint(fill, st.anti_alias, &Affine::IDENTITY, &mut |p| {
        pm.fill_path(&path, p, rule, Transform::identity(), None)
    });
}

fn stroke_shape(shape: &Shape, pm: &mut Pixmap) {
    let st = &shape.style;
    let Some(s) = &st.stroke else {
        return;
    };
    if !(s.width.is_finite() && s.width > 0.0) {
        return;
    }
    let Some(back) = s.transform.inverse() else {
        return;
    };
    // Strokes wider than twice the canvas's perimeter draw the same as that.
    let (w, h) = (pm.width(), pm.height());
    let limit = 4.0 * (w + h) as f64;
    let k = stretch(&s.transform);
    let width = (s.width as f64).min(limit / k.max(1e-30));
    let reach = width * k * s.miter_limit.max(1.0) as f64;
    let margin = 2.0 + reach.min(limit);
    let Some(mut parts) = near_canvas(&shape.subpaths, w, h, margin, false) else {
        return;
    };
    for sp in &mut parts {
        sp.transform(&back);
    }
    let Some(path) = path_of(&parts, true) else {
        return;
    };
    let mut stroke = Stroke {
        width: width as f32,
        miter_limit: s.miter_limit.max(1.0),
        line_cap: match s.cap {
            LineCap::Butt => tiny_skia::LineCap::Butt,
            LineCap::Round => tiny_skia::LineCap::Round,
            LineCap::Square => tiny_skia::LineCap::Square,
        },
        line_join: match s.join {
            LineJoin::Miter => tiny_skia::LineJoin::Miter,
            LineJoin::MiterClip => tiny_skia::LineJoin::MiterClip,
            LineJoin::Round => tiny_skia::LineJoin::Round,
            LineJoin::Bevel => tiny_skia::LineJoin::Bevel,
        },
        dash: None,
    };
    if !s.dash.is_empty() {
        stroke.dash = tiny_skia::StrokeDash::new(s.dash.clone(), s.dash_offset);
    }
    let ts = transform(&s.transform);
    with_paint(&s.paint, st.anti_alias, &back, &mut |p| {
        pm.stroke_path(&path, p, &stroke, ts, None)
    });
}
