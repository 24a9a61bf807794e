//! Frame sequences: numbered PNG files written atomically, optionally an animated GIF beside them.
//! Frames are rendered a few at a time in parallel and dropped once written, so memory does not
//! grow with the length of the sequence.

use super::atomic::write_atomic;
use super::image::{encode_png, ImageIoError};
use image::RgbaImage;
use rayon::prelude::*;

use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The file name of frame `k` of a sequence of `n`: `frame_0000.png`, more digits past 10000.
pub fn frame_name(k: usize, n: usize) -> String {
    let digits = n.saturating_sub(1).max(1).to_string().len().max(4);
    format!("frame_{k:0digits$}.png")
}

/// Where and how the frames of a sequence go.
pub struct SequenceOutput<'a> {
    /// Folder of the PNG frames (created if missing).
    pub dir: &'a Path,
    /// Whether frames are written RGBA (else RGB).
    pub alpha: bool,
    /// An animated GIF of the whole sequence, if wanted.
    pub gif: Option<&'a Path>,
    /// Frames per second (for the GIF's frame delay).
    pub fps: f64,
}

fn write_err(path: &Path, e: impl ToString) -> ImageIoError {
    ImageIoError::Write {
        file: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// Renders frames `0..n` with `render(k)` and writes them; `progress(done)` is called after each.
/// At most `2 × threads` frames are in memory at once.
pub fn write_sequence(
    n: usize,
    out: &SequenceOutput,
    render: impl Fn(usize) -> RgbaImage + Sync,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<PathBuf>, ImageIoError> {
    std::fs::create_dir_all(out.dir).map_err(|e| write_err(out.dir, e))?;
    let mut gif = out.gif.map(|p| GifSink::new(p, out.fps)).transpose()?;
    let chunk = (2 * rayon::current_num_threads()).max(2);
    let mut paths = Vec::with_capacity(n);
    let done = std::sync::atomic::AtomicUsize::new(0);
    for start in (0..n).step_by(chunk) {
        let ks: Vec<usize> = (start..(start + chunk).min(n)).collect();
        let results: Vec<Result<(PathBuf, Option<GifFrame>), ImageIoError>> = ks
            .par_iter()
            .map(|&k| {
                let img = render(k);
                let path = out.dir.join(frame_name(k, n));
                let bytes = encode_png(&img, out.alpha).map_err(|e| write_err(&path, e))?;
                write_atomic(&path, &bytes).map_err(|e| write_err(&path, e))?;
                let g = gif.as_ref().map(|g| g.quantize(img));
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Ok((path, g))
            })
            .collect();
        for r in results {
            let (path, g) = r?;
            if let (Some(sink), Some(frame)) = (gif.as_mut(), g) {
                sink.push(frame)?;
            }
            paths.push(path);
        }
    }
    if let Some(sink) = gif {
        sink.finish()?;
    }
    Ok(paths)
}

/// A frame quantised for GIF.
pub struct GifFrame(gif::Frame<'static>);

/// An animated GIF written frame by frame into a temporary file, renamed into place at the end.
pub struct GifSink {
    path: PathBuf,
    delay: u16,
    encoder: Option<gif::Encoder<BufWriter<tempfile::NamedTempFile>>>,
    size: Option<(u16, u16)>,
}

impl GifSink {
    /// Starts a GIF at `path` playing at `fps` frames per second, looping forever.
    pub fn new(path: &Path, fps: f64) -> Result<GifSink, ImageIoError> {
        Ok(GifSink {
            path: path.to_path_buf(),
            delay: (100.0 / fps).round().clamp(1.0, 65535.0) as u16,
            encoder: None,
            size: None,
        })
    }

    /// Quantises one frame to a 256-colour palette (can run in parallel).
    pub fn quantize(&self, img: RgbaImage) -> GifFrame {
        let (w, h) = (img.width() as u16, img.height() as u16);
        let mut raw = img.into_raw();
        let mut f = gif::Frame::from_rgba_speed(w, h, &mut raw, 10);
        f.delay = self.delay;
        f.dispose = gif::DisposalMethod::Background;
        GifFrame(f)
    }

    /// Appends a frame.
    pub fn push(&mut self, frame: GifFrame) -> Result<(), ImageIoError> {
        let path = self.path.clone();
        if self.encoder.is_none() {
            let (w, h) = (frame.0.width, frame.0.height);
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            let tmp = tempfile::Builder::new()
                .prefix(".warpmorph-")
                .suffix(".gif.tmp")
                .tempfile_in(dir)
                .map_err(|e| write_err(&path, e))?;
            let mut enc = gif::Encoder::new(BufWriter::new(tmp), w, h, &[])
                .map_err(|e| write_err(&path, e))?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(|e| write_err(&path, e))?;
            self.encoder = Some(enc);
            self.size = Some((w, h));
        }
        self.encoder
            .as_mut()
            .unwrap()
            .write_frame(&frame.0)
            .map_err(|e| write_err(&path, e))
    }

    /// Finishes the file and renames it into place.
    pub fn finish(self) -> Result<(), ImageIoError> {
        let path = self.path;
        let Some(enc) = self.encoder else {
            return Err(write_err(&path, "no frames"));
        };
        let tmp = enc
            .into_inner()
            .map_err(|e| write_err(&path, e))?
            .into_inner()
            .map_err(|e| write_err(&path, e.error()))?;
        tmp.persist(&path).map_err(|e| write_err(&path, e.error))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_widen_past_ten_thousand() {
        assert_eq!(frame_name(0, 30), "frame_0000.png");
        assert_eq!(frame_name(9999, 10000), "frame_9999.png");
        assert_eq!(frame_name(12, 10001), "frame_00012.png");
    }
}
