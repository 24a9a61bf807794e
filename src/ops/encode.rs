//! `encode`: frames already on disk (a whole render, or slices rendered apart and gathered in
//! one folder) joined into the animated outputs: video, APNG, GIF, contact sheet.

use super::{write_frames, Done, Report};
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_io::sequence::{frames_in, Sequence};

/// Frames on disk to encode.
#[derive(Clone, Debug)]
pub struct EncodeJob {
    /// The folder of `frame_k.png` files.
    pub dir: PathBuf,
    /// The animated outputs and their frame rate (count, slice and folder are set from the
    /// frames found).
    pub sequence: Sequence,
    /// Largest frame, in pixels.
    pub max_pixels: u64,
}

/// Runs an encode job: the frames in number order, which must run without gaps and share one
/// size.
pub fn encode(job: &EncodeJob, report: &dyn Report) -> Result<Done, Error> {
    let dir = &job.dir;
    if !dir.is_dir() {
        return Err(
            Invalid::Combination(format!("{}: not a folder of frames", dir.display())).into(),
        );
    }
    let found = frames_in(dir);
    let (Some(first), Some(last)) = (found.first(), found.last()) else {
        return Err(Invalid::Combination(format!(
            "{}: holds no frame_*.png files to encode",
            dir.display()
        ))
        .into());
    };
    let (first, last) = (first.0, last.0);
    for w in found.windows(2) {
        if w[1].0 == w[0].0 {
            return Err(Invalid::Combination(format!(
                "{} and {} are both frame {}",
                w[0].1.display(),
                w[1].1.display(),
                w[0].0
            ))
            .into());
        }
        if w[1].0 != w[0].0 + 1 {
            return Err(Invalid::Combination(format!(
                "{}: frame {} is missing (between {} and {}); the frames to encode must run without gaps",
                dir.display(),
                w[0].0 + 1,
                w[0].1.display(),
                w[1].1.display()
            ))
            .into());
        }
    }
    let paths: Vec<PathBuf> = found.into_iter().map(|(_, p)| p).collect();
    let head = warpmorph_io::image::load_limited(&paths[0], job.max_pixels)?;
    let size = head.image.dimensions();
    let mut seq = job.sequence.clone();
    seq.count = last + 1;
    seq.slice = Some(first..=last);
    seq.frames_on_disk = false;
    seq.encoding = warpmorph_io::image::Encoding::png(head.has_alpha);
    warpmorph_io::sequence::prepare::<Error>(&seq)?;
    write_frames(&seq, report, |k| {
        let path = &paths[k - first];
        let img = warpmorph_io::image::load_limited(path, job.max_pixels)?;
        if img.image.dimensions() != size {
            return Err(Invalid::Combination(format!(
                "{} is {}x{} but {} is {}x{}: the frames of one video share a size",
                path.display(),
                img.image.width(),
                img.image.height(),
                paths[0].display(),
                size.0,
                size.1
            ))
            .into());
        }
        Ok(img.image.into())
    })
}
