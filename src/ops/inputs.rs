//! Reading an operation's inputs: images (one or a pair of one size), and the correspondence
//! between them (point files or control grids), checked and told in the files' terms.

use crate::error::{Error, Invalid};
pub use crate::io::image::Loaded;
use image::RgbaImage;
use std::path::{Path, PathBuf};

/// Where a correspondence comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Correspond {
    /// Two point files: the same features in the same order.
    Points {
        /// Points in the first image (a warp's source).
        a: PathBuf,
        /// The same features in the second (a warp's destination).
        b: PathBuf,
    },
    /// Two control-grid files of one size.
    Grids {
        /// The grid over the first image.
        a: PathBuf,
        /// The same grid over the second.
        b: PathBuf,
    },
    /// No files: dense optical flow both ways finds the correspondence (morphs only).
    Flow,
    /// Two line files: the same feature lines in the same order.
    Lines {
        /// Lines in the first image.
        a: PathBuf,
        /// The same lines in the second.
        b: PathBuf,
    },
}

impl Correspond {
    /// Whether the correspondence is a pair of grids.
    pub fn is_grids(&self) -> bool {
        matches!(self, Correspond::Grids { .. })
    }

    /// The kind of files.
    pub fn inputs(&self) -> super::Inputs {
        match self {
            Correspond::Points { .. } => super::Inputs::Points,
            Correspond::Grids { .. } => super::Inputs::Grids,
            Correspond::Lines { .. } => super::Inputs::Lines,
            Correspond::Flow => super::Inputs::Flow,
        }
    }
}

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

/// Two images of one size; the second may have been scaled from `scaled_from`.
pub struct Pair {
    /// The first image.
    pub a: Loaded,
    /// The second, at the first's size.
    pub b: Loaded,
    /// The second image's own size, when it was scaled.
    pub scaled_from: Option<(u32, u32)>,
    /// Where the second image's pixels went, when it was scaled.
    pub placement: Option<Placement>,
}

impl Placement {
    /// Where a point of the placed image's file lands.
    pub fn apply(&self, p: crate::geom::Point) -> crate::geom::Point {
        crate::geom::Point::new(
            (p.x + 0.5) * self.scale.0 - 0.5 + self.offset.0,
            (p.y + 0.5) * self.scale.1 - 0.5 + self.offset.1,
        )
    }
}

