//! A picture for checking correspondences: the image with its triangle mesh and numbered points
//! drawn over it, anti-aliased with tiny-skia.

use crate::geom::Point;
use crate::shape::render::{paint, to_image};
use image::RgbaImage;
use tiny_skia::{Color, FillRule, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// 3x5 bitmap digits, one row per 3 bits, top row first.
const DIGITS: [[u8; 5]; 10] = [
    [0b111, 0b101, 0b101, 0b101, 0b111],
    [0b010, 0b110, 0b010, 0b010, 0b111],
    [0b111, 0b001, 0b111, 0b100, 0b111],
    [0b111, 0b001, 0b011, 0b001, 0b111],
    [0b101, 0b101, 0b111, 0b001, 0b001],
    [0b111, 0b100, 0b111, 0b001, 0b111],
    [0b111, 0b100, 0b111, 0b101, 0b111],
    [0b111, 0b001, 0b010, 0b010, 0b010],
    [0b111, 0b101, 0b111, 0b101, 0b111],
    [0b111, 0b101, 0b111, 0b001, 0b111],
];

/// Image pixel centres are at integers; tiny-skia's pixel (0,0) covers [0,1]²: shift by half.
pub fn to_svg_units(p: Point) -> (f32, f32) {
    (p.x as f32 + 0.5, p.y as f32 + 0.5)
}

/// Draws `triangles` over `points` and labels the first `labelled` points 1, 2, ... (the border
/// points that follow are drawn unlabelled).
pub fn draw_overlay(
    image: &RgbaImage,
    points: &[Point],
    triangles: &[[u32; 3]],
    labelled: usize,
    highlight: &[[u32; 3]],
) -> RgbaImage {
    let (w, h) = image.dimensions();
    let mut pm = Pixmap::new(w, h).expect("non-empty image");
    for (dst, src) in pm.pixels_mut().iter_mut().zip(image.pixels()) {
        let c = tiny_skia::ColorU8::from_rgba(src[0], src[1], src[2], src[3]);
        *dst = c.premultiply();
    }
    let scale = (w.min(h) as f32 / 512.0).max(0.5);
    let mesh_paint = |tris: &[[u32; 3]], color: Color, width: f32, pm: &mut Pixmap| {
        let mut pb = PathBuilder::new();
        for t in tris {
            let [a, b, c] = t.map(|i| to_svg_units(points[i as usize]));
            pb.move_to(a.0, a.1);
            pb.line_to(b.0, b.1);
            pb.line_to(c.0, c.1);
            pb.close();
        }
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width: width * scale,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(color), &stroke, Transform::identity(), None);
        }
    };
    mesh_paint(triangles, Color::from_rgba8(0, 0, 0, 110), 2.2, &mut pm);
    mesh_paint(
        triangles,
        Color::from_rgba8(80, 255, 120, 220),
        1.0,
        &mut pm,
    );
    mesh_paint(highlight, Color::from_rgba8(255, 40, 40, 255), 2.0, &mut pm);

    for (i, &p) in points.iter().enumerate() {
        let (x, y) = to_svg_units(p);
        let r = 3.0 * scale;
        if let Some(dot) = PathBuilder::from_circle(x, y, r) {
            let fill = if i < labelled {
                Color::from_rgba8(255, 220, 0, 255)
            } else {
                Color::from_rgba8(0, 200, 255, 255)
            };
            pm.fill_path(
                &dot,
                &paint(fill),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
            let edge = Stroke {
                width: scale,
                ..Stroke::default()
            };
            pm.stroke_path(
                &dot,
                &paint(Color::BLACK),
                &edge,
                Transform::identity(),
                None,
            );
        }
        if i < labelled {
            label(
                &mut pm,
                &(i + 1).to_string(),
                x + r + 1.0,
                y - 3.5 * scale,
                scale,
            );
        }
    }
    to_image(&pm)
}

/// Writes `text` (digits) with its top-left at (x, y), white on a dark box.
fn label(pm: &mut Pixmap, text: &str, x: f32, y: f32, scale: f32) {
    let cell = 1.4 * scale;
    let width = text.len() as f32 * 4.0 * cell + cell;
    if let Some(bg) = Rect::from_xywh(x - cell, y - cell, width, 7.0 * cell) {
        pm.fill_rect(
            bg,
            &paint(Color::from_rgba8(0, 0, 0, 170)),
            Transform::identity(),
            None,
        );
    }
    let mut pb = PathBuilder::new();
    for (k, ch) in text.bytes().enumerate() {
        let glyph = DIGITS[(ch - b'0') as usize];
        let gx = x + k as f32 * 4.0 * cell;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    if let Some(r) =
                        Rect::from_xywh(gx + col as f32 * cell, y + row as f32 * cell, cell, cell)
                    {
                        pb.push_rect(r);
                    }
                }
            }
        }
    }
    if let Some(path) = pb.finish() {
        pm.fill_path(
            &path,
            &paint(Color::WHITE),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
}
