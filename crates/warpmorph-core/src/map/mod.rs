//! Maps: functions that move points. Every warp and deformer of warpmorph is a [`Map`] — the
//! forward map from source to destination (content at `p` ends at `map.apply(p)`), for images
//! and SVG drawings alike — and everything that animates is [`Timed`]: `at(t)` gives it a
//! fraction t of the way from rest (t = 0) to the whole (t = 1).
//!
//! Maps know no pixels and no files. An image is drawn through a map from its [`Plan`]: a
//! triangle mesh over the destination whose vertices know where they read in the source, which
//! the raster engine rasterises with a per-triangle affine inverse. The plan is exact for affine
//! and mesh maps, a sampled inverse for the fitted maps (TPS and MLS are fitted the other way,
//! destination to source), and by default a fine mesh laid over the source whose vertices the
//! forward map moves (lattice, FFD, polyline, pull, compositions), refined until it stays within
//! a tolerance of the exact map (measured by [`interpolation_error`]).

mod image_mesh;
mod measure;

#[cfg(not(feature = "internals"))]
pub(crate) use image_mesh::ImageMesh;
pub use image_mesh::{forward_plan, MAX_PLAN_VERTICES};
#[cfg(feature = "internals")]
pub use image_mesh::{image_mesh_for, ImageMesh};
pub use measure::{interpolation_error, lattice_interpolation_error, pixel_errors};

use crate::fmt::Num;
use crate::geom::Point;

/// Why a map cannot move a point, or cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// A point outside the map's domain.
    #[error("point ({}, {}) lies outside {domain}", Num(*x), Num(*y))]
    Outside {
        /// What the point is outside of ("every cell of the rest lattice").
        domain: &'static str,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A map of a chain failed.
    #[error("deformer {index} ({kind}): {source}")]
    InChain {
        /// 1-based place in the chain.
        index: usize,
        /// Which kind of map.
        kind: &'static str,
        /// What went wrong.
        source: Box<MapError>,
    },
    /// A pull with no vertex to pull.
    #[error("there is no vertex to pull")]
    NothingToPull,
    /// Deformed outlines would need too many vertices.
    #[error("the deformed outlines would need more than {limit} vertices (outlines reaching far beyond the canvas, or a tolerance too fine)")]
    TooManyOutlineVertices {
        /// The budget.
        limit: usize,
    },
    /// A plan whose parts do not fit together.
    #[error("a plan of {0}")]
    BadPlan(String),
    /// Two sources of different sizes drawn as one.
    #[error("sources of {}x{} and {}x{} pixels cannot be drawn as one", .a.0, .a.1, .b.0, .b.1)]
    SourceSizes {
        /// The first's size.
        a: (usize, usize),
        /// The second's.
        b: (usize, usize),
    },
    /// The mesh that would draw the map is too large.
    #[error("drawing this map needs a mesh of more than {limit} vertices (a finer tolerance or a far-reaching map); give a coarser mesh step")]
    TooManyVertices {
        /// The budget.
        limit: usize,
    },
}

/// A map of the plane: the forward map from source to destination.
///
/// ```
/// use warpmorph_core::{Map, Point};
/// /// Every point moved 3 px right: a map of one's own.
/// struct Right;
/// impl Map for Right {
///     fn apply(&self, p: Point) -> Option<Point> { Some(Point::new(p.x + 3.0, p.y)) }
///     fn kind(&self) -> &'static str { "right" }
/// }
/// assert_eq!(Right.apply(Point::new(1.0, 2.0)), Some(Point::new(4.0, 2.0)));
/// let img = image::RgbaImage::from_fn(16, 8, |x, _| image::Rgba([x as u8 * 10, 0, 0, 255]));
/// let out = warpmorph_core::warp_image(&img, &Right, &Default::default()).unwrap();
/// assert_eq!(out.get_pixel(8, 4), img.get_pixel(5, 4));
/// ```
pub trait Map: Send + Sync {
    /// Where the content at `p` goes, or `None` where the map is undefined (outside a lattice's
    /// cells or a triangle mesh).
    fn apply(&self, p: Point) -> Option<Point>;

