//! `grid`: the regular control grid of an image, to edit for a mesh warp.

use super::Done;
use std::path::Path;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::geom::Grid;
use warpmorph_core::records::grid::grid_text;

/// Writes the regular `cols` x `rows` grid of the image at `image` (only its size is read) to
/// `output`.
pub fn write_grid(image: &Path, cols: usize, rows: usize, output: &Path) -> Result<Done, Error> {
    let (w, h) = warpmorph_io::image::dimensions(image)?;
    if w < 2 || h < 2 {
        return Err(Invalid::Combination(format!(
            "{} is {w}x{h}: a control grid needs an image of at least 2x2 pixels",
            warpmorph_core::fmt::display_name(image)
        ))
        .into());
    }
    let g = Grid::regular(w, h, cols, rows)?;
    warpmorph_io::atomic::write_atomic(output, grid_text(&g).as_bytes()).map_err(|e| {
        warpmorph_io::image::ImageIoError::Write {
            file: warpmorph_core::fmt::display_name(output),
            reason: warpmorph_core::fmt::io_reason(&e),
        }
    })?;
    Ok(Done { frames: 1 })
}
