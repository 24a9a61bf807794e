//! warpmorph: 2D image warping, morphing and interpolation-based animation.
//!
//! Every operation is a geometric map first and pixels last. Feature-point correspondences become
//! a triangle mesh ([`mesh`]); a mesh and its two sets of positions give a piecewise-affine map
//! ([`warp`]); the one raster engine ([`raster`]) pulls every destination pixel from its source
//! through that map, exactly once per pixel; a [`morph::Morph`] does it for two images and
//! cross-dissolves them at any time t.
//!
//! Conventions: pixels, x right, y down, pixel centres at integer coordinates.
//!
//! ```
//! use warpmorph::{geom::Point, mesh::Mesh, raster::Sampling, warp::PiecewiseAffine};
//! let img = image::RgbaImage::from_fn(8, 8, |x, y| image::Rgba([(x * 30) as u8, (y * 30) as u8, 0, 255]));
//! let corners = vec![Point::new(0.0, 0.0), Point::new(7.0, 0.0), Point::new(0.0, 7.0), Point::new(7.0, 7.0)];
//! let warp = PiecewiseAffine::new(Mesh::for_warp(corners.clone(), corners).unwrap());
//! // The identity warp returns the input bit for bit.
//! assert_eq!(warp.apply(&img, false, Sampling::default()), img);
//! ```

#![warn(missing_docs)]

pub mod deform;
pub mod diff;
pub mod ease;
pub mod error;
pub mod geom;
pub mod io;
pub mod job;
pub mod mesh;
pub mod morph;
pub mod overlay;
pub mod raster;
pub mod shape;
#[cfg(test)]
mod testutil;
pub mod warp;

pub use error::Error;
