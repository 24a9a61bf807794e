//! Whole operations, files in and files out, as the command line runs them: each subcommand
//! maps its flags to one job of this module and calls it. Jobs check everything they can before
//! the first pixel is drawn or the first file is written, report warnings and progress through
//! a [`Report`] (the library prints nothing), and fail with one-line [`Error`]s.

mod animate;
mod deform;
mod demo;
mod diff;
mod encode;
pub mod flow;
mod grid;
mod inputs;
mod keymorph;
pub mod keys;
mod morph;
mod overlay;
mod rubber;
mod simulate;
pub mod suggest;
mod tween;
mod warp;

pub use animate::{
    animate, check_scene, load_scene, scene_dot, write_text, AnimateJob, LoadedScene, SceneOutput,
    SceneSummary,
};
pub use deform::{deform, DeformJob, DeformerSpec, FfdSpec};
pub use demo::{demo, DemoPart};
pub use diff::{diff, Compared, DiffJob};
pub use encode::{encode, EncodeJob};
pub use grid::write_grid;
pub use inputs::{load_pair, resize_premultiplied, Correspond, Loaded, Pair, Resize};
pub use keymorph::{key_morph, KeyMorphJob};
pub use morph::{morph, MorphJob};
pub use overlay::{overlay, OverlayJob};
pub use rubber::{rubber, RubberJob};
pub use simulate::{simulate, SimulateJob};
pub use tween::{align, tween, AlignJob, TweenJob};
pub(crate) use warp::grid_on_border;
pub use warp::{warp, WarpJob};

use crate::ease::Ease;
use crate::error::{Error, Invalid, Warning};
use crate::io::image::{Encoding, Format};
use crate::io::sequence::{Sequence, Written};
use crate::warp::mls::MlsKind;
use crate::warp::Scattered;
use std::path::PathBuf;

/// Where an operation's warnings and progress go.
pub trait Report: Sync {
    /// Something the user should know (the operation goes on).
    fn warn(&self, warning: &Warning);
    /// `done` of `total` frames are written.
    fn progress(&self, done: usize, total: usize) {
        let _ = (done, total);
    }
}

/// A report that drops everything.
pub struct Silent;

impl Report for Silent {
    fn warn(&self, _: &Warning) {}
}

/// A report that keeps the warnings (for tests and callers that show them later).
#[derive(Default)]
pub struct Collect(pub std::sync::Mutex<Vec<Warning>>);

impl Report for Collect {
    fn warn(&self, w: &Warning) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(w.clone());
    }
}

/// What kind of correspondence files a job was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inputs {
    /// Two point files.
    Points,
    /// Two control-grid files.
    Grids,
    /// Two line files.
    Lines,
    /// None: optical flow.
    Flow,
}

/// How correspondences move the pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Delaunay triangles of the points, each warped affinely (seam-free, exact at the points).
    Triangles,
    /// A spline (Catmull-Rom) through a control grid: a smooth field (grid files, not points).
    Mesh,
    /// Thin-plate spline through the points: the smoothest interpolating field.
    Tps,
    /// Moving least squares, local affine maps.
    MlsAffine,
    /// Moving least squares, local similarities.
    MlsSimilarity,
    /// Moving least squares, local rotations (as rigid as possible).
    MlsRigid,
    /// Beier–Neely feature lines (line files, not points).
    Lines,
}

/// The settings of the smooth-field methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MethodOptions {
    /// Thin-plate smoothing λ (0 interpolates).
    pub smooth: f64,
    /// Moving-least-squares weight exponent α.
    pub alpha: f64,
    /// Node spacing of the drawn field, in pixels (default per method).
    pub step: Option<usize>,
    /// The weights of feature lines.
    pub lines: crate::warp::lines::LineParams,
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            smooth: 0.0,
            alpha: 1.0,
            step: None,
            lines: crate::warp::lines::LineParams::default(),
        }
    }
}

