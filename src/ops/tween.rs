//! `tween` (key-frame in-betweens of SVG drawings) and `align` (a picture of their pairing).

use super::{write_frames, Done, Report};
use std::path::PathBuf;
use warpmorph_core::ease::Ease;
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::map::Timed;
use warpmorph_io::sequence::{Frame, Sequence};
use warpmorph_vector::align::align as align_drawings;
use warpmorph_vector::render::render;
use warpmorph_vector::tween::{MatchOptions, MotionPath, Tween};
use warpmorph_vector::{correspond, svg, Drawing, Rgba};

/// A tween of key drawings into frames.
#[derive(Clone, Debug)]
pub struct TweenJob {
    /// The key drawings, in order (at least two).
    pub keys: Vec<PathBuf>,
    /// Frames in the sequence; default: the last key frame + 1, else 30.
    pub frames: Option<usize>,
    /// The frame of each key, increasing from 0 to the last frame; default: key i of K at
    /// frame round(i·(N-1)/(K-1)).
    pub key_frames: Option<Vec<usize>>,
    /// The ease of each segment between keys (one for all, or one per segment).
    pub eases: Vec<Ease>,
    /// How outlines are matched.
    pub matching: MatchOptions,
    /// SVG path data of a curve the in-betweens travel along, and whether they turn with it.
    pub path: Option<(String, bool)>,
    /// The ids of the elements (or groups) that ride the path; empty: those not the same in
    /// every key.
    pub path_ids: Vec<String>,
    /// Background of the frames (default transparent).
    pub background: Option<Rgba>,
    /// Where the frames go; its count is set from `frames` and `key_frames`.
    pub sequence: Sequence,
    /// Largest canvas (width x height in user units) of a key drawing.
    pub max_pixels: u64,
}

/// A motion path from SVG path data (its first subpath).
fn motion_path(d: &str) -> Result<MotionPath, Invalid> {
    let subpaths = svg::parse_path_data(d).map_err(|e| {
        Invalid::Combination(format!(
            "the motion path '{}' cannot be read: {e}",
            warpmorph_core::fmt::shorten(d)
        ))
    })?;
    // Frames are at most 1e9 pixels a side; a path far beyond that is a typing slip (and
    // overflows the single precision drawings are held in).
    const REACH: f64 = 1e9;
    let first = subpaths.first();
    if let Some(far) = first
        .into_iter()
        .flat_map(|sp| sp.points())
        .find(|p| !(p.x.abs() <= REACH && p.y.abs() <= REACH))
    {
        return Err(Invalid::Combination(format!(
            "the motion path '{}' goes to ({:e}, {:e}), beyond ±1e9",
            warpmorph_core::fmt::shorten(d),
            far.x as f32,
            far.y as f32
        )));
    }
    let pts = first.map(correspond::dense).unwrap_or_default();
    MotionPath::new(pts).ok_or_else(|| {
        Invalid::Combination(format!(
            "the motion path '{}' has no length",
            warpmorph_core::fmt::shorten(d)
        ))
    })
}

impl TweenJob {
    /// The number of frames and the time of each key.
    fn timing(&self) -> Result<(usize, Vec<f64>), Invalid> {
        let (n, frames) = warpmorph_core::keys::key_frames(
            self.keys.len(),
            self.frames,
            self.key_frames.as_deref(),
            "a tween",
        )?;
        Ok((n, warpmorph_core::keys::key_times(n, &frames)))
    }
}

/// Says once per file what its drawing holds that is not drawn.
fn warn_unsupported(files: &[PathBuf], keys: &[Drawing], report: &dyn Report) {
    for (f, d) in files.iter().zip(keys) {
        for note in &d.unsupported {
            report.warn(&Warning::Note(format!(
                "{}: {note}",
                warpmorph_core::fmt::display_name(f)
            )));
        }
    }
}

