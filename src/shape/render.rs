//! Drawing shapes into an image with tiny-skia (anti-aliased).

use super::clip::{clip_polygon, clip_polyline, Bounds};
use super::{Drawing, Rgba, Seg, Subpath};
use crate::geom::Point;
use image::RgbaImage;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// An anti-aliased solid paint of straight-alpha colour `c`.
pub(crate) fn paint(c: Color) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(c);
    p.anti_alias = true;
    p
}

/// A colour of components in [0, 1] (out-of-range values clamped).
pub(crate) fn colour(c: Rgba) -> Color {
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
pub(crate) fn to_image(pm: &Pixmap) -> RgbaImage {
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

/// The tiny-skia path of outlines (`close`: whether closed outlines are closed).
fn path_of(subpaths: &[Subpath], close: bool) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for sp in subpaths {
        pb.move_to(sp.start.x as f32, sp.start.y as f32);
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => pb.line_to(p.x as f32, p.y as f32),
                Seg::Cubic(a, b, p) => pb.cubic_to(
                    a.x as f32, a.y as f32, b.x as f32, b.y as f32, p.x as f32, p.y as f32,
                ),
            }
        }
        if sp.closed && close {
            pb.close();
        }
    }
    pb.finish()
}

/// How closely outlines cut to the canvas follow their curves.
const CLIP_FLATNESS: f64 = 0.05;

/// Renders `d` at one pixel per user unit over `background` (straight RGBA, or transparent).
/// Outlines reaching far beyond the canvas are cut to a box around it first (and dropped when
/// they miss it), so far-out coordinates draw what they should without overflowing the
/// rasteriser; outlines with a point that is not finite are not drawn. The canvas is at least
/// 1 x 1 and must be one a pixmap can hold (readers check it against the pixel limit).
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
    for shape in &d.shapes {
        let subpaths: Vec<Subpath> = shape
            .subpaths
            .iter()
            .filter(|sp| sp.points().all(|p| p.is_finite()))
            .cloned()
            .collect();
        let Some(bounds) = Bounds::of(&subpaths) else {
            continue;
        };
        // Strokes wider than the canvas's perimeter draw the same as that.
        let limit = 2.0 * (w + h) as f32;
        let stroke = shape.style.stroke.map(|(c, width)| {
            (
                c,
                if width.is_finite() {
                    width.clamp(0.0, limit)
                } else {
                    0.0
                },
            )
        });
        let margin = 2.0 + stroke.map_or(0.0, |(_, sw)| sw as f64);
        let guard = Bounds {
            min: Point::new(-margin, -margin),
            max: Point::new(w as f64 + margin, h as f64 + margin),
        };
        if !guard.meets(&bounds) {
            continue;
        }
        let cut = !guard.contains(&bounds);
        if let Some(c) = shape.style.fill {
            let rule = if shape.style.even_odd {
                FillRule::EvenOdd
            } else {
                FillRule::Winding
            };
            let path = if cut {
                let parts: Vec<Subpath> = subpaths
                    .iter()
                    .map(|sp| clip_polygon(&sp.flatten(CLIP_FLATNESS), &guard))
                    .filter(|p| p.len() >= 3)
                    .map(|p| Subpath::polyline(&p, true))
                    .collect();
                path_of(&parts, true)
            } else {
                path_of(&subpaths, true)
            };
            if let Some(path) = path {
                pm.fill_path(&path, &paint(colour(c)), rule, Transform::identity(), None);
            }
        }
        if let Some((c, width)) = stroke {
            let path = if cut {
                let parts: Vec<Subpath> = subpaths
                    .iter()
                    .flat_map(|sp| clip_polyline(&sp.flatten(CLIP_FLATNESS), &guard))
                    .map(|p| Subpath::polyline(&p, false))
                    .collect();
                path_of(&parts, false)
            } else {
                path_of(&subpaths, true)
            };
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            if let Some(path) = path {
                pm.stroke_path(
                    &path,
                    &paint(colour(c)),
                    &stroke,
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    to_image(&pm)
}
