//! A picture for checking correspondences: the image with its triangle mesh and numbered points
//! drawn over it, anti-aliased with tiny-skia.

use crate::render::{paint, to_image};
use image::RgbaImage;
use tiny_skia::{Color, FillRule, PathBuilder, Pixmap, Rect, Stroke, Transform};
use warpmorph_core::geom::Point;

/// Image pixel centres are at integers; tiny-skia's pixel (0,0) covers [0,1]²: shift by half.
pub fn to_svg_units(p: Point) -> (f32, f32) {
    (p.x as f32 + 0.5, p.y as f32 + 0.5)
}

/// Which points get their number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Labels {
    /// None.
    Off,
    /// Every point, each placed where it overlaps the fewest labels and dots drawn so far.
    On,
    /// Those whose label can be placed without overlapping another label or a dot (the
    /// default): crowded points are left unnumbered.
    #[default]
    Auto,
}

/// An axis-aligned box `[x0, x1] x [y0, y1]`.
#[derive(Clone, Copy)]
struct Boxed {
    x0: f32,
    y0: f32,
    x1: f32,
    y1: f32,
}

impl Boxed {
    fn overlap(&self, o: &Boxed) -> f32 {
        let w = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0.0);
        let h = (self.y1.min(o.y1) - self.y0.max(o.y0)).max(0.0);
        w * h
    }
}

/// Where the labels of the first `labelled` points go (the top-left of their text), or `None`
/// for a point left unnumbered: around its dot (right, left, above, below, then the corners),
/// inside the image where possible, avoiding other labels and dots.
fn place_labels(
    points: &[(f32, f32)],
    labelled: usize,
    labels: Labels,
    size: (u32, u32),
    scale: f32,
) -> Vec<Option<(f32, f32)>> {
    let r = 3.0 * scale;
    let cell = 1.4 * scale;
    let dots: Vec<Boxed> = points
        .iter()
        .map(|&(x, y)| Boxed {
            x0: x - r,
            y0: y - r,
            x1: x + r,
            y1: y + r,
        })
        .collect();
    let mut placed: Vec<Boxed> = Vec::new();
    let mut out = Vec::with_capacity(labelled);
    for (i, &(x, y)) in points.iter().enumerate().take(labelled) {
        if labels == Labels::Off {
            out.push(None);
            continue;
        }
        let text = (i + 1).to_string();
        let (w, h) = (text.len() as f32 * 4.0 * cell + cell, 7.0 * cell);
        let gap = r + 1.0;
        // Candidate boxes (top-left corners), best first.
        let candidates = [
            (x + gap, y - h / 2.0),
            (x - gap - w, y - h / 2.0),
            (x - w / 2.0, y - gap - h),
            (x - w / 2.0, y + gap),
            (x + gap, y - gap - h),
            (x - gap - w, y - gap - h),
            (x + gap, y + gap),
            (x - gap - w, y + gap),
        ];
        let score = |&(bx, by): &(f32, f32)| {
            let b = Boxed {
                x0: bx,
                y0: by,
                x1: bx + w,
                y1: by + h,
            };
            let hits: f32 = placed.iter().map(|o| b.overlap(o)).sum::<f32>()
                + dots
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, o)| b.overlap(o))
                    .sum::<f32>();
            let outside = bx < 0.0 || by < 0.0 || bx + w > size.0 as f32 || by + h > size.1 as f32;
            (hits, outside)
        };
        let best = candidates
            .iter()
            .map(|c| (c, score(c)))
            .min_by(|a, b| {
                let key = |s: &(f32, bool)| (s.0 > 0.0, s.1, s.0);
                let (ka, kb) = (key(&a.1), key(&b.1));
                ka.0.cmp(&kb.0)
                    .then(ka.1.cmp(&kb.1))
                    .then(ka.2.total_cmp(&kb.2))
            })
            .expect("candidates");
        let ((bx, by), (hits, _)) = best;
        if labels == Labels::Auto && hits > 0.0 {
            out.push(None);
            continue;
        }
        placed.push(Boxed {
            x0: *bx,
            y0: *by,
            x1: bx + w,
            y1: by + h,
        });
        out.push(Some((bx + cell, by + cell)));
    }
    out
}