    /// A short name of the kind of map, for messages ("lattice", "tps").
    fn kind(&self) -> &'static str;

    /// What a point the map refuses lies outside of, for messages.
    fn domain(&self) -> &'static str {
        "the map's domain"
    }

    /// Moves every point in place (the batch form: one dynamic call for all of them).
    fn apply_all(&self, pts: &mut [Point]) -> Result<(), MapError> {
        for p in pts.iter_mut() {
            *p = self.apply(*p).ok_or_else(|| MapError::Outside {
                domain: self.domain(),
                x: p.x,
                y: p.y,
            })?;
        }
        Ok(())
    }

    /// Moves the vertices of a graph (`neighbours[v]` lists v's neighbours). Pulls walk the
    /// graph's edges; every other map moves each vertex on its own ([`Map::apply_all`]).
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        let _ = neighbours;
        self.apply_all(pts)
    }

    /// Whether [`Map::apply_vertices`] depends on the graph (a pull does), so the map cannot be
    /// evaluated between vertices.
    fn follows_graph(&self) -> bool {
        false
    }

    /// Whether the map moves nothing (then every point is returned exactly).
    fn is_identity(&self) -> bool {
        false
    }

    /// The mesh that draws an image through this map (see the module documentation).
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        forward_plan(self, request)
    }

    /// The map as a dense field over the request's target, when it is one (a thin-plate
    /// spline, moving least squares): the engine then reads every pixel's own source position
    /// from it instead of drawing [`Map::plan`]'s mesh. `None` (the default): draw the plan.
    fn dense(&self, request: &PlanRequest) -> Option<Box<dyn DenseMap + '_>> {
        let _ = request;
        None
    }

    /// This map followed by `next`.
    fn then<M: Map>(self, next: M) -> Then<Self, M>
    where
        Self: Sized,
    {
        Then(self, next)
    }
}

/// Things that animate: `at(t)` is the thing a fraction `t` of the way from rest (t = 0, for
/// maps the identity) to the whole (t = 1).
///
/// ```
/// use warpmorph_core::{Map, Point, Pull, Timed, Vec2};
/// let pull = Pull::new(Point::new(10.0, 10.0), Vec2::new(4.0, 0.0), 5.0, 1.0, true).unwrap();
/// // Half of the pull, and none of it.
/// assert_eq!(pull.at(0.5).apply(Point::new(10.0, 10.0)), Some(Point::new(12.0, 10.0)));
/// assert_eq!(pull.at(0.0).apply(Point::new(10.0, 10.0)), Some(Point::new(10.0, 10.0)));
/// ```
pub trait Timed {
    /// What a time gives.
    type Output;
    /// The state at time `t` in [0, 1].
    fn at(&self, t: f64) -> Self::Output;
}

/// The identity map.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Identity;

impl Map for Identity {
    fn apply(&self, p: Point) -> Option<Point> {
        Some(p)
    }
    fn kind(&self) -> &'static str {
        "identity"
    }
    fn is_identity(&self) -> bool {
        true
    }
}

/// Two maps, one after the other: `Then(a, b)` sends p to b(a(p)).
#[derive(Clone, Debug)]
pub struct Then<A, B>(pub A, pub B);

impl<A: Map, B: Map> Map for Then<A, B> {
    fn apply(&self, p: Point) -> Option<Point> {
        self.1.apply(self.0.apply(p)?)
    }
    fn kind(&self) -> &'static str {
        "composition"
    }
    fn apply_all(&self, pts: &mut [Point]) -> Result<(), MapError> {
        self.0.apply_all(pts)?;
        self.1.apply_all(pts)
    }
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        self.0.apply_vertices(pts, neighbours)?;
        self.1.apply_vertices(pts, neighbours)
    }
    fn follows_graph(&self) -> bool {
        self.0.follows_graph() || self.1.follows_graph()
    }
    fn is_identity(&self) -> bool {
        self.0.is_identity() && self.1.is_identity()
    }
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        match (self.0.is_identity(), self.1.is_identity()) {
            (true, _) => self.1.plan(request),
            (_, true) => self.0.plan(request),
            _ => forward_plan(self, request),
        }
    }
    fn dense(&self, request: &PlanRequest) -> Option<Box<dyn DenseMap + '_>> {
        match (self.0.is_identity(), self.1.is_identity()) {
            (true, _) => self.1.dense(request),
            (_, true) => self.0.dense(request),
            _ => None,
        }
    }
}

