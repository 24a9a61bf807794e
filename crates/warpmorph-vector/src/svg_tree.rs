//! usvg's tree read into a [`Drawing`]: every path, text run (as outlines) and raster image
//! in canvas coordinates, with its paint; groups that must be drawn apart (opacity, clip path,
//! mask) as layers. Transforms are composed here, group by group, as resvg composes them, so a
//! drawing renders as resvg renders the file.

use super::paint::{Gradient, ImagePaint, ImageQuality, LineCap, LineJoin, Paint, Spread, Stop};
use super::{Clip, ClipShape, Drawing, Layer, Mask, Shape, StrokeStyle, Style, Subpath};
use std::sync::Arc;
use warpmorph_core::geom::{Affine, Point};

/// The affine map of a usvg transform.
pub(crate) fn affine(t: usvg::Transform) -> Affine {
    Affine::new([
        t.sx as f64,
        t.kx as f64,
        t.tx as f64,
        t.ky as f64,
        t.sy as f64,
        t.ty as f64,
    ])
}

/// The tiny-skia transform of an affine map.
pub(crate) fn transform(a: &Affine) -> tiny_skia::Transform {
    let [sx, kx, tx, ky, sy, ty] = a.m.map(|v| v as f32);
    tiny_skia::Transform::from_row(sx, ky, kx, sy, tx, ty)
}

/// An opacity as resvg applies it: quantised to 8 bits.
fn quantised(o: f32) -> f32 {
    ((o * 255.0 + 0.5).floor().clamp(0.0, 255.0)) / 255.0
}

fn rgba(c: usvg::Color, alpha: f32) -> super::Rgba {
    [
        c.red as f32 / 255.0,
        c.green as f32 / 255.0,
        c.blue as f32 / 255.0,
        quantised(alpha),
    ]
}

/// Walks a usvg tree, collecting shapes, layers and what it cannot draw.
pub(crate) struct Reader {
    /// The drawing being filled.
    pub drawing: Drawing,
    /// Most pixels a raster image may have.
    pub max_pixels: u64,
}

impl Reader {
    /// A reader filling an empty drawing of the given canvas.
    pub fn new(width: f32, height: f32, max_pixels: u64) -> Reader {
        Reader {
            drawing: Drawing::new(width, height, Vec::new()),
            max_pixels,
        }
    }

    fn note(&mut self, what: String) {
        if !self.drawing.unsupported.contains(&what) {
            self.drawing.unsupported.push(what);
        }
    }

    /// The children of `g`, under `t` (from `g`'s coordinates to the canvas), into `layer`.
    pub fn children(&mut self, g: &usvg::Group, t: &Affine, layer: Option<usize>) {
        for node in g.children() {
            match node {
                usvg::Node::Group(c) => self.group(c, t, layer),
                usvg::Node::Path(p) => self.path(p, t, layer),
                usvg::Node::Image(i) => self.image(i, t, layer),
                usvg::Node::Text(x) => self.group(x.flattened(), t, layer),
            }
        }
    }

    fn group(&mut self, g: &usvg::Group, parent: &Affine, layer: Option<usize>) {
        let t = affine(g.transform()).then(parent);
        let named = |kind: &str, id: &str| {
            if g.id().is_empty() {
                format!("{kind} \"{id}\"")
            } else {
                format!("{kind} \"{id}\" on <g id=\"{}\">", g.id())
            }
        };
        for f in g.filters() {
            let what = named("the filter", f.id());
            let element = first_id(g).map_or(String::new(), |i| format!(" (element \"{i}\")"));
            self.note(format!(
                "{what}{element} is not supported: drawn unfiltered"
            ));
        }
        if g.blend_mode() != usvg::BlendMode::Normal {
            self.note(format!(
                "the blend mode {:?}{} is not supported: drawn as normal",
                g.blend_mode(),
                first_id(g).map_or(String::new(), |i| format!(" (element \"{i}\")"))
            ));
        }
        let opacity = g.opacity().get();
        if opacity >= 1.0 && g.clip_path().is_none() && g.mask().is_none() {
            self.children(g, &t, layer);
            return;
        }
        let clip = g.clip_path().map(|c| self.clip(c, &t));
        let mask = g.mask().map(|m| self.mask(m, &t));
        self.drawing.layers.push(Layer {
            parent: layer,
            id: g.id().to_string(),
            opacity,
            clip,
            mask,
        });
        let me = Some(self.drawing.layers.len() - 1);
        self.children(g, &t, me);
    }

