//! The one raster engine: draws images through maps. A map's [`Plan`] (a triangle mesh over the
//! destination, each vertex knowing where it reads in the source) is rasterised seam-free —
//! every destination pixel centre belongs to exactly one triangle — and each pixel is pulled
//! from the source through its triangle's affine map (inverse mapping), sampled with a filter
//! and an edge mode, one image or two blended.
//!
//! The engine decides the rest itself: it samples premultiplied alpha whenever a source has a
//! pixel that is not opaque or the edge mode reads transparent pixels beyond the edge, and runs
//! the fixed-point vector kernel whenever the settings allow (bilinear, clamped edges, opaque
//! sources, sRGB blend). It knows no file formats, and its bytes do not depend on the number of
//! threads.

mod dense;
mod fill;
mod kernel;
mod lattice;
mod listed;
mod mesh_driver;
mod painter;
mod pair;
mod rasterize;
mod sample;
mod srgb;

pub use pair::{draw_pair, Drawing, PairPlan};
pub use sample::{EdgeMode, Filter};

/// An sRGB-encoded value in [0, 1] to linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    srgb::to_linear(c)
}

/// Linear light in [0, 1] to the sRGB encoding.
pub fn linear_to_srgb(l: f32) -> f32 {
    srgb::from_linear(l)
}

use crate::geom::{Affine, Point};
use crate::map::{DenseMap, Map, MapError, Plan, PlanRequest};
use image::RgbaImage;
use std::borrow::Cow;
use std::sync::OnceLock;

/// How two layers are mixed.
///
/// ```
/// use warpmorph_core::{BlendSpace, MorphSettings};
/// let linear = MorphSettings { blend: BlendSpace::Linear, ..Default::default() };
/// assert_ne!(linear.blend, BlendSpace::default());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlendSpace {
    /// Mix the 8-bit sRGB values (what most tools do).
    #[default]
    Srgb,
    /// Mix in linear light.
    Linear,
}

/// Sampling settings: the reconstruction filter and what is read beyond the source's edge.
///
/// ```
/// use warpmorph_core::{EdgeMode, Filter, Sampling, WarpSettings};
/// let settings = WarpSettings {
///     sampling: Sampling { filter: Filter::Bicubic, edge: EdgeMode::Transparent },
///     ..WarpSettings::default()
/// };
/// assert_eq!(settings.tolerance, 0.25);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sampling {
    /// Reconstruction filter.
    pub filter: Filter,
    /// What is read beyond the source edge.
    pub edge: EdgeMode,
}

/// How an image is drawn through a map.
///
/// ```
/// use warpmorph_core::{warp_image, Point, Pull, Vec2, WarpSettings};
/// let img = image::RgbaImage::from_fn(16, 16, |x, y| image::Rgba([x as u8, y as u8, 0, 255]));
/// // A pull drawn on nodes 4 px apart instead of within the tolerance: it moves the nodes
/// // around its centre and nothing far from it.
/// let pull = Pull::new(Point::new(12.0, 12.0), Vec2::new(1.0, 0.0), 2.0, 1.0, true).unwrap();
/// let coarse = WarpSettings { step: Some(4), ..WarpSettings::default() };
/// let out = warp_image(&img, &pull, &coarse).unwrap();
/// assert_eq!(out.get_pixel(1, 1), img.get_pixel(1, 1));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarpSettings {
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// How far, in pixels, the drawn mesh may stray from a smooth map (default 0.25).
    pub tolerance: f64,
    /// A mesh (or node) spacing in pixels, overriding the tolerance.
    pub step: Option<usize>,
}

impl Default for WarpSettings {
    fn default() -> Self {
        WarpSettings {
            sampling: Sampling::default(),
            tolerance: 0.25,
            step: None,
        }
    }
}

/// A source image ready to be sampled: whether it is opaque is found once, and its
/// premultiplied texels are made once, when first needed.
///
/// ```
/// use warpmorph_core::map::Identity;
/// use warpmorph_core::{warp_image_into, Source, WarpSettings};
/// let img = image::RgbaImage::from_pixel(8, 8, image::Rgba([9, 9, 9, 255]));
/// let source = Source::new(&img);
/// assert!(source.is_opaque());
/// let mut out = image::RgbaImage::new(8, 8);
/// warp_image_into(&source, &Identity, &WarpSettings::default(), &mut out).unwrap();
/// assert_eq!(out, img);
/// ```
pub struct Source<'a> {
    image: Cow<'a, RgbaImage>,
    opaque: bool,
    premul: OnceLock<sample::PremulTexels>,
}

impl<'a> Source<'a> {
    /// A source borrowing `image`.
    pub fn new(image: &'a RgbaImage) -> Source<'a> {
        Source::of(Cow::Borrowed(image))
    }

    /// A source owning `image`.
    pub fn owned(image: RgbaImage) -> Source<'static> {
        Source::of(Cow::Owned(image))
    }

