//! Reading an operation's inputs: images (one or a pair of one size), and the correspondence
//! between them (point files or control grids), checked and told in the files' terms.

use crate::error::{Error, Invalid};
pub use crate::io::image::Loaded;
use crate::io::points::rescale_point;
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
}

impl Correspond {
    /// Whether the correspondence is a pair of grids.
    pub fn is_grids(&self) -> bool {
        matches!(self, Correspond::Grids { .. })
    }
}

/// What is done with a second image of another size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Resize {
    /// Refuse it.
    #[default]
    No,
    /// Scale it (and its points) to the first image's size.
    Stretch,
}

/// Two images of one size; the second may have been scaled from `scaled_from`.
pub struct Pair {
    /// The first image.
    pub a: Loaded,
    /// The second, at the first's size.
    pub b: Loaded,
    /// The second image's own size, when it was scaled.
    pub scaled_from: Option<(u32, u32)>,
}

impl Pair {
    /// A point of the second image's file in the scaled image.
    pub fn scale_b(&self, p: crate::geom::Point) -> crate::geom::Point {
        match self.scaled_from {
            Some(from) => rescale_point(p, from, self.a.image.dimensions()),
            None => p,
        }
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

/// Loads A and B; B of another size is refused, or with [`Resize::Stretch`] scaled to A's size.
pub fn load_pair(a: &Path, b: &Path, resize: Resize, max_pixels: u64) -> Result<Pair, Error> {
    let la = load_image(a, max_pixels)?;
    let mut lb = load_image(b, max_pixels)?;
    let (sa, sb) = (la.image.dimensions(), lb.image.dimensions());
    if sa == sb {
        return Ok(Pair {
            a: la,
            b: lb,
            scaled_from: None,
        });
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
    lb.image = resize_premultiplied(&lb.image, sa.0, sa.1);
    Ok(Pair {
        a: la,
        b: lb,
        scaled_from: Some(sb),
    })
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
