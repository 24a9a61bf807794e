//! `flow`: the dense optical flow from A to B, as a picture and as a Middlebury `.flo` file.

use super::{Done, Report, Resize};
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::flow::{optical_flow, FlowSettings};
use warpmorph_io::inputs::load_pair;

/// An optical-flow job.
#[derive(Clone, Debug)]
pub struct FlowJob {
    /// The first image.
    pub a: PathBuf,
    /// The second.
    pub b: PathBuf,
    /// What is done with a B of another size.
    pub resize: Resize,
    /// The colour-wheel picture (PNG).
    pub output: Option<PathBuf>,
    /// The raw field (`.flo`).
    pub raw: Option<PathBuf>,
    /// The search's settings.
    pub settings: FlowSettings,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// Runs a flow job.
pub fn flow(job: &FlowJob, report: &dyn Report) -> Result<Done, Error> {
    if job.output.is_none() && job.raw.is_none() {
        return Err(Invalid::Combination("give -o FILE.png and/or --raw FILE.flo".into()).into());
    }
    for p in job.output.iter().chain(&job.raw) {
        warpmorph_io::atomic::check_writable(p).map_err(|e| {
            warpmorph_io::image::ImageIoError::Write {
                file: p.display().to_string(),
                reason: warpmorph_core::fmt::io_reason(&e),
            }
        })?;
    }
    let pair = load_pair(&job.a, &job.b, job.resize, job.max_pixels, report)?;
    let f = optical_flow(&pair.a.image, &pair.b.image, &job.settings).map_err(|e| {
        Invalid::Combination(format!("{} and {}: {e}", job.a.display(), job.b.display()))
    })?;
    if let Some(raw) = &job.raw {
        warpmorph_io::atomic::write_atomic(raw, &f.flo_bytes()).map_err(|e| {
            warpmorph_io::image::ImageIoError::Write {
                file: raw.display().to_string(),
                reason: warpmorph_core::fmt::io_reason(&e),
            }
        })?;
    }
    if let Some(out) = &job.output {
        warpmorph_io::image::save_png(out, &f.picture(None), false)?;
    }
    Ok(Done { frames: 1 })
}
