//! The one writer of frame sequences: numbered PNG frames (with optional SVG side-cars) written
//! atomically into a folder, and the animated outputs of the same frames (GIF, APNG, video,
//! contact sheet: [`super::animated`]), or only those. Every command that writes frames goes
//! through it, so they all share the names, `--slice`, `--clean`, the checks before the first
//! frame, and streaming: frames are rendered a few at a time in parallel and dropped once
//! written and encoded, so memory does not grow with the number of frames: at most
//! 2 × threads frames being made, plus two queued and one being encoded per animated output.

use super::animated::{gif::GifPalette, gif::Palette, Animated, Outputs};
use super::atomic::{check_writable, write_atomic};
use super::image::{encode, Encoding, ImageIoError};
use image::RgbaImage;
use rayon::prelude::*;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

/// The file name of frame `k` of a sequence of `n`: `frame_0000.png`, more digits past 10000.
pub fn frame_name(k: usize, n: usize) -> String {
    format!("frame_{k:0width$}.png", width = frame_digits(n))
}

fn frame_digits(n: usize) -> usize {
    n.saturating_sub(1).max(1).to_string().len().max(4)
}

/// One rendered frame: the image, and an SVG text of it when the frames are vector drawings.
pub struct Frame {
    /// The pixels.
    pub image: RgbaImage,
    /// The same frame as SVG, written beside the PNG when the sequence asks for side-cars.
    pub svg: Option<String>,
}

impl From<RgbaImage> for Frame {
    fn from(image: RgbaImage) -> Frame {
        Frame { image, svg: None }
    }
}

/// What a sequence writes and where.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// Frames in the whole sequence (N): frame k is at t = k / (N - 1), and names have the
    /// digits N needs.
    pub count: usize,
    /// The frames to write (inclusive), all of them by default; a slice writes exactly those
    /// frames of the full sequence, with the same names and bytes.
    pub slice: Option<RangeInclusive<usize>>,
    /// The folder of the PNG frames (created if missing).
    pub dir: PathBuf,
    /// How the PNG frames are encoded (RGB or RGBA).
    pub encoding: Encoding,
    /// Also write `frame_k.svg` beside each PNG (when frames carry SVG).
    pub svg: bool,
    /// Write the PNG frames (else only the animated outputs).
    pub frames_on_disk: bool,
    /// Animated outputs of the frames written (GIF, APNG, video, sheet).
    pub outputs: Box<Outputs>,
    /// Frames per second of the animated outputs.
    pub fps: f64,
    /// Remove the folder's `frame_*` files before writing (not with a slice).
    pub clean: bool,
}

impl Sequence {
    /// The sequence of `count` frames into `dir`, PNG frames RGB or RGBA, 25 frames per second,
    /// every frame, nothing else.
    pub fn new(count: usize, dir: impl Into<PathBuf>, alpha: bool) -> Sequence {
        Sequence {
            count,
            slice: None,
            dir: dir.into(),
            encoding: Encoding::png(alpha),
            svg: false,
            frames_on_disk: true,
            outputs: Box::default(),
            fps: 25.0,
            clean: false,
        }
    }

    /// The frame numbers to write.
    pub fn frames(&self) -> RangeInclusive<usize> {
        self.slice
            .clone()
            .unwrap_or(0..=self.count.saturating_sub(1))
    }

    /// How many frames are written (the slice's, or all).
    pub fn written(&self) -> usize {
        let r = self.frames();
        (*r.end() + 1).saturating_sub(*r.start())
    }

    /// The time t in [0, 1] of frame `k`: k / (N - 1).
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / (self.count.max(2) - 1) as f64
    }
}

/// Most frames one run writes (the sequence itself may be longer, written in slices).
pub const MAX_FRAMES_PER_RUN: usize = 1_000_000;

/// A sequence that cannot be written as asked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SequenceError {
    /// Fewer than two frames.
    #[error("a sequence needs at least 2 frames, got {0}")]
    TooFew(usize),
    /// A slice outside the sequence or backwards.
    #[error("the slice {first}..{last} does not lie within the frames 0..{} of the sequence", count - 1)]
    Slice {
        /// First frame asked for.
        first: usize,
        /// Last frame asked for.
        last: usize,
        /// Frames in the sequence.
        count: usize,
    },
    /// Cleaning and slicing together would remove the other slices' frames.
    #[error("cleaning the folder and writing a slice do not go together (the other slices' frames would go)")]
    CleanSlice,
    /// More frames than one run writes.
    #[error("{count} frames to write in one run, more than {MAX_FRAMES_PER_RUN}: render the sequence in slices of at most that many")]
    TooMany {
        /// Frames asked for.
        count: usize,
    },
    /// The frame rate is not a positive number.
    #[error("the frame rate must be a positive number, got {0}")]
    Fps(f64),
    /// No frames and no animated output: nothing would be written.
    #[error("--no-frames leaves nothing to write: add --gif, --apng, --video or --sheet")]
    Nothing,
}

