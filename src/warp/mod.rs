//! Maps that move points. Images are deformed through them by the raster engine.

pub mod mls;
pub mod piecewise;
pub mod scattered;
pub mod spline;
pub mod tps;

pub use piecewise::PiecewiseAffine;
