//! warpmorph: 2D image warping, morphing and interpolation-based animation.
//!
//! Every operation is a geometric [`Map`] first and pixels last. Feature-point correspondences
//! become a triangle mesh ([`mesh`]); warps ([`warp`]) and deformers ([`deform`]) are maps that
//! move points, and everything that animates is [`Timed`]. The one raster engine ([`raster`])
//! draws any map, pulling every destination pixel from its source exactly once; a [`Morph`]
//! does it for two images and cross-dissolves them at any time t. Vector drawings (the
//! `warpmorph-vector` crate) are moved by the same maps. The core knows no files and no command
//! line: files are `warpmorph-io`'s.
//!
//! Conventions: pixels, x right, y down, pixel centres at integer coordinates.
//!
//! Morphing two images in a few lines:
//!
//! ```
//! use warpmorph_core::{geom::Point, Morph, MorphSettings};
//! let a = image::RgbaImage::from_fn(64, 48, |x, _| image::Rgba([(x * 4) as u8, 0, 0, 255]));
//! let b = image::RgbaImage::from_fn(64, 48, |_, y| image::Rgba([0, (y * 5) as u8, 0, 255]));
//! // The same features in both images, in the same order.
//! let pa = [Point::new(20.0, 20.0), Point::new(40.0, 18.0), Point::new(31.0, 35.0)];
//! let pb = [Point::new(24.0, 22.0), Point::new(44.0, 20.0), Point::new(30.0, 30.0)];
//! let morph = Morph::from_points(a.clone(), b.clone(), &pa, &pb, MorphSettings::default()).unwrap();
//! let middle = morph.at(0.5).unwrap();
//! assert_eq!(middle.dimensions(), (64, 48));
//! // The ends are the inputs, byte for byte.
//! assert!(morph.at(0.0).unwrap() == a && morph.at(1.0).unwrap() == b);
//! ```

#![deny(missing_docs)]

pub mod deform;
pub mod diff;
pub mod ease;
pub mod error;
pub mod flow;
pub mod fmt;
pub mod geom;
pub mod glyphs;
pub mod keys;
pub mod limits;
pub mod map;
pub mod mesh;
pub mod method;
pub mod morph;
pub mod physics;
pub mod placement;
pub mod raster;
pub mod records;
pub mod report;
pub mod suggest;
/// A small deterministic random generator for tests and benches (the `internals` feature).
#[cfg(any(test, feature = "internals"))]
pub mod testutil;
pub mod warp;

pub use deform::{Chain, Ffd, Lattice, PolylineDeform, Pull};
pub use diff::compare;
pub use ease::Ease;
pub use error::Error;
pub use flow::optical_flow;
pub use geom::{Affine, Grid, Point, Segment, Vec2};
pub use map::{Map, Plan, PlanRequest, Timed};
pub use mesh::Mesh;
pub use morph::{KeyMorph, MapPair, Morph, MorphGeometry, MorphSettings};
pub use raster::{
    warp_image, warp_image_into, BlendSpace, EdgeMode, Filter, Sampling, Source, WarpSettings,
};
pub use report::Report;
pub use warp::{LinesWarp, PiecewiseAffine, Scattered, ScatteredWarp, SplineWarp};