/// Scales every key whose canvas differs from the first key's onto it: uniformly, centred (as
/// a viewBox is fitted), with a warning.
fn fit_to_first(files: &[PathBuf], keys: &mut [Drawing], report: &dyn Report) {
    let (w, h) = (keys[0].width as f64, keys[0].height as f64);
    for (f, d) in files.iter().zip(keys.iter_mut()).skip(1) {
        let (kw, kh) = (d.width as f64, d.height as f64);
        if (kw, kh) == (w, h) || !(kw > 0.0 && kh > 0.0) {
            continue;
        }
        let s = (w / kw).min(h / kh);
        let (dx, dy) = ((w - kw * s) / 2.0, (h - kh * s) / 2.0);
        d.transform(&warpmorph_core::geom::Affine::new([s, 0.0, dx, 0.0, s, dy]));
        (d.width, d.height) = (w as f32, h as f32);
        report.warn(&Warning::Note(format!(
            "{}: its canvas is {} x {}, the first key's {} x {}: scaled by {} and centred onto it",
            warpmorph_core::fmt::display_name(f),
            warpmorph_core::fmt::Num(kw),
            warpmorph_core::fmt::Num(kh),
            warpmorph_core::fmt::Num(w),
            warpmorph_core::fmt::Num(h),
            warpmorph_core::fmt::Num(s)
        )));
    }
}

/// Runs a tween job.
pub fn tween(job: &TweenJob, report: &dyn Report) -> Result<Done, Error> {
    if !(job.matching.max_segment.is_finite() && job.matching.max_segment > 0.0) {
        return Err(Invalid::number(
            "the longest piece",
            job.matching.max_segment,
            "must be a positive number",
        )
        .into());
    }
    let (n, times) = job.timing()?;
    let mut keys: Vec<Drawing> = job
        .keys
        .iter()
        .map(|k| svg::read_svg_limited(k, job.max_pixels))
        .collect::<Result<_, _>>()?;
    warn_unsupported(&job.keys, &keys, report);
    fit_to_first(&job.keys, &mut keys, report);
    let mut tween = Tween::new(keys, times, job.eases.clone(), job.matching)?;
    if let Some((d, orient)) = &job.path {
        tween = tween.with_path(motion_path(d)?, *orient);
        if !job.path_ids.is_empty() {
            tween = tween.with_riders(&job.path_ids).ok_or_else(|| {
                Invalid::Combination(format!(
                    "--path-ids {}: no element or group of the keys has one of these ids",
                    job.path_ids.join(",")
                ))
            })?;
        }
    }
    let mut seq = job.sequence.clone();
    seq.count = n;
    seq.encoding = warpmorph_io::image::Encoding::png(job.background.is_none());
    write_frames(&seq, report, |k| {
        let d = tween.at(seq.time(k));
        Ok(Frame {
            image: render(&d, job.background),
            svg: seq.svg.then(|| svg::write_svg_on(&d, job.background)),
        })
    })
}

/// A picture of how two drawings pair for a tween.
#[derive(Clone, Debug)]
pub struct AlignJob {
    /// The first drawing.
    pub a: PathBuf,
    /// The second.
    pub b: PathBuf,
    /// How outlines are matched.
    pub matching: MatchOptions,
    /// The folder for `a.svg`, `b.svg` and `pair.png`.
    pub output: PathBuf,
    /// Largest canvas (width x height in user units) of either drawing.
    pub max_pixels: u64,
}

/// Runs an align job: writes the matched outlines as `a.svg` and `b.svg` and the picture as
/// `pair.png`.
pub fn align(job: &AlignJob) -> Result<Done, Error> {
    let (a, b) = (
        svg::read_svg_limited(&job.a, job.max_pixels)?,
        svg::read_svg_limited(&job.b, job.max_pixels)?,
    );
    let al = align_drawings(&a, &b, job.matching);
    let write_err =
        |p: &std::path::Path, e: &std::io::Error| warpmorph_io::image::ImageIoError::Write {
            file: warpmorph_core::fmt::display_name(p),
            reason: warpmorph_core::fmt::io_reason(e),
        };
    if job.output.exists() && !job.output.is_dir() {
        return Err(warpmorph_io::image::ImageIoError::Write {
            file: warpmorph_core::fmt::display_name(&job.output),
            reason: "it exists and is not a folder".into(),
        }
        .into());
    }
    std::fs::create_dir_all(&job.output).map_err(|e| write_err(&job.output, &e))?;
    for (name, d) in [("a.svg", &al.a), ("b.svg", &al.b)] {
        let p = job.output.join(name);
        warpmorph_io::atomic::write_atomic(&p, svg::write_svg(d).as_bytes())
            .map_err(|e| write_err(&p, &e))?;
    }
    warpmorph_io::image::save_png(
        &job.output.join("pair.png"),
        &render(&al.picture, Some([1.0, 1.0, 1.0, 1.0])),
        false,
    )?;
    Ok(Done { frames: 1 })
}
