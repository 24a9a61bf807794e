//! `suggest`: point pairs found in two images, written as two point files ready to edit.

use super::{Done, Report};
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::suggest::{suggest as find_pairs, SuggestSettings};
use warpmorph_io::image::ImageIoError;
use warpmorph_io::inputs::load_image;

/// A suggestion job.
#[derive(Clone, Debug)]
pub struct SuggestJob {
    /// The first image.
    pub a: PathBuf,
    /// The second.
    pub b: PathBuf,
    /// The point file of the first image.
    pub out_a: PathBuf,
    /// The point file of the second.
    pub out_b: PathBuf,
    /// A side-by-side picture of the pairs.
    pub overlay: Option<PathBuf>,
    /// How many pairs at most.
    pub settings: SuggestSettings,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

fn write_err(p: &std::path::Path, e: std::io::Error) -> Error {
    ImageIoError::Write {
        file: p.display().to_string(),
        reason: warpmorph_core::fmt::io_reason(&e),
    }
    .into()
}

/// Runs a suggestion job: both point files are written only when enough pairs were found.
pub fn suggest(job: &SuggestJob, _report: &dyn Report) -> Result<Done, Error> {
    if job.settings.count < warpmorph_core::suggest::MIN_PAIRS {
        return Err(
            Invalid::number("--count", job.settings.count as f64, "must be at least 8").into(),
        );
    }
    if job.out_a == job.out_b {
        return Err(Invalid::Combination(format!(
            "{}: the two point files must be different files",
            job.out_a.display()
        ))
        .into());
    }
    for p in [&job.out_a, &job.out_b].into_iter().chain(&job.overlay) {
        warpmorph_io::atomic::check_writable(p).map_err(|e| write_err(p, e))?;
    }
    let a = load_image(&job.a, job.max_pixels)?;
    let b = load_image(&job.b, job.max_pixels)?;
    let pairs = find_pairs(&a.image, &b.image, &job.settings).map_err(|e| {
        Invalid::Combination(format!("{} and {}: {e}", job.a.display(), job.b.display()))
    })?;
    let n = pairs.a.len();
    let text = |pts: &[warpmorph_core::geom::Point], other: &PathBuf, img: &PathBuf| {
        let mut s = format!(
            "# {}: {n} points suggested by `warpmorph suggest` (the same features in the same order as {}); edit freely.\n",
            img.display(),
            other.display()
        );
        for p in pts {
            s.push_str(&format!("{:.2} {:.2}\n", p.x, p.y));
        }
        s
    };
    let ta = text(&pairs.a, &job.out_b, &job.a);
    let tb = text(&pairs.b, &job.out_a, &job.b);
    warpmorph_io::atomic::write_atomic(&job.out_a, ta.as_bytes())
        .map_err(|e| write_err(&job.out_a, e))?;
    warpmorph_io::atomic::write_atomic(&job.out_b, tb.as_bytes())
        .map_err(|e| write_err(&job.out_b, e))?;
    if let Some(o) = &job.overlay {
        let pic = warpmorph_vector::overlay::draw_pairs(&a.image, &b.image, &pairs.a, &pairs.b);
        warpmorph_io::image::save_png(o, &pic, false)?;
    }
    Ok(Done { frames: 1 })
}
