//! How a second image is put onto the frame of a first of another size: stretched, fitted or
//! filled, resampled in premultiplied alpha, with where its pixels (and so its points) went.

use crate::geom::Point;
use image::RgbaImage;

/// What is done with a second image of another size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Resize {
    /// Refuse it.
    #[default]
    No,
    /// Scale it (and its points) to the first image's size, the aspect ratio changing if
    /// need be.
    Stretch,
    /// Scale it uniformly to fit inside the first image, centred; the margins are transparent.
    Fit,
    /// Scale it uniformly to cover the first image, centred; what overhangs is cut off.
    Fill,
}

/// How the second image's pixels were placed in the first's frame: image coordinates (pixel
/// centres at integers) `p` go to `(p + 0.5) · scale - 0.5 + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Scale in x and y.
    pub scale: (f64, f64),
    /// Offset in x and y, pixels.
    pub offset: (f64, f64),
}

impl Placement {
    /// Where a point of the placed image's file lands.
    pub fn apply(&self, p: Point) -> Point {
        Point::new(
            (p.x + 0.5) * self.scale.0 - 0.5 + self.offset.0,
            (p.y + 0.5) * self.scale.1 - 0.5 + self.offset.1,
        )
    }
}

/// `img` scaled to `w` x `h` (Catmull-Rom) in premultiplied alpha, so transparent pixels lend
/// no colour to their neighbours.
pub fn resize_premultiplied(img: &RgbaImage, w: u32, h: u32) -> RgbaImage {
    let pre = image::Rgba32FImage::from_fn(img.width(), img.height(), |x, y| {
        // Channels in [0, 1], as the image crate's float images keep them.
        let p = img.get_pixel(x, y).0.map(|c| c as f32 / 255.0);
        image::Rgba([p[0] * p[3], p[1] * p[3], p[2] * p[3], p[3]])
    });
    let scaled = image::imageops::resize(&pre, w, h, image::imageops::FilterType::CatmullRom);
    RgbaImage::from_fn(w, h, |x, y| {
        let p = scaled.get_pixel(x, y).0;
        let a = p[3].clamp(0.0, 1.0);
        if a * 255.0 < 0.5 {
            return image::Rgba([0, 0, 0, 0]);
        }
        let c = |v: f32| (v / a * 255.0).clamp(0.0, 255.0).round() as u8;
        image::Rgba([c(p[0]), c(p[1]), c(p[2]), (a * 255.0).round() as u8])
    })
}

/// `img` put onto a frame of `frame` pixels as `resize` says (not [`Resize::No`]), with where
/// its pixels went and whether the result has margins that are transparent (a fit that leaves
/// bands). [`Resize::No`] is taken as a stretch.
pub fn place(img: &RgbaImage, frame: (u32, u32), resize: Resize) -> (RgbaImage, Placement, bool) {
    let sb = img.dimensions();
    let (wa, ha, wb, hb) = (frame.0 as f64, frame.1 as f64, sb.0 as f64, sb.1 as f64);
    match resize {
        Resize::Stretch | Resize::No => (
            resize_premultiplied(img, frame.0, frame.1),
            Placement {
                scale: (wa / wb, ha / hb),
                offset: (0.0, 0.0),
            },
            false,
        ),
        Resize::Fit | Resize::Fill => {
            let s = if resize == Resize::Fit {
                (wa / wb).min(ha / hb)
            } else {
                (wa / wb).max(ha / hb)
            };
            // The scaled size, whole pixels, at least the frame's in the filled direction.
            let side = |v: f64, frame: f64| {
                let n = (v * s).round().max(1.0);
                if resize == Resize::Fill {
                    n.max(frame)
                } else {
                    n.min(frame)
                }
            };
            let (nw, nh) = (side(wb, wa), side(hb, ha));
            let scaled = resize_premultiplied(img, nw as u32, nh as u32);
            // Where the scaled image's top-left pixel lands (negative: cut off).
            let (ox, oy) = (((wa - nw) / 2.0).floor(), ((ha - nh) / 2.0).floor());
            let mut canvas = RgbaImage::new(frame.0, frame.1);
            image::imageops::replace(&mut canvas, &scaled, ox as i64, oy as i64);
            let margins = resize == Resize::Fit && (nw < wa || nh < ha);
            (
                canvas,
                Placement {
                    scale: (nw / wb, nh / hb),
                    offset: (ox, oy),
                },
                margins,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resizing_in_premultiplied_alpha_leaves_no_fringe() {
        // Opaque red beside transparent green: scaled up, no pixel turns greenish.
        let img = RgbaImage::from_fn(8, 8, |x, _| {
            if x < 4 {
                image::Rgba([255, 0, 0, 255])
            } else {
                image::Rgba([0, 255, 0, 0])
            }
        });
        let big = resize_premultiplied(&img, 32, 32);
        for p in big.pixels() {
            if p[3] > 0 {
                assert!(p[1] < 3 && p[0] > 250, "{p:?}");
            }
        }
    }
}
