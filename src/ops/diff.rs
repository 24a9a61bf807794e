//! `diff`: two images compared channel by channel, with a heat map of where they differ.

use std::path::PathBuf;
use warpmorph_core::diff::{compare, heatmap, DiffReport};
use warpmorph_core::error::Error;
use warpmorph_io::inputs::load_image;

/// A comparison of two images.
#[derive(Clone, Debug)]
pub struct DiffJob {
    /// The reference.
    pub expected: PathBuf,
    /// The image to check.
    pub actual: PathBuf,
    /// Largest per-channel difference that still counts as equal.
    pub tolerance: u8,
    /// Where to write a heat map, if wanted.
    pub heatmap: Option<PathBuf>,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// What a comparison found.
#[derive(Clone, Debug, PartialEq)]
pub enum Compared {
    /// The images have one size: the report.
    Report(DiffReport),
    /// The sizes differ: both sizes.
    Sizes((u32, u32), (u32, u32)),
}

/// Runs a diff job (the heat map is written when the sizes agree).
pub fn diff(job: &DiffJob) -> Result<Compared, Error> {
    let e = load_image(&job.expected, job.max_pixels)?.image;
    let a = load_image(&job.actual, job.max_pixels)?.image;
    let Some(report) = compare(&e, &a, job.tolerance) else {
        return Ok(Compared::Sizes(e.dimensions(), a.dimensions()));
    };
    if let Some(path) = &job.heatmap {
        let map = heatmap(&e, &a, job.tolerance).expect("one size");
        warpmorph_io::image::save_png(path, &map, false)?;
    }
    Ok(Compared::Report(report))
}
