//! The one raster engine: a seam-free mesh rasteriser, sampling filters and edge modes, blending.
//!
//! Inverse mapping only: for every destination pixel the engine finds where it comes from and
//! samples there. It knows no file formats.

pub mod fast;
pub mod field;
pub mod rasterize;
pub mod render;
pub mod sample;
pub mod srgb;

pub use rasterize::{MeshRaster, BAND_ROWS};
pub use render::{
    render, render_into, BlendSpace, Layer, Layers, Painter, Sampling, Source, SpanMap,
};
pub use sample::{EdgeMode, Filter};
