//! Drawing shapes into an image with tiny-skia (anti-aliased).

use super::{Drawing, Rgba, Seg};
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

/// Renders `d` at one pixel per user unit over `background` (straight RGBA, or transparent).
pub fn render(d: &Drawing, background: Option<Rgba>) -> RgbaImage {
    let (w, h) = (
        d.width.ceil().max(1.0) as u32,
        d.height.ceil().max(1.0) as u32,
    );
    let mut pm = Pixmap::new(w, h).expect("canvas of positive size");
    if let Some(b) = background {
        pm.fill(colour(b));
    }
    for shape in &d.shapes {
        let mut pb = PathBuilder::new();
        for sp in &shape.subpaths {
            pb.move_to(sp.start.x as f32, sp.start.y as f32);
            for seg in &sp.segs {
                match *seg {
                    Seg::Line(p) => pb.line_to(p.x as f32, p.y as f32),
                    Seg::Cubic(a, b, p) => pb.cubic_to(
                        a.x as f32, a.y as f32, b.x as f32, b.y as f32, p.x as f32, p.y as f32,
                    ),
                }
            }
            if sp.closed {
                pb.close();
            }
        }
        let Some(path) = pb.finish() else { continue };
        if let Some(c) = shape.style.fill {
            let rule = if shape.style.even_odd {
                FillRule::EvenOdd
            } else {
                FillRule::Winding
            };
            pm.fill_path(&path, &paint(colour(c)), rule, Transform::identity(), None);
        }
        if let Some((c, width)) = shape.style.stroke {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            pm.stroke_path(
                &path,
                &paint(colour(c)),
                &stroke,
                Transform::identity(),
                None,
            );
        }
    }
    to_image(&pm)
}
