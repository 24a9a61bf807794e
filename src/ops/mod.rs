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
mod keymorph;
mod morph;
mod overlay;
mod rubber;
mod simulate;
pub mod suggest;
mod tween;
mod warp;

pub use animate::{animate, check_scene, scene_dot, write_text, AnimateJob, SceneOutput};
pub use deform::{deform, DeformJob, DeformerSpec, FfdSpec};
pub use demo::demo;
pub use diff::{diff, Compared, DiffJob};
pub use encode::{encode, EncodeJob};
pub use grid::write_grid;
pub use keymorph::{key_morph, KeyMorphJob};
pub use morph::{morph, MorphJob};
pub use overlay::{overlay, OverlayJob};
pub use rubber::{rubber, RubberJob};
pub use simulate::{simulate, SimOutput, SimulateJob};
pub use tween::{align, tween, AlignJob, TweenJob};
pub use warp::{warp, WarpJob};
pub use warpmorph_core::method::{Inputs, Method, MethodOptions};
pub use warpmorph_core::report::{Report, Silent};
pub use warpmorph_io::image::Loaded;
pub use warpmorph_io::inputs::{Correspond, Resize};
pub(crate) use warpmorph_io::sequence::Frame as SeqFrame;

use std::path::PathBuf;
use warpmorph_core::ease::Ease;
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_io::image::{Encoding, Format};
use warpmorph_io::sequence::{Sequence, Written};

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
                let format = warpmorph_io::image::format_for(path, *quality).ok_or_else(|| {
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
        Output::Frames { sequence, .. } => warpmorph_io::sequence::prepare::<Error>(sequence),
    }
}

fn check_image_path(path: &std::path::Path) -> Result<(), Error> {
    warpmorph_io::atomic::check_writable(path).map_err(|e| {
        warpmorph_io::image::ImageIoError::Write {
            file: warpmorph_core::fmt::display_name(path),
            reason: warpmorph_core::fmt::io_reason(&e),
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
    frame_at: impl Fn(f64) -> Result<warpmorph_io::sequence::Frame, Error> + Sync,
) -> Result<Done, Error> {
    match output {
        Output::Image { path, t, .. } => {
            let frame = frame_at(*t)?;
            match frame.svg {
                Some(text) if is_svg(path) => {
                    warpmorph_io::atomic::write_atomic(path, text.as_bytes()).map_err(|e| {
                        warpmorph_io::image::ImageIoError::Write {
                            file: warpmorph_core::fmt::display_name(path),
                            reason: warpmorph_core::fmt::io_reason(&e),
                        }
                    })?
                }
                _ => warpmorph_io::image::save(path, &frame.image, encoding)?,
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

/// The body of an image for a mesh: its alpha channel when it has one, and the mesh size
/// asked for, else the one that gives about `vertices` vertices over the frame.
pub(crate) fn image_body(
    img: &Loaded,
    mesh_size: Option<f64>,
    vertices: f64,
) -> (Option<Vec<u8>>, f64) {
    let (w, h) = img.image.dimensions();
    let alpha = img
        .has_alpha
        .then(|| img.image.pixels().map(|p| p[3]).collect());
    let size = mesh_size.unwrap_or_else(|| ((w as f64 * h as f64) / vertices).sqrt().max(1.0));
    (alpha, size)
}

/// Writes an operation on a drawing from `drawing_at(t)`: an SVG target gets the drawing's SVG,
/// other images and frames its rendering on `background` (with SVG files beside the frames
/// when the sequence asks for them).
pub(crate) fn emit_drawings(
    output: &Output,
    background: Option<warpmorph_vector::Rgba>,
    report: &dyn Report,
    drawing_at: impl Fn(f64) -> Result<warpmorph_vector::Drawing, Error> + Sync,
) -> Result<Done, Error> {
    let svg_file = matches!(output, Output::Image { path, .. } if is_svg(path));
    let encoding = if svg_file {
        Encoding::png(true)
    } else {
        output.encoding(background.is_none())?
    };
    let sidecars = svg_file || matches!(output, Output::Frames { sequence, .. } if sequence.svg);
    emit(output, encoding, report, |t| {
        let d = drawing_at(t)?;
        Ok(SeqFrame {
            image: if svg_file {
                image::RgbaImage::new(1, 1)
            } else {
                warpmorph_vector::render(&d, background)
            },
            svg: sidecars.then(|| warpmorph_vector::svg::write_svg_on(&d, background)),
        })
    })
}

/// Writes a sequence, telling `report` of progress and of stale frames.
pub(crate) fn write_frames(
    seq: &Sequence,
    report: &dyn Report,
    render: impl Fn(usize) -> Result<warpmorph_io::sequence::Frame, Error> + Sync,
) -> Result<Done, Error> {
    let total = seq.written();
    let written: Written =
        warpmorph_io::sequence::write(seq, render, &|done| report.progress(done, total))?;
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
