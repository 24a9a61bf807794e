//! `morph`: image A into image B, one frame or a sequence.

use super::{Correspond, Done, Method, MethodOptions, Output, Report, Resize};
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::morph::{Morph, MorphSettings};
use warpmorph_io::inputs::MorphFiles;

/// A morph of two images.
#[derive(Clone, Debug)]
pub struct MorphJob {
    /// Image A (t = 0).
    pub a: PathBuf,
    /// Image B (t = 1).
    pub b: PathBuf,
    /// The same features in both (points or grids).
    pub correspond: Correspond,
    /// The method (default: triangles for points, mesh for grids).
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to point correspondences.
    pub border: bool,
    /// What is done with a B of another size.
    pub resize: Resize,
    /// Eases, sampling, blend space.
    pub settings: MorphSettings,
    /// One frame at a time t, or the sequence (whose ease is not used: the morph has its own).
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

impl MorphJob {
    /// Reads the inputs and makes the morph, with whether its frames need alpha.
    pub fn prepare(&self, report: &dyn Report) -> Result<(Morph, bool), Error> {
        MorphFiles {
            a: self.a.clone(),
            b: self.b.clone(),
            correspond: self.correspond.clone(),
            method: self.method,
            options: self.options,
            border: self.border,
            resize: self.resize,
            settings: self.settings,
            max_pixels: self.max_pixels,
        }
        .load(report)
    }
}

/// Runs a morph job.
pub fn morph(job: &MorphJob, report: &dyn Report) -> Result<Done, Error> {
    if let Output::Image { t, .. } = &job.output {
        if !(0.0..=1.0).contains(t) {
            return Err(Invalid::number("the time", *t, "must lie in [0, 1]").into());
        }
    }
    super::check_output(&job.output, false)?;
    let (morph, alpha) = job.prepare(report)?;
    let encoding = job.output.encoding(alpha)?;
    super::emit(&job.output, encoding, report, |t| Ok(morph.at(t)?.into()))
}
