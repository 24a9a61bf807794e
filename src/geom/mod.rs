//! Pure 2D geometry: points, vectors, affine maps and triangles. No images, no I/O.
//!
//! Image coordinates throughout: x right, y down, pixel centres at integer coordinates.

mod affine;
mod point;
mod triangle;

pub use affine::Affine;
pub use point::{Point, Vec2};
pub use triangle::{orient, Orientation, Triangle};