/// What a written sequence left worth telling.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Written {
    /// Frames written.
    pub frames: usize,
    /// `frame_*` files in the folder numbered beyond the sequence (from a longer earlier run).
    pub stale: usize,
    /// The first of them, by name.
    pub first_stale: Option<String>,
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason: e.to_string(),
    }
}

fn io_err(path: &Path, e: &std::io::Error) -> ImageIoError {
    write_err(path, warpmorph_core::fmt::io_reason(e))
}

/// Checks the sequence (counts, slice, frame rate) and every output path before any frame
/// is rendered: the folder is created (or must be a folder) and must take new files, the GIF's
/// folder too.
pub fn prepare<E: From<ImageIoError> + From<SequenceError>>(seq: &Sequence) -> Result<(), E> {
    if seq.count < 2 {
        return Err(SequenceError::TooFew(seq.count).into());
    }
    if let Some(s) = &seq.slice {
        if s.start() > s.end() || *s.end() >= seq.count {
            return Err(SequenceError::Slice {
                first: *s.start(),
                last: *s.end(),
                count: seq.count,
            }
            .into());
        }
        if seq.clean {
            return Err(SequenceError::CleanSlice.into());
        }
    }
    let count = seq.written();
    if count > MAX_FRAMES_PER_RUN {
        return Err(SequenceError::TooMany { count }.into());
    }
    if !(seq.fps.is_finite() && seq.fps > 0.0) {
        return Err(SequenceError::Fps(seq.fps).into());
    }
    if !seq.frames_on_disk && !seq.outputs.any() {
        return Err(SequenceError::Nothing.into());
    }
    if seq.frames_on_disk {
        check_folder(&seq.dir)?;
    }
    seq.outputs.check()?;
    Ok(())
}

/// Checks that `dir` is a folder that takes new files, or can be made: its nearest existing
/// ancestor is a folder that takes a new folder. Nothing is left behind.
fn check_folder(dir: &Path) -> Result<(), ImageIoError> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(write_err(dir, "it exists and is not a folder"));
        }
        return check_writable(&dir.join(".warpmorph-probe.png")).map_err(|e| io_err(dir, &e));
    }
    let mut up = dir.parent();
    while let Some(p) = up {
        let p = if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        };
        if p.exists() {
            if !p.is_dir() {
                return Err(write_err(p, "it is not a folder"));
            }
            let probe = p.join(format!(".warpmorph-probe-{}", std::process::id()));
            std::fs::create_dir(&probe).map_err(|e| io_err(dir, &e))?;
            let _ = std::fs::remove_dir(&probe);
            return Ok(());
        }
        up = p.parent();
    }
    Ok(())
}

/// The number `k` of a `frame_k.png` / `frame_k.svg` name.
fn frame_number(name: &str) -> Option<usize> {
    let rest = name.strip_prefix("frame_")?;
    let digits = rest
        .strip_suffix(".png")
        .or_else(|| rest.strip_suffix(".svg"))?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// The numbered PNG frames (`frame_k.png`) in `dir`, by number.
pub fn frames_in(dir: &Path) -> Vec<(usize, PathBuf)> {
    let mut v: Vec<(usize, PathBuf)> = scan_frames(dir)
        .into_iter()
        .filter(|(n, _)| n.ends_with(".png"))
        .map(|(n, k)| (k, dir.join(n)))
        .collect();
    v.sort();
    v
}

fn scan_frames(dir: &Path) -> Vec<(String, usize)> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    rd.filter_map(|e| {
        let name = e.ok()?.file_name().into_string().ok()?;
        let k = frame_number(&name)?;
        Some((name, k))
    })
    .collect()
}

