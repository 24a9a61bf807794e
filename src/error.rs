//! The library's error type: everything a user can get wrong, told in one line.

use crate::io::grid::GridError;
use crate::io::image::ImageIoError;
use crate::io::points::PointsError;

/// Any failure of a warpmorph operation. Every variant is bad input or I/O (exit code 2).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A point file.
    #[error(transparent)]
    Points(#[from] PointsError),
    /// An image file.
    #[error(transparent)]
    Image(#[from] ImageIoError),
    /// A control-grid file.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// Inputs that do not fit together.
    #[error("{0}")]
    Input(String),
}