    /// A source borrowing `image`, which the caller knows to be opaque (decoded from a file
    /// without an alpha channel, say), so it is not scanned; debug builds check it.
    pub fn known_opaque(image: &'a RgbaImage) -> Source<'a> {
        debug_assert!(
            all_opaque(image.as_raw()),
            "the image has a pixel that is not opaque"
        );
        Source {
            image: Cow::Borrowed(image),
            opaque: true,
            premul: OnceLock::new(),
        }
    }

    fn of(image: Cow<'a, RgbaImage>) -> Source<'a> {
        let opaque = all_opaque(image.as_raw());
        Source {
            image,
            opaque,
            premul: OnceLock::new(),
        }
    }

    /// The image.
    pub fn image(&self) -> &RgbaImage {
        &self.image
    }

    /// Whether every pixel is opaque.
    pub fn is_opaque(&self) -> bool {
        self.opaque
    }

    /// Width and height.
    pub fn dims(&self) -> (usize, usize) {
        (self.image.width() as usize, self.image.height() as usize)
    }

    fn premultiplied(&self) -> &sample::PremulTexels {
        self.premul
            .get_or_init(|| sample::PremulTexels::new(&self.image))
    }
}

/// Whether every pixel of RGBA8 bytes has alpha 255: the alpha bytes of 1024 pixels ANDed
/// together as 64-bit words (two pixels a word) between checks.
fn all_opaque(raw: &[u8]) -> bool {
    const ALPHA: u64 = 0xff00_0000_ff00_0000;
    let mut blocks = raw.chunks_exact(8 * 512);
    for b in &mut blocks {
        let mut acc = ALPHA;
        for w in b.chunks_exact(8) {
            acc &= u64::from_le_bytes(w.try_into().expect("8 bytes"));
        }
        if acc & ALPHA != ALPHA {
            return false;
        }
    }
    blocks.remainder().chunks_exact(4).all(|p| p[3] == 255)
}

/// One layer of a blended draw: a source and where each plan vertex reads in it.
#[derive(Clone, Copy)]
pub(crate) struct Layer<'a> {
    /// The image read from.
    pub source: &'a Source<'a>,
    /// The source position of each vertex of the destination mesh.
    pub src: &'a [Point],
}

/// A destination mesh by parts: vertex positions, triangles, and (`lattice`) the node columns
/// and rows when it is a lattice (see [`Plan::lattice`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct DestMesh<'a> {
    /// Vertex positions in the destination.
    pub dst: &'a [Point],
    /// Triangles.
    pub triangles: &'a [[u32; 3]],
    /// Node columns and rows of a lattice.
    pub lattice: Option<(usize, usize)>,
}

