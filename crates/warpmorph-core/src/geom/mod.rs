//! Pure 2D geometry: points, vectors, affine maps, triangles and regular grids. No images, no I/O.
//!
//! Image coordinates throughout: x right, y down, pixel centres at integer coordinates.

mod affine;
mod grid;
mod point;
mod segment;
mod triangle;

pub use affine::Affine;
pub use grid::{axis_nodes, lattice_triangles, Grid, InvalidGrid};
pub use point::{Point, Vec2};
pub use segment::Segment;
pub use triangle::{barycentric, orient, signed_area2, Orientation, Triangle};