impl Method {
    /// Every method's name, as the command line and scene scripts write it.
    pub const NAMES: [&'static str; 7] = [
        "triangles",
        "mesh",
        "tps",
        "mls-affine",
        "mls-similarity",
        "mls-rigid",
        "lines",
    ];

    /// The method named `s` (one of [`Method::NAMES`]).
    pub fn parse(s: &str) -> Option<Method> {
        let all = [
            Method::Triangles,
            Method::Mesh,
            Method::Tps,
            Method::MlsAffine,
            Method::MlsSimilarity,
            Method::MlsRigid,
            Method::Lines,
        ];
        Method::NAMES.iter().position(|n| *n == s).map(|i| all[i])
    }

    /// The method to use: the one asked for (checked against the inputs), else triangles for
    /// points and mesh for grids. This one resolver serves every operation.
    pub fn resolve(asked: Option<Method>, inputs: Inputs) -> Result<Method, Invalid> {
        if inputs == Inputs::Flow {
            return match asked {
                None => Ok(Method::Triangles),
                Some(_) => Err(Invalid::Method(
                    "--auto finds its own correspondence by optical flow; --method does not apply",
                )),
            };
        }
        let m = asked.unwrap_or(match inputs {
            Inputs::Flow => Method::Triangles,
            Inputs::Grids => Method::Mesh,
            Inputs::Lines => Method::Lines,
            Inputs::Points => Method::Triangles,
        });
        let wants = match m {
            Method::Mesh => Inputs::Grids,
            Method::Lines => Inputs::Lines,
            _ => Inputs::Points,
        };
        if wants != inputs {
            return Err(Invalid::Method(match (inputs, wants) {
                (Inputs::Grids, _) => {
                    "grid files go with the mesh method; the other methods read point files"
                }
                (Inputs::Lines, _) => "line files go with --method lines",
                (_, Inputs::Grids) => {
                    "the mesh method reads control grids: give two grid files (see `warpmorph grid`)"
                }
                _ => "--method lines reads line files: give two line files (x1 y1 x2 y2 a line)",
            }));
        }
        Ok(m)
    }

    /// The scattered-point interpolation of a tps or mls method, with its options checked.
    pub fn scattered(self, o: &MethodOptions) -> Result<Option<Scattered>, Invalid> {
        if !(o.smooth.is_finite() && o.smooth >= 0.0) {
            return Err(Invalid::number(
                "smoothing",
                o.smooth,
                "must be a number >= 0",
            ));
        }
        if !(o.alpha.is_finite() && o.alpha > 0.0) {
            return Err(Invalid::number("alpha", o.alpha, "must be a number > 0"));
        }
        let mls = |kind| Scattered::Mls {
            kind,
            alpha: o.alpha,
        };
        Ok(match self {
            Method::Tps => Some(Scattered::Tps { smooth: o.smooth }),
            Method::MlsAffine => Some(mls(MlsKind::Affine)),
            Method::MlsSimilarity => Some(mls(MlsKind::Similarity)),
            Method::MlsRigid => Some(mls(MlsKind::Rigid)),
            Method::Triangles | Method::Mesh | Method::Lines => None,
        })
    }
}

/// Where an operation's picture goes: one image file, or a frame sequence with the ease of its
/// time.
#[derive(Clone, Debug)]
pub enum Output {
    /// One image (PNG or JPEG by its extension); `t` the time of the frame, where it animates.
    Image {
        /// The file.
        path: PathBuf,
        /// The time of the frame, in [0, 1] (1: the whole deformation).
        t: f64,
        /// JPEG quality.
        quality: u8,
        /// What alpha is flattened onto in a JPEG.
        background: [u8; 3],
    },
    /// A frame sequence.
    Frames {
        /// The sequence (its encoding's alpha is decided by the operation).
        sequence: Sequence,
        /// How time runs over the frames.
        ease: Ease,
    },
}

impl Output {
    /// One PNG (or JPEG, by extension) at `path` of the whole operation (t = 1).
    pub fn image(path: impl Into<PathBuf>) -> Output {
        Output::Image {
            path: path.into(),
            t: 1.0,
            quality: 90,
            background: [255, 255, 255],
        }
    }