impl<A: Timed, B: Timed> Timed for Then<A, B> {
    type Output = Then<A::Output, B::Output>;
    fn at(&self, t: f64) -> Self::Output {
        Then(self.0.at(t), self.1.at(t))
    }
}

impl<M: Map + ?Sized> Map for Box<M> {
    fn apply(&self, p: Point) -> Option<Point> {
        (**self).apply(p)
    }
    fn kind(&self) -> &'static str {
        (**self).kind()
    }
    fn domain(&self) -> &'static str {
        (**self).domain()
    }
    fn apply_all(&self, pts: &mut [Point]) -> Result<(), MapError> {
        (**self).apply_all(pts)
    }
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        (**self).apply_vertices(pts, neighbours)
    }
    fn follows_graph(&self) -> bool {
        (**self).follows_graph()
    }
    fn is_identity(&self) -> bool {
        (**self).is_identity()
    }
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        (**self).plan(request)
    }
    fn dense(&self, request: &PlanRequest) -> Option<Box<dyn DenseMap + '_>> {
        (**self).dense(request)
    }
}

/// What an image drawn through a map looks like from the map's side.
///
/// ```
/// use warpmorph_core::{Map, Plan, PlanRequest, Point, Pull, Vec2};
/// let pull = Pull::new(Point::new(16.0, 16.0), Vec2::new(3.0, 0.0), 6.0, 1.0, false).unwrap();
/// let plan: Plan = pull.plan(&PlanRequest::same_size(32, 32)).unwrap();
/// assert_eq!(plan.dst().len(), plan.src().len());
/// assert!(!plan.triangles().is_empty());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanRequest {
    /// Size of the source image in pixels.
    pub source: (u32, u32),
    /// Size of the destination image in pixels.
    pub target: (u32, u32),
    /// How far, in pixels, the drawn mesh may stray from the exact map where the map is
    /// smooth.
    pub tolerance: f64,
    /// A mesh (or node) spacing in pixels chosen by the user, overriding the tolerance.
    pub step: Option<usize>,
}

impl PlanRequest {
    /// An image of `width` x `height` drawn into an image of its size, within 0.25 px.
    pub fn same_size(width: u32, height: u32) -> PlanRequest {
        PlanRequest {
            source: (width, height),
            target: (width, height),
            tolerance: 0.25,
            step: None,
        }
    }
}

/// A dense inverse map: the source position of every destination pixel (at its centre), made
/// a band of rows at a time so that no image-sized table of positions is held.
pub trait DenseMap: Sync {
    /// The source positions of the pixels of rows `y0 .. y0 + rows` of a `width`-pixel-wide
    /// target, row by row, into `xs` and `ys` (each `rows * width` long). A position that is not
    /// finite reads nothing (the pixel is left as it is).
    fn fill_rows(&self, width: usize, y0: usize, rows: usize, xs: &mut [f32], ys: &mut [f32]);
}

/// What the raster engine draws for a map: a triangle mesh over the destination (`dst`), and
/// for each vertex the position it reads in the source (`src`). Inside a triangle the source
/// position is the affine interpolation of its vertices'. The two lists are of one length and
/// every triangle's indices lie within them.
///
/// ```
/// use warpmorph_core::raster::draw;
/// use warpmorph_core::{Plan, Point, Sampling, Source};
/// // One triangle over the whole 4x4 frame, reading one pixel to the left.
/// let dst = vec![Point::new(-1.0, -1.0), Point::new(9.0, -1.0), Point::new(-1.0, 9.0)];
/// let src: Vec<Point> = dst.iter().map(|p| Point::new(p.x - 1.0, p.y)).collect();
/// let plan = Plan::new(dst, src, vec![[0, 1, 2]]).unwrap();
/// let img = image::RgbaImage::from_fn(4, 4, |x, _| image::Rgba([x as u8 * 50, 0, 0, 255]));
/// let mut out = image::RgbaImage::new(4, 4);
/// draw(&Source::new(&img), &plan, Sampling::default(), &mut out);
/// assert_eq!(out.get_pixel(2, 0), img.get_pixel(1, 0));
/// ```
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Plan {
    pub(crate) dst: Vec<Point>,
    pub(crate) src: Vec<Point>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) lattice: Option<(usize, usize)>,
}

