//! Maps that move points. Images are deformed through them by the raster engine.

pub mod piecewise;

pub use piecewise::PiecewiseAffine;
