//! Image morphing: both images warped to in-between geometry and cross-dissolved.
//!
//! At time t the geometry is a warp-ease b(t) of the way from A's to B's (for points,
//! P(t) = (1 - b(t))·Pa + b(t)·Pb), and the frame is (1 - d(t))·A' + d(t)·B' with the dissolve
//! ease d, where A' and B' are A and B carried onto the geometry at b(t). What carries them is
//! a [`MorphGeometry`]: triangles of points (one triangulation, of the mean points, shared by
//! every frame), spline grids, thin-plate splines, moving least squares, feature lines, optical
//! flow, or any pair of the caller's own maps ([`MapPair`]). Every frame takes one path
//! through the raster engine ([`crate::raster::draw_pair`]).

mod geometry;

pub use geometry::{MapPair, MorphGeometry, Need};

use crate::ease::Ease;
use crate::geom::Point;
use crate::map::MapError;
use crate::mesh::{border_points, Mesh, SetError};
use crate::raster::{draw_pair, BlendSpace, Sampling, Source};
use image::RgbaImage;

/// A morph through several key images at increasing times (first 0, last 1): segment i morphs
/// key i into key i + 1 with its own settings (eases). At a key's time the frame is that key,
/// byte for byte, when its segments end on the inputs as a two-image morph does.
///
/// ```
/// use warpmorph_core::{KeyMorph, Morph, MorphSettings, Point};
/// let key = |v: u8| image::RgbaImage::from_pixel(8, 8, image::Rgba([v, v, v, 255]));
/// let p = [Point::new(2.0, 2.0), Point::new(5.0, 2.0), Point::new(3.0, 5.0)];
/// let s = MorphSettings::default();
/// let segments = vec![
///     Morph::from_points(key(0), key(90), &p, &p, s).unwrap(),
///     Morph::from_points(key(90), key(180), &p, &p, s).unwrap(),
/// ];
/// let keys = KeyMorph::new(segments, vec![0.0, 0.5, 1.0]).unwrap();
/// assert_eq!(keys.at(0.75).unwrap().get_pixel(4, 4).0, [135, 135, 135, 255]);
/// ```
pub struct KeyMorph {
    segments: Vec<Morph>,
    times: Vec<f64>,
}

impl KeyMorph {
    /// The morph of `segments` (segment i from key i to key i + 1) with key `times`: one time
    /// per key, increasing from 0 to 1, and frames of one size.
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::morph::{KeyMorph, Morph, MorphSettings};
    /// let key = |v: u8| image::RgbaImage::from_pixel(8, 8, image::Rgba([v, v, v, 255]));
    /// let p = [Point::new(2.0, 2.0), Point::new(5.0, 2.0), Point::new(3.0, 5.0)];
    /// let s = MorphSettings::default();
    /// let first = Morph::from_points(key(0), key(100), &p, &p, s).unwrap();
    /// let second = Morph::from_points(key(100), key(200), &p, &p, s).unwrap();
    /// let keys = KeyMorph::new(vec![first, second], vec![0.0, 0.25, 1.0]).unwrap();
    /// assert_eq!(keys.at(0.25).unwrap(), key(100));
    /// assert!(KeyMorph::new(Vec::new(), vec![0.0]).is_err());
    /// ```
    pub fn new(segments: Vec<Morph>, times: Vec<f64>) -> Result<KeyMorph, MorphError> {
        let increasing = times.windows(2).all(|w| w[0] < w[1]);
        if times.len() != segments.len() + 1
            || times.len() < 2
            || times[0] != 0.0
            || times[times.len() - 1] != 1.0
            || !increasing
        {
            return Err(MorphError::Keys {
                keys: times.len(),
                segments: segments.len(),
            });
        }
        let size = segments[0].size();
        if let Some(s) = segments.iter().find(|s| s.size() != size) {
            return Err(MorphError::SizeMismatch {
                a: size,
                b: s.size(),
            });
        }
        Ok(KeyMorph { segments, times })
    }

    /// The frame at time `t` in [0, 1].
    pub fn at(&self, t: f64) -> Result<RgbaImage, MapError> {
        let (i, u) = crate::keys::locate(&self.times, t);
        self.segments[i].at(u)
    }

    /// Width and height of the frames.
    pub fn size(&self) -> (u32, u32) {
        self.segments[0].size()
    }
}

/// How a morph is rendered.
///
/// ```
/// use warpmorph_core::{BlendSpace, Ease, MorphSettings};
/// let s = MorphSettings { warp_ease: Ease::Smooth, blend: BlendSpace::Linear, ..Default::default() };
/// assert_eq!(s.dissolve_ease, Ease::Linear);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorphSettings {
    /// b(t): how the points move.
    pub warp_ease: Ease,
    /// d(t): how the colours mix.
    pub dissolve_ease: Ease,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// Where colours are mixed.
    pub blend: BlendSpace,
}

impl Default for MorphSettings {
    fn default() -> Self {
        MorphSettings {
            warp_ease: Ease::Linear,
            dissolve_ease: Ease::Linear,
            sampling: Sampling::default(),
            blend: BlendSpace::Srgb,
        }
    }
}

/// Why a morph cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MorphError {
    /// The images differ in size.
    #[error("the images differ in size: {}x{} and {}x{}", .a.0, .a.1, .b.0, .b.1)]
    SizeMismatch {
        /// Width and height of A.
        a: (u32, u32),
        /// Of B.
        b: (u32, u32),
    },
    /// An image without pixels.
    #[error("an image of {}x{} pixels has nothing to morph", .0.0, .0.1)]
    Empty((u32, u32)),
    /// The points cannot be triangulated.
    #[error(transparent)]
    Mesh(#[from] SetError),
    /// Key times that do not fit the segments.
    #[error("{keys} key times for {segments} segments: give one more time than segments, increasing from 0 to 1")]
    Keys {
        /// Key times given.
        keys: usize,
        /// Segments given.
        segments: usize,
    },
}

