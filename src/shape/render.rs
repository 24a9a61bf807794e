//! Drawing shapes into an image with tiny-skia (anti-aliased).

use super::{Drawing, Rgba, Seg};
use image::RgbaImage;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba(c[0], c[1], c[2], c[3].clamp(0.0, 1.0)).unwrap_or(Color::BLACK));
    p.anti_alias = true;
    p
}

/// Renders `d` at one pixel per user unit over `background` (straight RGBA, or transparent).
pub fn render(d: &Drawing, background: Option<Rgba>) -> RgbaImage {
    let (w, h) = (
        d.width.ceil().max(1.0) as u32,
        d.height.ceil().max(1.0) as u32,
    );
    let mut pm = Pixmap::new(w, h).expect("canvas of positive size");
    if let Some(b) = background {
        pm.fill(Color::from_rgba(b[0], b[1], b[2], b[3]).unwrap_or(Color::WHITE));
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
            pm.fill_path(&path, &paint(c), rule, Transform::identity(), None);
        }
        if let Some((c, width)) = shape.style.stroke {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(c), &stroke, Transform::identity(), None);
        }
    }
    RgbaImage::from_fn(w, h, |x, y| {
        let c = pm.pixel(x, y).expect("inside").demultiply();
        image::Rgba([c.red(), c.green(), c.blue(), c.alpha()])
    })
}