impl<'a> DestMesh<'a> {
    /// The destination mesh of `plan`.
    pub(crate) fn of(plan: &'a Plan) -> DestMesh<'a> {
        DestMesh {
            dst: &plan.dst,
            triangles: &plan.triangles,
            lattice: plan.lattice,
        }
    }
}

/// Per-triangle maps from destination triangles (`dst`) onto source triangles (`src`).
/// Degenerate destination triangles cover no pixel and get the identity.
pub(crate) fn triangle_maps(triangles: &[[u32; 3]], dst: &[Point], src: &[Point]) -> Vec<Affine> {
    triangles
        .iter()
        .map(|t| {
            let d = t.map(|i| dst[i as usize]);
            let s = t.map(|i| src[i as usize]);
            Affine::from_triangles(d, s).unwrap_or(Affine::IDENTITY)
        })
        .collect()
}

/// Draws `source` through `plan` into `out`; pixels the plan's mesh does not cover are left as
/// they are.
pub fn draw(source: &Source, plan: &Plan, sampling: Sampling, out: &mut RgbaImage) {
    let layer = Layer {
        source,
        src: &plan.src,
    };
    draw_layer(layer, DestMesh::of(plan), sampling, out)
}

/// [`draw`] of one layer over a destination mesh given by parts.
pub(crate) fn draw_layer(layer: Layer, mesh: DestMesh, sampling: Sampling, out: &mut RgbaImage) {
    let painter = painter::Painter::new(layer.source, None, sampling);
    drive(mesh, &painter, layer.src, layer.src, out);
}

/// Runs the lattice driver when the mesh is a lattice it can draw, else the mesh driver, with
/// `src_a` and `src_b` the vertices' source positions in the painter's two sources.
fn drive(
    mesh: DestMesh,
    painter: &painter::Painter,
    src_a: &[Point],
    src_b: &[Point],
    out: &mut RgbaImage,
) {
    let (w, h) = (out.width() as usize, out.height() as usize);
    let axes = mesh
        .lattice
        .and_then(|shape| lattice::lattice_axes(mesh.dst, shape, (w, h)));
    match axes {
        Some((xs, ys)) if mesh.triangles.len() == 2 * (xs.len() - 1) * (ys.len() - 1) => {
            lattice::lattice_bands(&xs, &ys, painter, src_a, src_b, out)
        }
        _ => {
            let maps_a = triangle_maps(mesh.triangles, mesh.dst, src_a);
            let maps_b = painter
                .blends()
                .then(|| triangle_maps(mesh.triangles, mesh.dst, src_b));
            let raster = rasterize::MeshRaster::new(mesh.dst, mesh.triangles, w, h);
            let b = maps_b.as_deref().unwrap_or(&maps_a);
            mesh_driver::mesh_bands(&raster, painter, &maps_a, b, out);
        }
    }
}

/// The two-layer form (a morph frame): `(1 - d)·a + d·b`, mixed in `space`, both layers read
/// through one destination mesh with their own source positions.
pub(crate) fn draw_blend(
    a: Layer,
    b: Layer,
    mesh: DestMesh,
    (d, space): (f32, BlendSpace),
    sampling: Sampling,
    out: &mut RgbaImage,
) {
    let painter = painter::Painter::new(a.source, Some((b.source, d, space)), sampling);
    drive(mesh, &painter, a.src, b.src, out);
}

/// Draws `source` through the dense map `map` into `out`: every pixel reads where `map` says
/// (see [`DenseMap`]); pixels with no finite position are left as they are.
pub(crate) fn draw_dense(
    source: &Source,
    map: &dyn DenseMap,
    sampling: Sampling,
    out: &mut RgbaImage,
) {
    let painter = painter::Painter::new(source, None, sampling);
    dense::dense_bands(&painter, map, map, out);
}

/// The two-layer form of [`draw_dense`] (a morph frame): `(1 - d)·a + d·b`, mixed in `space`,
/// each layer read through its own dense map.
pub(crate) fn draw_dense_blend(
    a: (&Source, &dyn DenseMap),
    b: (&Source, &dyn DenseMap),
    (d, space): (f32, BlendSpace),
    sampling: Sampling,
    out: &mut RgbaImage,
) {
    let painter = painter::Painter::new(a.0, Some((b.0, d, space)), sampling);
    dense::dense_bands(&painter, a.1, b.1, out);
}

/// Draws `source` through `map` into `out` (the map's dense field when it has one, else its
/// plan for this source and target size).
///
/// ```
/// use warpmorph_core::{warp_image_into, Point, Pull, Source, Vec2, WarpSettings};
/// let img = image::RgbaImage::from_pixel(16, 16, image::Rgba([40, 80, 120, 255]));
/// let pull = Pull::new(Point::new(8.0, 8.0), Vec2::new(2.0, 0.0), 4.0, 1.0, true).unwrap();
/// // Draw into a buffer of one's own (kept between frames, say).
/// let mut out = image::RgbaImage::new(16, 16);
/// warp_image_into(&Source::new(&img), &pull, &WarpSettings::default(), &mut out).unwrap();
/// assert_eq!(out.get_pixel(8, 8).0, [40, 80, 120, 255]);
/// ```
pub fn warp_image_into(
    source: &Source,
    map: &(impl Map + ?Sized),
    settings: &WarpSettings,
    out: &mut RgbaImage,
) -> Result<(), MapError> {
    let (w, h) = source.image().dimensions();
    if w == 0 || h == 0 || out.width() == 0 || out.height() == 0 {
        // Nothing to read or nothing to draw into.
        return Ok(());
    }
    let request = PlanRequest {
        source: (w, h),
        target: out.dimensions(),
        tolerance: settings.tolerance,
        step: settings.step,
    };
    if let Some(field) = map.dense(&request) {
        draw_dense(source, &*field, settings.sampling, out);
        return Ok(());
    }
    let plan = map.plan(&request)?;
    draw(source, &plan, settings.sampling, out);
    Ok(())
}

/// `image` drawn through `map` into a new image of its size; pixels the map leaves uncovered
/// are transparent.
///
/// ```
/// use warpmorph_core::{warp_image, WarpSettings};
/// use warpmorph_core::deform::Pull;
/// use warpmorph_core::geom::{Point, Vec2};
/// let img = image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 40, 40, 255]));
/// let pull = Pull::new(Point::new(16.0, 16.0), Vec2::new(3.0, 0.0), 3.0, 1.0, false).unwrap();
/// let out = warp_image(&img, &pull, &WarpSettings::default()).unwrap();
/// assert_eq!(out.dimensions(), (32, 32));
/// ```
pub fn warp_image(
    image: &RgbaImage,
    map: &(impl Map + ?Sized),
    settings: &WarpSettings,
) -> Result<RgbaImage, MapError> {
    let mut out = RgbaImage::new(image.width(), image.height());
    warp_image_into(&Source::new(image), map, settings, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opacity_is_found_in_every_position() {
        for n in [0usize, 1, 7, 511, 512, 513, 3000] {
            let mut raw = vec![255u8; n * 4];
            assert!(all_opaque(&raw), "{n}");
            for k in 0..n {
                raw[k * 4 + 3] = 254;
                assert!(!all_opaque(&raw), "{n} {k}");
                raw[k * 4 + 3] = 255;
                raw[k * 4] = 0;
                assert!(all_opaque(&raw));
            }
        }
    }
}
