//! Reading an operation's inputs: images (one or a pair of one size), and the correspondence
//! between them (point, grid or line files), checked and told in the files' terms.

use crate::image::Loaded;
use crate::ReadRecord;
use std::path::{Path, PathBuf};
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::fmt::display_name;
use warpmorph_core::geom::Point;
use warpmorph_core::mesh::Correspondence;
use warpmorph_core::method::{morph_map, Inputs, Method, MethodOptions, Names, Pairs};
pub use warpmorph_core::placement::{Placement, Resize};
use warpmorph_core::raster::EdgeMode;
use warpmorph_core::raster::Source;
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::records::points::PointFile;
use warpmorph_core::Report;
use warpmorph_core::{Morph, MorphSettings};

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
    pub fn inputs(&self) -> Inputs {
        match self {
            Correspond::Points { .. } => Inputs::Points,
            Correspond::Grids { .. } => Inputs::Grids,
            Correspond::Lines { .. } => Inputs::Lines,
            Correspond::Flow => Inputs::Flow,
        }
    }

    /// Reads the files, the second side's positions moved by `scale_b` (where B was placed on
    /// A's frame).
    pub fn read(&self, scale_b: impl Fn(Point) -> Point) -> Result<Pairs, Error> {
        Ok(match self {
            Correspond::Points { a, b } => {
                let mut c = Correspondence::new(PointFile::read(a)?, PointFile::read(b)?)?;
                for p in &mut c.b {
                    *p = scale_b(*p);
                }
                Pairs::Points(c)
            }
            Correspond::Grids { a, b } => {
                let ga = GridFile::read(a)?;
                let mut gb = GridFile::read(b)?;
                ga.check_same_size(&gb)?;
                gb.grid = gb.grid.map_points(scale_b)?;
                Pairs::Grids(ga, gb)
            }
            Correspond::Lines { a, b } => {
                let (la, mut lb) = crate::records::read_line_pair(a, b)?;
                for s in &mut lb.segments {
                    s.p = scale_b(s.p);
                    s.q = scale_b(s.q);
                }
                Pairs::Lines(la, lb)
            }
            Correspond::Flow => Pairs::Flow,
        })
    }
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

impl Pair {
    /// A point of the second image's file in the scaled image.
    pub fn scale_b(&self, p: Point) -> Point {
        self.placement.map_or(p, |m| m.apply(p))
    }
}

/// The engine's source for a decoded image: not scanned for alpha when its file had no alpha
/// channel.
pub fn source(img: &Loaded) -> Source<'_> {
    if img.has_alpha {
        Source::new(&img.image)
    } else {
        Source::known_opaque(&img.image)
    }
}

/// Loads an image, refusing more than `max_pixels`.
pub fn load_image(path: &Path, max_pixels: u64) -> Result<Loaded, Error> {
    Ok(crate::image::load_limited(path, max_pixels)?)
}

/// Loads A and B; B of another size is refused ([`Resize::No`]) or scaled onto A's frame as
/// `resize` says; a stretch that changes the aspect ratio is warned about.
pub fn load_pair(
    a: &Path,
    b: &Path,
    resize: Resize,
    max_pixels: u64,
    report: &dyn Report,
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
pub struct Onto {
    /// At the frame's size.
    pub image: Loaded,
    /// Its size in its file.
    pub scaled_from: (u32, u32),
}

/// Loads `b` onto the frame of `la` (loaded from `a`, named in messages) as [`load_pair`]
/// does, with where its pixels went when it was scaled.
pub fn load_onto(
    la: &Loaded,
    a: &Path,
    b: &Path,
    resize: Resize,
    max_pixels: u64,
    report: &dyn Report,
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
            a: display_name(a),
            a_size: sa,
            b: display_name(b),
            b_size: sb,
        }
        .into());
    }
    if resize == Resize::Stretch {
        let (ra, rb) = (sa.0 as f64 / sa.1 as f64, sb.0 as f64 / sb.1 as f64);
        if (ra / rb - 1.0).abs() > 0.005 {
            report.warn(&Warning::Note(format!(
                "{} ({}x{}) is stretched to {}'s {}x{}: its aspect ratio changes from {:.3} to {:.3} (--resize fit or fill keep it)",
                display_name(b),
                sb.0,
                sb.1,
                display_name(a),
                sa.0,
                sa.1,
                rb,
                ra
            )));
        }
    }
    let (image, placement, margins) = warpmorph_core::placement::place(&lb.image, sa, resize);
    lb.image = image;
    lb.has_alpha |= margins;
    Ok((
        Onto {
            image: lb,
            scaled_from: sb,
        },
        Some(placement),
    ))
}

/// A morph of two image files by a correspondence read from files: everything a morph is made
/// from, before anything is read.
#[derive(Clone, Debug)]
pub struct MorphFiles {
    /// Image A (t = 0).
    pub a: PathBuf,
    /// Image B (t = 1).
    pub b: PathBuf,
    /// The same features in both (points, grids, lines, or none for optical flow).
    pub correspond: Correspond,
    /// The method (default: triangles for points, mesh for grids, lines for lines).
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to point correspondences.
    pub border: bool,
    /// What is done with a B of another size.
    pub resize: Resize,
    /// Eases, sampling, blend space.
    pub settings: MorphSettings,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

impl MorphFiles {
    /// Reads the inputs and makes the morph, with whether its frames need alpha.
    pub fn load(&self, report: &dyn Report) -> Result<(Morph, bool), Error> {
        let method = Method::resolve(self.method, self.correspond.inputs())?;
        method.scattered(&self.options)?;
        let pair = load_pair(&self.a, &self.b, self.resize, self.max_pixels, report)?;
        let in_alpha = pair.a.has_alpha || pair.b.has_alpha;
        let transparent_edge = self.settings.sampling.edge == EdgeMode::Transparent;
        let pairs = self.correspond.read(|p| pair.scale_b(p))?;
        let (a, b) = (self.a.display().to_string(), self.b.display().to_string());
        let (map, covers) = morph_map(
            pairs,
            method,
            &self.options,
            self.border,
            (&pair.a.image, &pair.b.image),
            Names { a: &a, b: &b },
            report,
        )?;
        let alpha = in_alpha || !covers || transparent_edge;
        let morph = Morph::new(pair.a.image, pair.b.image, map, self.settings)?;
        Ok((morph, alpha))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::RgbaImage;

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
            let report = warpmorph_core::report::Collect::default();
            let pair = load_pair(&a, &b, mode, 1 << 20, &report).unwrap();
            assert_eq!(pair.b.image.dimensions(), (40, 40));
            let red = pair
                .b
                .image
                .enumerate_pixels()
                .max_by_key(|(_, _, p)| p[0] as i32 - p[2] as i32)
                .map(|(x, y, _)| Point::new(x as f64, y as f64))
                .unwrap();
            let mapped = pair.scale_b(Point::new(5.0, 3.0));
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
}