    fn clip(&mut self, c: &usvg::ClipPath, t: &Affine) -> Clip {
        let base = affine(c.transform()).then(t);
        let mut shapes = Vec::new();
        self.clip_shapes(c.root(), &base, &mut shapes);
        Clip {
            shapes,
            clip: c.clip_path().map(|inner| Box::new(self.clip(inner, t))),
        }
    }

    fn clip_shapes(&mut self, g: &usvg::Group, t: &Affine, out: &mut Vec<ClipShape>) {
        for node in g.children() {
            match node {
                usvg::Node::Path(p) if p.is_visible() => out.push(ClipShape {
                    subpaths: outlines(p.data(), t),
                    even_odd: p
                        .fill()
                        .is_some_and(|f| f.rule() == usvg::FillRule::EvenOdd),
                    anti_alias: p.rendering_mode().use_shape_antialiasing(),
                }),
                usvg::Node::Text(x) => self.clip_shapes(x.flattened(), t, out),
                usvg::Node::Group(c) => {
                    if c.clip_path().is_some() {
                        self.note(format!(
                            "a clip path on an element inside a clip path (\"{}\") is not supported: ignored",
                            c.id()
                        ));
                    }
                    self.clip_shapes(c, &affine(c.transform()).then(t), out)
                }
                _ => {}
            }
        }
    }

    fn mask(&mut self, m: &usvg::Mask, t: &Affine) -> Mask {
        let r = m.rect();
        let corners = [
            (r.left(), r.top()),
            (r.right(), r.top()),
            (r.right(), r.bottom()),
            (r.left(), r.bottom()),
        ]
        .map(|(x, y)| t.apply(Point::new(x as f64, y as f64)));
        let mut inner = Reader::new(self.drawing.width, self.drawing.height, self.max_pixels);
        inner.children(m.root(), t, None);
        for note in std::mem::take(&mut inner.drawing.unsupported) {
            self.note(note);
        }
        Mask {
            luminance: m.kind() == usvg::MaskType::Luminance,
            region: vec![Subpath::polyline(&corners, true)],
            content: Box::new(inner.drawing),
            mask: m.mask().map(|inner| Box::new(self.mask(inner, t))),
        }
    }

    fn paint(&mut self, p: &usvg::Paint, opacity: f32, t: &Affine) -> Option<Paint> {
        let gradient = |b: &usvg::BaseGradient| {
            let stops = b
                .stops()
                .iter()
                .map(|s| Stop {
                    offset: s.offset().get(),
                    colour: rgba(s.color(), s.opacity().get() * opacity),
                })
                .collect();
            let spread = match b.spread_method() {
                usvg::SpreadMethod::Pad => Spread::Pad,
                usvg::SpreadMethod::Reflect => Spread::Reflect,
                usvg::SpreadMethod::Repeat => Spread::Repeat,
            };
            (stops, spread, affine(b.transform()).then(t))
        };
        Some(match p {
            usvg::Paint::Color(c) => Paint::Solid(rgba(*c, opacity)),
            usvg::Paint::LinearGradient(g) => {
                let (stops, spread, transform) = gradient(g);
                Paint::Linear(Gradient {
                    stops,
                    spread,
                    start: Point::new(g.x1() as f64, g.y1() as f64),
                    end: Point::new(g.x2() as f64, g.y2() as f64),
                    start_radius: 0.0,
                    radius: 0.0,
                    transform,
                })
            }
            usvg::Paint::RadialGradient(g) => {
                let (stops, spread, transform) = gradient(g);
                Paint::Radial(Gradient {
                    stops,
                    spread,
                    start: Point::new(g.fx() as f64, g.fy() as f64),
                    end: Point::new(g.cx() as f64, g.cy() as f64),
                    start_radius: g.fr().get(),
                    radius: g.r().get(),
                    transform,
                })
            }
            usvg::Paint::Pattern(pat) => {
                self.note(format!(
                    "the pattern \"{}\" is not supported: its shapes are not painted",
                    pat.id()
                ));
                return None;
            }
        })
    }