/// Draws `triangles` over `points` and numbers the first `labelled` points 1, 2, ... as
/// `labels` says (the border points that follow are drawn unnumbered); returns the picture and
/// how many of the `labelled` points were left unnumbered.
pub fn draw_overlay(
    image: &RgbaImage,
    points: &[Point],
    triangles: &[[u32; 3]],
    labelled: usize,
    highlight: &[[u32; 3]],
    labels: Labels,
) -> (RgbaImage, usize) {
    let (w, h) = image.dimensions();
    let mut pm = pixmap_of(image);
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

    let centres: Vec<(f32, f32)> = points.iter().map(|&p| to_svg_units(p)).collect();
    let places = place_labels(&centres, labelled.min(points.len()), labels, (w, h), scale);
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
    }
    for (i, place) in places.iter().enumerate() {
        if let Some((x, y)) = place {
            label(&mut pm, &(i + 1).to_string(), *x, *y, scale);
        }
    }
    let unnumbered = places.iter().filter(|p| p.is_none()).count();
    (
        to_image(&pm),
        if labels == Labels::Off { 0 } else { unnumbered },
    )
}

/// Draws feature lines over `image`: each segment from its start (a dot) to its end (an
/// arrowhead), numbered at its midpoint as `labels` says; returns the picture and how many
/// lines were left unnumbered.
pub fn draw_lines(
    image: &RgbaImage,
    segments: &[warpmorph_core::geom::Segment],
    labels: Labels,
) -> (RgbaImage, usize) {
    let (w, h) = image.dimensions();
    let mut pm = pixmap_of(image);
    let scale = (w.min(h) as f32 / 512.0).max(0.5);
    let mut pb = PathBuilder::new();
    for s in segments {
        let (a, b) = (to_svg_units(s.p), to_svg_units(s.q));
        pb.move_to(a.0, a.1);
        pb.line_to(b.0, b.1);
        // The arrowhead: two strokes back from the end at ±25°.
        let (dx, dy) = (a.0 - b.0, a.1 - b.1);
        let len = (dx * dx + dy * dy).sqrt().max(1e-6);
        let head = (7.0 * scale).min(len / 2.0);
        for ang in [0.44f32, -0.44] {
            let (c, sn) = (ang.cos(), ang.sin());
            let (ux, uy) = ((dx * c - dy * sn) / len, (dx * sn + dy * c) / len);
            pb.move_to(b.0, b.1);
            pb.line_to(b.0 + ux * head, b.1 + uy * head);
        }
    }
    if let Some(path) = pb.finish() {
        for (color, width) in [
            (Color::from_rgba8(0, 0, 0, 140), 3.2),
            (Color::from_rgba8(255, 120, 220, 255), 1.6),
        ] {
            let stroke = Stroke {
                width: width * scale,
                line_cap: tiny_skia::LineCap::Round,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(color), &stroke, Transform::identity(), None);
        }
    }
    for s in segments {
        let (x, y) = to_svg_units(s.p);
        if let Some(dot) = PathBuilder::from_circle(x, y, 2.5 * scale) {
            pm.fill_path(
                &dot,
                &paint(Color::from_rgba8(255, 220, 0, 255)),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
    let mids: Vec<(f32, f32)> = segments
        .iter()
        .map(|s| to_svg_units(s.p.midpoint(s.q)))
        .collect();
    let places = place_labels(&mids, mids.len(), labels, (w, h), scale);
    for (i, place) in places.iter().enumerate() {
        if let Some((x, y)) = place {
            label(&mut pm, &(i + 1).to_string(), *x, *y, scale);
        }
    }
    let unnumbered = places.iter().filter(|p| p.is_none()).count();
    (
        to_image(&pm),
        if labels == Labels::Off { 0 } else { unnumbered },
    )
}

/// Two images side by side (A left, B right, tops aligned) with each pair of points joined by
/// a line and numbered on both sides, one colour per pair.
pub fn draw_pairs(a: &RgbaImage, b: &RgbaImage, pa: &[Point], pb: &[Point]) -> RgbaImage {
    let (w, h) = (a.width() + b.width(), a.height().max(b.height()));
    let mut canvas = RgbaImage::from_pixel(w, h, image::Rgba([40, 40, 40, 255]));
    image::imageops::overlay(&mut canvas, a, 0, 0);
    image::imageops::overlay(&mut canvas, b, a.width() as i64, 0);
    let mut pm = pixmap_of(&canvas);
    let scale = (a.width().min(a.height()) as f32 / 512.0).max(0.5);
    let shift = a.width() as f64;
    let hue = |i: usize| {
        // Golden-angle hues, fully saturated.
        let hh = (i as f32 * 137.508) % 360.0 / 60.0;
        let x = 1.0 - (hh % 2.0 - 1.0).abs();
        let (r, g, bb) = match hh as u32 {
            0 => (1.0, x, 0.0),
            1 => (x, 1.0, 0.0),
            2 => (0.0, 1.0, x),
            3 => (0.0, x, 1.0),
            4 => (x, 0.0, 1.0),
            _ => (1.0, 0.0, x),
        };
        Color::from_rgba(r, g, bb, 0.9).expect("in range")
    };
    for (i, (p, q)) in pa.iter().zip(pb).enumerate() {
        let (x0, y0) = to_svg_units(*p);
        let (x1, y1) = to_svg_units(Point::new(q.x + shift, q.y));
        let mut pb_ = PathBuilder::new();
        pb_.move_to(x0, y0);
        pb_.line_to(x1, y1);
        if let Some(path) = pb_.finish() {
            let stroke = Stroke {
                width: scale,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(hue(i)), &stroke, Transform::identity(), None);
        }
        for (x, y) in [(x0, y0), (x1, y1)] {
            if let Some(dot) = PathBuilder::from_circle(x, y, 3.0 * scale) {
                pm.fill_path(
                    &dot,
                    &paint(hue(i)),
                    FillRule::Winding,
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    for (i, p) in pa.iter().enumerate() {
        let (x, y) = to_svg_units(*p);
        label(
            &mut pm,
            &(i + 1).to_string(),
            x + 4.0 * scale,
            y + 3.0 * scale,
            scale,
        );
        let (x, y) = to_svg_units(Point::new(pb[i].x + shift, pb[i].y));
        label(
            &mut pm,
            &(i + 1).to_string(),
            x + 4.0 * scale,
            y + 3.0 * scale,
            scale,
        );
    }
    to_image(&pm)
}

/// The image as a premultiplied pixmap to draw on.
fn pixmap_of(image: &RgbaImage) -> Pixmap {
    let mut pm = Pixmap::new(image.width(), image.height()).expect("non-empty image");
    for (dst, src) in pm.pixels_mut().iter_mut().zip(image.pixels()) {
        *dst = tiny_skia::ColorU8::from_rgba(src[0], src[1], src[2], src[3]).premultiply();
    }
    pm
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
        let glyph = warpmorph_core::glyphs::DIGITS[(ch - b'0') as usize];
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_labels_never_cover_each_other_or_a_dot() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as f32 / (1u64 << 31) as f32
        };
        let pts: Vec<(f32, f32)> = (0..80)
            .map(|_| (40.0 + 60.0 * next(), 40.0 + 60.0 * next()))
            .collect();
        let scale = 1.0;
        let places = place_labels(&pts, pts.len(), Labels::Auto, (140, 140), scale);
        let cell = 1.4 * scale;
        let boxes: Vec<(usize, Boxed)> = places
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let (x, y) = (*p)?;
                let w = (i + 1).to_string().len() as f32 * 4.0 * cell + cell;
                Some((
                    i,
                    Boxed {
                        x0: x - cell,
                        y0: y - cell,
                        x1: x - cell + w,
                        y1: y - cell + 7.0 * cell,
                    },
                ))
            })
            .collect();
        assert!(boxes.len() >= 10, "only {} numbered", boxes.len());
        for (k, (i, a)) in boxes.iter().enumerate() {
            for (_, b) in &boxes[k + 1..] {
                assert!(a.overlap(b) <= 1e-3, "two labels overlap");
            }
            for (j, &(x, y)) in pts.iter().enumerate().filter(|&(j, _)| j != *i) {
                let dot = Boxed {
                    x0: x - 3.0,
                    y0: y - 3.0,
                    x1: x + 3.0,
                    y1: y + 3.0,
                };
                assert!(
                    a.overlap(&dot) <= 1e-3,
                    "label {} covers point {}",
                    i + 1,
                    j + 1
                );
            }
        }
        // On: every point numbered; off: none.
        let all = place_labels(&pts, pts.len(), Labels::On, (140, 140), scale);
        assert!(all.iter().all(Option::is_some));
        let none = place_labels(&pts, pts.len(), Labels::Off, (140, 140), scale);
        assert!(none.iter().all(Option::is_none));
    }
}