/// Refuses mesh parts that do not fit together: `dst` and `src` positions of different counts,
/// a triangle naming a vertex beyond them.
pub(crate) fn check_mesh(dst: usize, src: usize, triangles: &[[u32; 3]]) -> Result<(), MapError> {
    if dst != src {
        return Err(MapError::BadPlan(format!(
            "{dst} destination and {src} source positions"
        )));
    }
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= dst))
    {
        return Err(MapError::BadPlan(format!(
            "triangle {t:?} names a vertex beyond the {dst}"
        )));
    }
    Ok(())
}

impl Plan {
    /// The plan of a mesh over the destination: vertices at `dst`, each reading at `src` (one
    /// length), and `triangles` over their indices (either orientation). Coordinates that are
    /// not finite are allowed (their triangles draw nothing).
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::map::Plan;
    /// let dst = vec![Point::new(0.0, 0.0), Point::new(9.0, 0.0), Point::new(0.0, 9.0)];
    /// let src: Vec<Point> = dst.iter().map(|p| Point::new(p.x + 1.0, p.y)).collect();
    /// let plan = Plan::new(dst.clone(), src, vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(plan.triangles().len(), 1);
    /// assert!(Plan::new(dst.clone(), Vec::new(), vec![[0, 1, 2]]).is_err());
    /// assert!(Plan::new(dst.clone(), dst, vec![[0, 1, 5]]).is_err());
    /// ```
    pub fn new(
        dst: Vec<Point>,
        src: Vec<Point>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Plan, MapError> {
        check_mesh(dst.len(), src.len(), &triangles)?;
        Ok(Plan {
            dst,
            src,
            triangles,
            lattice: None,
        })
    }

    /// The plan of a lattice: `cols` x `rows` nodes at `dst` (row by row), each reading at
    /// `src`, triangulated as [`crate::geom::lattice_triangles`] does; the engine draws it
    /// without a general rasteriser.
    pub fn lattice(
        cols: usize,
        rows: usize,
        dst: Vec<Point>,
        src: Vec<Point>,
    ) -> Result<Plan, MapError> {
        if cols.checked_mul(rows) != Some(dst.len()) {
            return Err(MapError::BadPlan(format!(
                "a lattice of {cols} x {rows} nodes with {} positions",
                dst.len()
            )));
        }
        let mut plan = Plan::new(dst, src, crate::geom::lattice_triangles(cols, rows))?;
        plan.lattice = Some((cols, rows));
        Ok(plan)
    }

    /// Vertex positions in the destination.
    pub fn dst(&self) -> &[Point] {
        &self.dst
    }

    /// Where each vertex reads in the source.
    pub fn src(&self) -> &[Point] {
        &self.src
    }

    /// Triangles (indices into both lists), either orientation.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// `Some((cols, rows))` when the destination vertices are a lattice of that many node
    /// columns and rows, row by row, triangulated as [`crate::geom::lattice_triangles`] does.
    pub fn lattice_shape(&self) -> Option<(usize, usize)> {
        self.lattice
    }

    /// The plan with its destination positions moved by `dst` and its source positions by `src`
    /// (the triangles kept; a lattice no longer counted as one).
    pub fn map_positions(
        &self,
        dst: impl Fn(Point) -> Point,
        src: impl Fn(Point) -> Point,
    ) -> Plan {
        Plan {
            dst: self.dst.iter().map(|&q| dst(q)).collect(),
            src: self.src.iter().map(|&q| src(q)).collect(),
            triangles: self.triangles.clone(),
            lattice: None,
        }
    }

    /// Whether every vertex reads where it lies (the plan draws the source unchanged).
    pub fn is_identity(&self) -> bool {
        self.dst == self.src
    }
}