    fn path(&mut self, p: &usvg::Path, t: &Affine, layer: Option<usize>) {
        if !p.is_visible() {
            return;
        }
        let subpaths = outlines(p.data(), t);
        if subpaths.is_empty() {
            return;
        }
        let fill = p
            .fill()
            .and_then(|f| self.paint(f.paint(), f.opacity().get(), t));
        let stroke = p.stroke().and_then(|s| {
            let paint = self.paint(s.paint(), s.opacity().get(), t)?;
            Some(StrokeStyle {
                paint,
                width: s.width().get(),
                cap: match s.linecap() {
                    usvg::LineCap::Butt => LineCap::Butt,
                    usvg::LineCap::Round => LineCap::Round,
                    usvg::LineCap::Square => LineCap::Square,
                },
                join: match s.linejoin() {
                    usvg::LineJoin::Miter => LineJoin::Miter,
                    usvg::LineJoin::MiterClip => LineJoin::MiterClip,
                    usvg::LineJoin::Round => LineJoin::Round,
                    usvg::LineJoin::Bevel => LineJoin::Bevel,
                },
                miter_limit: s.miterlimit().get(),
                dash: s.dasharray().map(<[f32]>::to_vec).unwrap_or_default(),
                dash_offset: s.dashoffset(),
                transform: *t,
            })
        });
        self.drawing.shapes.push(Shape {
            id: p.id().to_string(),
            subpaths,
            style: Style {
                fill,
                even_odd: p
                    .fill()
                    .is_some_and(|f| f.rule() == usvg::FillRule::EvenOdd),
                stroke,
                stroke_first: p.paint_order() == usvg::PaintOrder::StrokeAndFill,
                anti_alias: p.rendering_mode().use_shape_antialiasing(),
            },
            layer,
        });
    }

    fn image(&mut self, i: &usvg::Image, t: &Affine, layer: Option<usize>) {
        if !i.is_visible() {
            return;
        }
        let data = match i.kind() {
            usvg::ImageKind::SVG(tree) => {
                self.children(tree.root(), t, layer);
                return;
            }
            usvg::ImageKind::PNG(d)
            | usvg::ImageKind::JPEG(d)
            | usvg::ImageKind::GIF(d)
            | usvg::ImageKind::WEBP(d) => d,
        };
        let name = if i.id().is_empty() {
            "an <image>".to_string()
        } else {
            format!("the <image id=\"{}\">", i.id())
        };
        let pixels = match decode(data, self.max_pixels) {
            Ok(p) => p,
            Err(why) => {
                self.note(format!("{name} is not drawn: {why}"));
                return;
            }
        };
        let (w, h) = (pixels.width() as f64, pixels.height() as f64);
        let corners =
            [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)].map(|(x, y)| t.apply(Point::new(x, y)));
        let quality = match i.rendering_mode() {
            usvg::ImageRendering::OptimizeQuality | usvg::ImageRendering::HighQuality => {
                ImageQuality::Bicubic
            }
            usvg::ImageRendering::Smooth => ImageQuality::Bilinear,
            _ => ImageQuality::Nearest,
        };
        self.drawing.shapes.push(Shape {
            id: i.id().to_string(),
            subpaths: vec![Subpath::polyline(&corners, true)],
            style: Style {
                fill: Some(Paint::Image(ImagePaint {
                    pixels: Arc::new(pixels),
                    to_canvas: *t,
                    quality,
                    opacity: 1.0,
                })),
                ..Style::default()
            },
            layer,
        });
    }
}

/// The pixels of an embedded raster image, refused beyond `max_pixels`.
fn decode(data: &[u8], max_pixels: u64) -> Result<image::RgbaImage, String> {
    let reader = image::ImageReader::new(std::io::Cursor::new(data))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    let (w, h) = reader.into_dimensions().map_err(|e| e.to_string())?;
    if w as u64 * h as u64 > max_pixels {
        return Err(format!(
            "it is {w} x {h} pixels, over the limit of {max_pixels} (raise it with --max-pixels)"
        ));
    }
    image::load_from_memory(data)
        .map(|i| i.to_rgba8())
        .map_err(|e| e.to_string())
}

/// The id of the first element with one inside `g` (what a filter's warning names).
fn first_id(g: &usvg::Group) -> Option<String> {
    if !g.id().is_empty() {
        return Some(g.id().to_string());
    }
    g.children().iter().find_map(|n| match n {
        usvg::Node::Group(c) => first_id(c),
        usvg::Node::Path(p) if !p.id().is_empty() => Some(p.id().to_string()),
        usvg::Node::Image(i) if !i.id().is_empty() => Some(i.id().to_string()),
        _ => None,
    })
}

/// Path data under `t`, as outlines in canvas coordinates.
fn outlines(data: &tiny_skia::Path, t: &Affine) -> Vec<Subpath> {
    let mut subs = super::svg::subpaths_of(data);
    for sp in &mut subs {
        sp.transform(t);
    }
    subs
}
