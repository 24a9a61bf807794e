//! `morph`: image A into image B, one frame or a sequence.

use super::{Done, Output, Report};
use warpmorph_core::error::{Error, Invalid};
use warpmorph_io::inputs::MorphFiles;

/// A morph of two images into an output.
#[derive(Clone, Debug)]
pub struct MorphJob {
    /// The images, their correspondence, the method and the settings.
    pub files: MorphFiles,
    /// One frame at a time t, or the sequence (whose ease is not used: the morph has its own).
    pub output: Output,
}

/// Runs a morph job.
pub fn morph(job: &MorphJob, report: &dyn Report) -> Result<Done, Error> {
    if let Output::Image { t, .. } = &job.output {
        if !(0.0..=1.0).contains(t) {
            return Err(Invalid::number("the time", *t, "must lie in [0, 1]").into());
        }
    }
    super::check_output(&job.output, false)?;
    let (morph, alpha) = job.files.load(report)?;
    let encoding = job.output.encoding(alpha)?;
    super::emit(&job.output, encoding, report, |t| Ok(morph.at(t)?.into()))
}