/// Renders the sequence's frames with `render(k)` and writes them (checked first by
/// [`prepare`]); `progress(done)` is called after each frame. At most `2 × threads` frames are in
/// memory at once. Frames are the same bytes whatever the thread count or slice.
pub fn write<E>(
    seq: &Sequence,
    render: impl Fn(usize) -> Result<Frame, E> + Sync,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Written, E>
where
    E: From<ImageIoError> + From<SequenceError> + Send,
{
    prepare::<E>(seq)?;
    if seq.frames_on_disk {
        std::fs::create_dir_all(&seq.dir).map_err(|e| io_err(&seq.dir, &e))?;
        if seq.clean {
            for (name, _) in scan_frames(&seq.dir) {
                let p = seq.dir.join(&name);
                std::fs::remove_file(&p).map_err(|e| io_err(&p, &e))?;
            }
        }
    }
    let range = seq.frames();
    let (first, last) = (*range.start(), *range.end());
    let palette = match (&seq.outputs.gif, seq.outputs.gif_options.palette) {
        (Some(_), GifPalette::Global) => Some(global_palette(seq, &render, first, last)?),
        _ => None,
    };
    let mut animated = Animated::open(
        &seq.outputs,
        seq.fps,
        seq.encoding.alpha,
        (first, last),
        palette,
    )?;
    let chunk = (2 * rayon::current_num_threads()).max(2);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let mut start = first;
    while start <= last {
        let end = (start + chunk - 1).min(last);
        let pieces: Vec<Result<_, E>> = (start..=end)
            .into_par_iter()
            .map(|k| {
                let frame = render(k)?;
                if seq.frames_on_disk {
                    let path = seq.dir.join(frame_name(k, seq.count));
                    let bytes =
                        encode(&frame.image, seq.encoding).map_err(|e| write_err(&path, e))?;
                    write_atomic(&path, &bytes).map_err(|e| io_err(&path, &e))?;
                    if seq.svg {
                        if let Some(text) = &frame.svg {
                            let p = path.with_extension("svg");
                            write_atomic(&p, text.as_bytes()).map_err(|e| io_err(&p, &e))?;
                        }
                    }
                }
                let piece = animated.piece(k, frame.image);
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Ok(piece)
            })
            .collect();
        for p in pieces {
            animated.push(p?)?;
        }
        start = end + 1;
    }
    animated.finish()?;
    if !seq.frames_on_disk {
        return Ok(Written {
            frames: last - first + 1,
            ..Written::default()
        });
    }
    let mut stale: Vec<(String, usize)> = scan_frames(&seq.dir)
        .into_iter()
        .filter(|(_, k)| *k >= seq.count)
        .collect();
    stale.sort_by_key(|(_, k)| *k);
    Ok(Written {
        frames: last - first + 1,
        stale: stale.len(),
        first_stale: stale.first().map(|(n, _)| n.clone()),
    })
}

/// Frames a global GIF palette learns from, at most (evenly spaced over the frames written).
const PALETTE_FRAMES: usize = 8;

/// The global palette of a GIF, learnt from a few evenly spaced frames (rendered for it; the
/// render is deterministic, so they come out the same again when written).
fn global_palette<E>(
    seq: &Sequence,
    render: &(impl Fn(usize) -> Result<Frame, E> + Sync),
    first: usize,
    last: usize,
) -> Result<Palette, E>
where
    E: Send,
{
    let n = last - first + 1;
    let m = PALETTE_FRAMES.min(n);
    let ks: Vec<usize> = (0..m)
        .map(|j| first + if m == 1 { 0 } else { j * (n - 1) / (m - 1) })
        .collect();
    let frames: Vec<Result<RgbaImage, E>> = ks
        .into_par_iter()
        .map(|k| render(k).map(|f| f.image))
        .collect();
    let mut pixels = Vec::new();
    for f in frames {
        pixels.extend_from_slice(f?.as_raw());
    }
    Ok(Palette::learn(&pixels, seq.encoding.alpha))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_widen_past_ten_thousand() {
        assert_eq!(frame_name(0, 30), "frame_0000.png");
        assert_eq!(frame_name(9999, 10000), "frame_9999.png");
        assert_eq!(frame_name(12, 10001), "frame_00012.png");
        assert_eq!(frame_number("frame_0012.png"), Some(12));
        assert_eq!(frame_number("frame_12.svg"), Some(12));
        assert_eq!(frame_number("frame_.png"), None);
        assert_eq!(frame_number("frame_1a.png"), None);
    }
}
