//! What moves the pixels of a morph: a [`MorphGeometry`] says, for each in-between frame, where
//! every frame pixel reads in A and in B. Triangle meshes, spline grids, thin-plate splines,
//! moving least squares, feature lines and optical flow each implement it beside their own type;
//! [`MapPair`] makes one of any two families of [`Map`]s, so a caller's own map morphs too.

use crate::map::{Map, MapError, Timed};
use crate::raster::{Drawing, PairPlan};

/// Which sides of a frame are drawn: A while it is mixed in at all (dissolve below 1), B while
/// it is (dissolve above 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Need {
    /// Side A.
    pub a: bool,
    /// Side B.
    pub b: bool,
}

/// The geometry of a morph of A (t = 0) into B (t = 1).
///
/// At warp time t, side A is carried from its own frame onto the in-between frame, and side B
/// from its own; [`MorphGeometry::plan`] gives the raster engine both as one [`PairPlan`]. A
/// geometry whose sides share a destination mesh (triangles, grids, lines) says so, and both
/// layers are then sampled and mixed in one pass.
///
/// ```
/// use warpmorph_core::morph::{MorphGeometry, Need};
/// use warpmorph_core::mesh::Mesh;
/// use warpmorph_core::geom::Point;
/// let pa = vec![Point::new(0.0, 0.0), Point::new(9.0, 0.0), Point::new(0.0, 9.0)];
/// let pb = vec![Point::new(1.0, 0.0), Point::new(9.0, 1.0), Point::new(0.0, 8.0)];
/// let mesh = Mesh::for_morph(pa, pb).unwrap();
/// let plan = mesh.plan(0.5, (10, 10), Need { a: true, b: true }).unwrap();
/// assert!(plan.is_shared());
/// ```
pub trait MorphGeometry: Send + Sync {
    /// A short name of the kind of geometry, for messages ("triangles", "flow").
    fn kind(&self) -> &'static str;

    /// Where each pixel of the frame at warp time `t` (0: A's own geometry, 1: B's) reads in A
    /// and in B, for a frame of `size` pixels; a side `need` leaves out may be left out.
    fn plan(&self, t: f64, size: (u32, u32), need: Need) -> Result<PairPlan<'_>, MapError>;

    /// Whether the frame at t = 0 is exactly A (`.0`) and the frame at t = 1 exactly B (`.1`),
    /// so the morph copies the input there instead of drawing it (byte for byte). True unless
    /// the geometry leaves part of the frame uncovered.
    fn ends_are_inputs(&self, size: (u32, u32)) -> (bool, bool) {
        let _ = size;
        (true, true)
    }
}

impl<G: MorphGeometry + ?Sized> MorphGeometry for Box<G> {
    fn kind(&self) -> &'static str {
        (**self).kind()
    }
    fn plan(&self, t: f64, size: (u32, u32), need: Need) -> Result<PairPlan<'_>, MapError> {
        (**self).plan(t, size, need)
    }
    fn ends_are_inputs(&self, size: (u32, u32)) -> (bool, bool) {
        (**self).ends_are_inputs(size)
    }
}

/// A morph geometry from two families of forward maps: `forward.at(t)` carries A onto the frame
/// at time t (the identity at t = 0, A onto B's geometry at t = 1), and `backward.at(s)` carries
/// B, at s = 1 - t. Each side is drawn through its map's dense field when it has one, else its
/// plan ([`Map::plan`]) within `tolerance` pixels.
///
/// ```
/// use warpmorph_core::geom::{Affine, Point, Vec2};
/// use warpmorph_core::map::{Map, Timed};
/// use warpmorph_core::morph::{MapPair, Morph, MorphSettings};
/// /// A shift by `k`·(4, 0): a map of the caller's own.
/// struct Shift(f64);
/// impl Map for Shift {
///     fn apply(&self, p: Point) -> Option<Point> { Some(Point::new(p.x + 4.0 * self.0, p.y)) }
///     fn kind(&self) -> &'static str { "shift" }
/// }
/// struct Shifts(f64);
/// impl Timed for Shifts {
///     type Output = Shift;
///     fn at(&self, t: f64) -> Shift { Shift(self.0 * t) }
/// }
/// let a = image::RgbaImage::from_pixel(16, 8, image::Rgba([255, 0, 0, 255]));
/// let b = image::RgbaImage::from_pixel(16, 8, image::Rgba([0, 0, 255, 255]));
/// let pair = MapPair::new(Shifts(1.0), Shifts(-1.0));
/// let morph = Morph::new(a.clone(), b, pair, MorphSettings::default()).unwrap();
/// assert!(morph.at(0.0).unwrap() == a);
/// let mid = morph.at(0.5).unwrap();
/// assert_eq!(mid.get_pixel(8, 4).0, [128, 0, 128, 255]);
/// ```
pub struct MapPair<F, B> {
    forward: F,
    backward: B,
    tolerance: f64,
}

impl<F, B> MapPair<F, B> {
    /// The geometry of `forward` (A's side) and `backward` (B's side), drawn within 0.25 px.
    pub fn new(forward: F, backward: B) -> MapPair<F, B> {
        MapPair {
            forward,
            backward,
            tolerance: 0.25,
        }
    }

    /// The same, drawn within `tolerance` pixels of the exact maps where they are smooth (a
    /// positive number; others are taken as 0.25).
    pub fn with_tolerance(mut self, tolerance: f64) -> MapPair<F, B> {
        self.tolerance = if tolerance.is_finite() && tolerance > 0.0 {
            tolerance
        } else {
            0.25
        };
        self
    }
}

impl<F, B, MF, MB> MorphGeometry for MapPair<F, B>
where
    F: Timed<Output = MF> + Send + Sync,
    B: Timed<Output = MB> + Send + Sync,
    MF: Map + 'static,
    MB: Map + 'static,
{
    fn kind(&self) -> &'static str {
        "maps"
    }

    fn plan(&self, t: f64, size: (u32, u32), need: Need) -> Result<PairPlan<'_>, MapError> {
        let _ = size;
        let a = need
            .a
            .then(|| Drawing::Map(Box::new(self.forward.at(t)), self.tolerance));
        let b = need
            .b
            .then(|| Drawing::Map(Box::new(self.backward.at(1.0 - t)), self.tolerance));
        Ok(PairPlan::Apart { a, b, seen: None })
    }
}