impl Pair {
    /// A point of the second image's file in the scaled image.
    pub fn scale_b(&self, p: crate::geom::Point) -> crate::geom::Point {
        self.placement.map_or(p, |m| m.apply(p))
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

/// The engine's source for a decoded image: not scanned for alpha when its file had no alpha
/// channel.
pub(crate) fn source(img: &Loaded) -> crate::raster::Source<'_> {
    if img.has_alpha {
        crate::raster::Source::new(&img.image)
    } else {
        crate::raster::Source::known_opaque(&img.image)
    }
}

/// Loads an image, refusing more than `max_pixels`.
pub(crate) fn load_image(path: &Path, max_pixels: u64) -> Result<Loaded, Error> {
    Ok(crate::io::image::load_limited(path, max_pixels)?)
}

/// Loads A and B; B of another size is refused ([`Resize::No`]) or scaled onto A's frame as
/// `resize` says; a stretch that changes the aspect ratio is warned about.
pub fn load_pair(
    a: &Path,
    b: &Path,
    resize: Resize,
    max_pixels: u64,
    report: &dyn super::Report,
) -> Result<Pair, Error> {
    let la = load_image(a, max_pixels)?;
    let (lb, placement) = load_onto(&la, a, b, resize, max_pixels, report)?;
    Ok(Pair {
        scaled_from: placement.map(|_| lb.scaled_from),
        a: la,
        b: lb.image,
        placement,
    })
}

/// An image loaded onto the frame of another: the image, and its own size.
pub(crate) struct Onto {
    /// At the frame's size.
    pub image: Loaded,
    /// Its size in its file.
    pub scaled_from: (u32, u32),
}

/// Loads `b` onto the frame of `la` (loaded from `a`, named in messages) as [`load_pair`]
/// does, with where its pixels went when it was scaled.
pub(crate) fn load_onto(
    la: &Loaded,
    a: &Path,
    b: &Path,
    resize: Resize,
    max_pixels: u64,
    report: &dyn super::Report,
) -> Result<(Onto, Option<Placement>), Error> {
    let mut lb = load_image(b, max_pixels)?;
    let (sa, sb) = (la.image.dimensions(), lb.image.dimensions());
    if sa == sb {
        return Ok((
            Onto {
                image: lb,
                scaled_from: sb,
            },
            None,
        ));
    }
    if resize == Resize::No {
        return Err(Invalid::ImageSizes {
            a: crate::io::display_name(a),
            a_size: sa,
            b: crate::io::display_name(b),
            b_size: sb,
        }
        .into());
    }
    let (wa, ha, wb, hb) = (sa.0 as f64, sa.1 as f64, sb.0 as f64, sb.1 as f64);
    let placement = match resize {
        Resize::Stretch | Resize::No => {
            let (ra, rb) = (wa / ha, wb / hb);
            if (ra / rb - 1.0).abs() > 0.005 {
                report.warn(&crate::error::Warning::Note(format!(
                    "{} ({}x{}) is stretched to {}'s {}x{}: its aspect ratio changes from {:.3} to {:.3} (--resize fit or fill keep it)",
                    crate::io::display_name(b),
                    sb.0,
                    sb.1,
                    crate::io::display_name(a),
                    sa.0,
                    sa.1,
                    rb,
                    ra
                )));
            }
            lb.image = resize_premultiplied(&lb.image, sa.0, sa.1);
            Placement {
                scale: (wa / wb, ha / hb),
                offset: (0.0, 0.0),
            }
        }
        Resize::Fit | Resize::Fill => {
            let s = if resize == Resize::Fit {
                (wa / wb).min(ha / hb)
            } else {
                (wa / wb).max(ha / hb)
            };
            // The scaled size, whole pixels, at least A's in the filled direction.
            let side = |v: f64, frame: f64| {
                let n = (v * s).round().max(1.0);
                if resize == Resize::Fill {
                    n.max(frame)
                } else {
                    n.min(frame)
                }
            };
            let (nw, nh) = (side(wb, wa), side(hb, ha));
            let scaled = resize_premultiplied(&lb.image, nw as u32, nh as u32);
            // Where the scaled image's top-left pixel lands (negative: cut off).
            let (ox, oy) = (((wa - nw) / 2.0).floor(), ((ha - nh) / 2.0).floor());
            let mut canvas = RgbaImage::new(sa.0, sa.1);
            image::imageops::replace(&mut canvas, &scaled, ox as i64, oy as i64);
            lb.image = canvas;
            if resize == Resize::Fit && (nw < wa || nh < ha) {
                lb.has_alpha = true;
            }
            Placement {
                scale: (nw / wb, nh / hb),
                offset: (ox, oy),
            }
        }
    };
    Ok((
        Onto {
            image: lb,
            scaled_from: sb,
        },
        Some(placement),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// B 20x10: blue with one red pixel at (5, 3); A 40x40. Each mode's placement takes the red
    /// pixel's centre to where the scaled image is reddest, and fit keeps transparent margins.
    #[test]
    fn fit_fill_and_stretch_place_b_and_its_points_alike() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.png"), d.path().join("b.png"));
        RgbaImage::from_pixel(40, 40, image::Rgba([0, 0, 0, 255]))
            .save(&a)
            .unwrap();
        let mut ib = RgbaImage::from_pixel(20, 10, image::Rgba([0, 0, 255, 255]));
        ib.put_pixel(5, 3, image::Rgba([255, 0, 0, 255]));
        ib.save(&b).unwrap();
        for (mode, margins) in [
            (Resize::Stretch, false),
            (Resize::Fit, true),
            (Resize::Fill, false),
        ] {
            let report = super::super::Collect::default();
            let pair = load_pair(&a, &b, mode, 1 << 20, &report).unwrap();
            assert_eq!(pair.b.image.dimensions(), (40, 40));
            let red = pair
                .b
                .image
                .enumerate_pixels()
                .max_by_key(|(_, _, p)| p[0] as i32 - p[2] as i32)
                .map(|(x, y, _)| crate::geom::Point::new(x as f64, y as f64))
                .unwrap();
            let mapped = pair.scale_b(crate::geom::Point::new(5.0, 3.0));
            assert!(
                mapped.distance(red) <= 1.5,
                "{mode:?}: {mapped:?} vs {red:?}"
            );
            let corner = pair.b.image.get_pixel(0, 0)[3];
            assert_eq!(corner == 0, margins, "{mode:?}: corner alpha {corner}");
            let warned = report.0.lock().unwrap().len();
            assert_eq!(warned, usize::from(mode == Resize::Stretch), "{mode:?}");
        }
    }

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