/// A morph of image A (at t = 0) into image B (at t = 1).
///
/// ```
/// use warpmorph_core::{Morph, MorphSettings, Point};
/// let a = image::RgbaImage::from_pixel(32, 32, image::Rgba([255, 0, 0, 255]));
/// let b = image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 255, 255]));
/// let p = [Point::new(10.0, 10.0), Point::new(20.0, 10.0), Point::new(15.0, 20.0)];
/// let q = [Point::new(12.0, 9.0), Point::new(22.0, 12.0), Point::new(14.0, 22.0)];
/// let m = Morph::from_points(a.clone(), b, &p, &q, MorphSettings::default()).unwrap();
/// assert_eq!(m.at(0.0).unwrap(), a);
/// assert_eq!(m.at(0.5).unwrap().get_pixel(16, 16).0, [128, 0, 128, 255]);
/// ```
pub struct Morph {
    a: Source<'static>,
    b: Source<'static>,
    geometry: Box<dyn MorphGeometry>,
    settings: MorphSettings,
}

impl Morph {
    /// A morph of `a` into `b` (of one size, not empty) moved by `geometry`.
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::mesh::Mesh;
    /// use warpmorph_core::morph::{Morph, MorphSettings};
    /// let a = image::RgbaImage::from_pixel(10, 10, image::Rgba([0, 0, 0, 255]));
    /// let b = image::RgbaImage::from_pixel(10, 10, image::Rgba([250, 250, 250, 255]));
    /// let corners = vec![
    ///     Point::new(0.0, 0.0), Point::new(9.0, 0.0), Point::new(9.0, 9.0), Point::new(0.0, 9.0),
    /// ];
    /// let mesh = Mesh::for_morph(corners.clone(), corners).unwrap();
    /// let m = Morph::new(a.clone(), b.clone(), mesh.clone(), MorphSettings::default()).unwrap();
    /// assert_eq!(m.at(0.5).unwrap().get_pixel(4, 4).0, [125, 125, 125, 255]);
    /// let small = image::RgbaImage::new(4, 4);
    /// assert!(Morph::new(a, small, mesh, MorphSettings::default()).is_err());
    /// ```
    pub fn new(
        a: RgbaImage,
        b: RgbaImage,
        geometry: impl MorphGeometry + 'static,
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        if a.dimensions() != b.dimensions() {
            return Err(MorphError::SizeMismatch {
                a: a.dimensions(),
                b: b.dimensions(),
            });
        }
        if a.width() == 0 || a.height() == 0 {
            return Err(MorphError::Empty(a.dimensions()));
        }
        Ok(Morph {
            a: Source::owned(a),
            b: Source::owned(b),
            geometry: Box::new(geometry),
            settings,
        })
    }

    /// The classic morph: corresponding feature points in A and B (same count, same order),
    /// the 8 border points of the frame added to both, one Delaunay triangulation of their mean.
    pub fn from_points(
        a: RgbaImage,
        b: RgbaImage,
        points_a: &[Point],
        points_b: &[Point],
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        let (w, h) = a.dimensions();
        let (mut pa, mut pb) = (points_a.to_vec(), points_b.to_vec());
        for p in border_points(w, h) {
            if !pa.contains(&p) && !pb.contains(&p) {
                pa.push(p);
                pb.push(p);
            }
        }
        let mesh = Mesh::for_morph(pa, pb)?;
        Morph::new(a, b, mesh, settings)
    }

    /// What moves the pixels.
    pub fn geometry(&self) -> &dyn MorphGeometry {
        self.geometry.as_ref()
    }

    /// Width and height of the frames.
    pub fn size(&self) -> (u32, u32) {
        self.a.image().dimensions()
    }

    /// Image B as the morph holds it (of A's size): the frame at t = 1, byte for byte.
    pub fn target(&self) -> &RgbaImage {
        self.b.image()
    }

    /// Whether either input has a pixel that is not opaque.
    pub fn has_alpha(&self) -> bool {
        !self.a.is_opaque() || !self.b.is_opaque()
    }

    /// The frame at time `t` in [0, 1] drawn into `out` (of the frames' size; pixels the
    /// geometry does not cover are left as they are). t = 0 gives A and t = 1 gives B, byte for
    /// byte, where the geometry covers the frame.
    pub fn frame_into(&self, t: f64, out: &mut RgbaImage) -> Result<(), MapError> {
        let s = &self.settings;
        let bt = s.warp_ease.apply(t);
        let d = s.dissolve_ease.apply(t) as f32;
        let size = out.dimensions();
        let (a_exact, b_exact) = self.geometry.ends_are_inputs(size);
        if bt == 0.0 && d == 0.0 && a_exact {
            out.copy_from_slice(self.a.image());
            return Ok(());
        }
        if bt == 1.0 && d == 1.0 && b_exact {
            out.copy_from_slice(self.b.image());
            return Ok(());
        }
        let need = Need {
            a: d < 1.0,
            b: d > 0.0,
        };
        let plan = self.geometry.plan(bt, size, need)?;
        draw_pair(&self.a, &self.b, plan, (d, s.blend), s.sampling, out)
    }

    /// The frame at time `t` in [0, 1]; pixels the geometry does not cover are transparent.
    pub fn at(&self, t: f64) -> Result<RgbaImage, MapError> {
        let (w, h) = self.size();
        let mut out = RgbaImage::new(w, h);
        self.frame_into(t, &mut out)?;
        Ok(out)
    }
}