    /// The encoding of an image output, alpha kept when `alpha`; an extension that names no
    /// raster format is refused (`.svg` too: an operation that writes SVG handles it first).
    pub(crate) fn encoding(&self, alpha: bool) -> Result<Encoding, Invalid> {
        match self {
            Output::Image {
                path,
                quality,
                background,
                ..
            } if !is_svg(path) => {
                let format = crate::io::image::format_for(path, *quality).ok_or_else(|| {
                    Invalid::Combination(format!(
                        "{}: cannot write images in this format; name a .png or .jpg file",
                        path.display()
                    ))
                })?;
                Ok(Encoding {
                    format,
                    alpha: alpha && format == Format::Png,
                    background: *background,
                })
            }
            Output::Image { path, .. } => Err(Invalid::Combination(format!(
                "{}: only an SVG drawing can be written as SVG; name a .png or .jpg file",
                path.display()
            ))),
            Output::Frames { .. } => Ok(Encoding::png(alpha)),
        }
    }
}

/// What a finished operation wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Done {
    /// Frames written (1 for a single image).
    pub frames: usize,
}

/// Checks, before any work, that the output can be written: an image's file (its format known
/// by its extension, SVG only when `svg_ok`, and its folder taking a new file), or a sequence's
/// settings, folder and GIF.
pub(crate) fn check_output(output: &Output, svg_ok: bool) -> Result<(), Error> {
    match output {
        Output::Image { path, .. } if is_svg(path) && svg_ok => check_image_path(path),
        Output::Image { path, .. } => {
            output.encoding(false)?;
            check_image_path(path)
        }
        Output::Frames { sequence, .. } => crate::io::sequence::prepare::<Error>(sequence),
    }
}

fn check_image_path(path: &std::path::Path) -> Result<(), Error> {
    crate::io::atomic::check_writable(path).map_err(|e| {
        crate::io::image::ImageIoError::Write {
            file: crate::io::display_name(path),
            reason: crate::io::io_reason(&e),
        }
        .into()
    })
}

fn is_svg(p: &std::path::Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

/// Writes an operation's output from `frame_at(t)`: one image at the output's time (an SVG file
/// when its name ends in `.svg` and the frame carries SVG), or the sequence's frames at their
/// eased times, encoded as `encoding` says.
pub(crate) fn emit(
    output: &Output,
    encoding: Encoding,
    report: &dyn Report,
    frame_at: impl Fn(f64) -> Result<crate::io::sequence::Frame, Error> + Sync,
) -> Result<Done, Error> {
    match output {
        Output::Image { path, t, .. } => {
            let frame = frame_at(*t)?;
            match frame.svg {
                Some(text) if is_svg(path) => {
                    crate::io::atomic::write_atomic(path, text.as_bytes()).map_err(|e| {
                        crate::io::image::ImageIoError::Write {
                            file: crate::io::display_name(path),
                            reason: crate::io::io_reason(&e),
                        }
                    })?
                }
                _ => crate::io::image::save(path, &frame.image, encoding)?,
            }
            Ok(Done { frames: 1 })
        }
        Output::Frames { sequence, ease } => {
            let mut seq = sequence.clone();
            seq.encoding = encoding;
            write_frames(&seq, report, |k| frame_at(ease.apply(seq.time(k))))
        }
    }
}

/// Writes a sequence, telling `report` of progress and of stale frames.
pub(crate) fn write_frames(
    seq: &Sequence,
    report: &dyn Report,
    render: impl Fn(usize) -> Result<crate::io::sequence::Frame, Error> + Sync,
) -> Result<Done, Error> {
    let total = seq.written();
    let written: Written =
        crate::io::sequence::write(seq, render, &|done| report.progress(done, total))?;
    if written.stale > 0 {
        report.warn(&Warning::StaleFrames {
            dir: seq.dir.display().to_string(),
            count: written.stale,
            first: written.first_stale.unwrap_or_default(),
            frames: seq.count,
        });
    }
    Ok(Done {
        frames: written.frames,
    })
}
