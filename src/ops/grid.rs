//! `grid`: the regular control grid of an image, to edit for a mesh warp.

use super::Done;
use crate::error::{Error, Invalid};
use crate::geom::Grid;
use crate::io::grid::grid_text;
use std::path::Path;

/// Writes the regular `cols` x `rows` grid of the image at `image` (only its size is read) to
/// `output`.
pub fn write_grid(image: &Path, cols: usize, rows: usize, output: &Path) -> Result<Done, Error> {
    let (w, h) = crate::io::image::dimensions(image)?;
    if w < 2 || h < 2 {
        return Err(Invalid::Combination(format!(
            "{} is {w}x{h}: a control grid needs an image of at least 2x2 pixels",
            crate::io::display_name(image)
        ))
        .into());
    }
    let g = Grid::regular(w, h, cols, rows);
    crate::io::atomic::write_atomic(output, grid_text(&g).as_bytes()).map_err(|e| {
        crate::io::image::ImageIoError::Write {
            file: crate::io::display_name(output),
            reason: crate::io::io_reason(&e),
        }
    })?;
    Ok(Done { frames: 1 })
}
