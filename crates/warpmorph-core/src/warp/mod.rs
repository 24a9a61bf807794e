//! Warps from correspondences, each a forward [`crate::map::Map`]: piecewise affine over a
//! triangle mesh, Catmull-Rom spline grids, thin-plate splines and moving least squares.

// The field sampling behind the dense warps: the crate's own, public only to the benches and
// tests that measure it (the `internals` feature).
#[cfg(feature = "internals")]
pub mod adaptive;
#[cfg(not(feature = "internals"))]
pub(crate) mod adaptive;
#[cfg(feature = "internals")]
pub mod cubic;
#[cfg(not(feature = "internals"))]
pub(crate) mod cubic;
mod lanes;
pub mod lines;
pub mod mls;
pub mod piecewise;
pub mod scattered;
pub mod spline;
pub mod tps;

pub use lines::LinesWarp;
pub use piecewise::PiecewiseAffine;
pub use scattered::{Scattered, ScatteredError, ScatteredMap, ScatteredMorph, ScatteredWarp};
pub use spline::{SplineSurface, SplineWarp};
