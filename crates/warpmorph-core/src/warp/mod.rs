//! Warps from correspondences, each a forward [`crate::map::Map`]: piecewise affine over a
//! triangle mesh, Catmull-Rom spline grids, thin-plate splines and moving least squares.

pub mod adaptive;
pub mod cubic;
mod lanes;
pub mod lines;
pub mod mls;
pub mod piecewise;
pub mod scattered;
pub mod spline;
pub mod tps;

pub use piecewise::PiecewiseAffine;
pub use scattered::{Scattered, ScatteredError, ScatteredMap, ScatteredMorph, ScatteredWarp};
pub use spline::{SplineSurface, SplineWarp};
