//! `demo`: what warpmorph does, on samples built into the binary (nothing is read from disk):
//! the astronaut-to-cat morph (frames, GIF, contact sheet), a tween of the shape keys and a
//! deformer animation (the snake bent along its spine).

use super::{write_frames, Report};
use std::path::{Path, PathBuf};
use std::time::Instant;
use warpmorph_core::deform::{Chain, PolylineDeform};
use warpmorph_core::ease::Ease;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::map::Timed;
use warpmorph_core::morph::{Morph, MorphSettings};
use warpmorph_core::records::points::PointFile;
use warpmorph_io::animated::sheet::SheetSpec;
use warpmorph_io::sequence::{Frame, Sequence};
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::render::render;
use warpmorph_vector::svg::parse_svg;
use warpmorph_vector::tween::{MatchOptions, Tween};

static ASTRONAUT: &[u8] = include_bytes!("../../samples/astronaut.png");
static CAT: &[u8] = include_bytes!("../../samples/cat.png");
static ASTRONAUT_POINTS: &str = include_str!("../../samples/astronaut.txt");
static CAT_POINTS: &str = include_str!("../../samples/cat.txt");
static CIRCLE: &[u8] = include_bytes!("../../samples/keys/circle.svg");
static STAR: &[u8] = include_bytes!("../../samples/keys/star.svg");
static FRAME: &[u8] = include_bytes!("../../samples/keys/frame.svg");
static SNAKE: &[u8] = include_bytes!("../../samples/snake.svg");
static SPINE: &str = include_str!("../../samples/snake-spine.txt");
static SPINE_BENT: &str = include_str!("../../samples/snake-spine-bent.txt");

/// One part of the demo: what it is, what it wrote and how long it took.
#[derive(Clone, Debug)]
pub struct DemoPart {
    /// What was made.
    pub what: &'static str,
    /// The files and folders written.
    pub wrote: Vec<PathBuf>,
    /// Wall time, seconds.
    pub seconds: f64,
}

fn bad(e: impl std::fmt::Display) -> Error {
    Invalid::Combination(format!("the demo's built-in samples: {e}")).into()
}

fn sequence(count: usize, dir: PathBuf, gif: PathBuf, sheet: Option<PathBuf>) -> Sequence {
    let mut s = Sequence::new(count, dir, false);
    s.outputs.gif = Some(gif);
    s.outputs.sheet = sheet.map(SheetSpec::new);
    s
}

fn morph_part(out: &Path, report: &dyn Report) -> Result<DemoPart, Error> {
    let start = Instant::now();
    let a = image::load_from_memory(ASTRONAUT).map_err(bad)?.to_rgba8();
    let b = image::load_from_memory(CAT).map_err(bad)?.to_rgba8();
    let pa = PointFile::parse(ASTRONAUT_POINTS, "astronaut.txt").map_err(bad)?;
    let pb = PointFile::parse(CAT_POINTS, "cat.txt").map_err(bad)?;
    let morph =
        Morph::from_points(a, b, &pa.points, &pb.points, MorphSettings::default()).map_err(bad)?;
    let (dir, gif, sheet) = (
        out.join("morph"),
        out.join("morph.gif"),
        out.join("morph-sheet.png"),
    );
    let seq = sequence(30, dir.clone(), gif.clone(), Some(sheet.clone()));
    write_frames(&seq, report, |k| Ok(morph.at(seq.time(k))?.into()))?;
    Ok(DemoPart {
        what: "the astronaut morphed into the cat (30 frames of 512x512)",
        wrote: vec![dir, gif, sheet],
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn tween_part(out: &Path, report: &dyn Report) -> Result<DemoPart, Error> {
    let start = Instant::now();
    let keys = [
        ("circle.svg", CIRCLE),
        ("star.svg", STAR),
        ("frame.svg", FRAME),
    ]
    .iter()
    .map(|(name, data)| parse_svg(data, name, u32::MAX as u64))
    .collect::<Result<Vec<_>, _>>()
    .map_err(bad)?;
    let n = 41;
    let tween = Tween::new(
        keys,
        vec![0.0, 0.5, 1.0],
        vec![Ease::Smooth],
        MatchOptions::default(),
    )
    .map_err(bad)?;
    let (dir, gif) = (out.join("tween"), out.join("tween.gif"));
    let seq = sequence(n, dir.clone(), gif.clone(), None);
    let white = Some([1.0, 1.0, 1.0, 1.0]);
    write_frames(&seq, report, |k| {
        Ok(Frame::from(render(&tween.at(seq.time(k)), white)))
    })?;
    Ok(DemoPart {
        what: "a tween of the shape keys: circle, star, frame (41 frames)",
        wrote: vec![dir, gif],
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn deform_part(out: &Path, report: &dyn Report) -> Result<DemoPart, Error> {
    let start = Instant::now();
    let snake = parse_svg(SNAKE, "snake.svg", u32::MAX as u64).map_err(bad)?;
    let rest = PointFile::parse(SPINE, "snake-spine.txt").map_err(bad)?;
    let bent = PointFile::parse(SPINE_BENT, "snake-spine-bent.txt").map_err(bad)?;
    let chain = Chain::new().with(PolylineDeform::new(rest.points, bent.points).map_err(bad)?);
    let (dir, gif) = (out.join("deform"), out.join("deform.gif"));
    let seq = sequence(30, dir.clone(), gif.clone(), None);
    let paper = Some([
        0xf4 as f32 / 255.0,
        0xef as f32 / 255.0,
        0xe1 as f32 / 255.0,
        1.0,
    ]);
    write_frames(&seq, report, |k| {
        let t = Ease::Smooth.apply(seq.time(k));
        let d = deform_drawing(&snake, &chain.at(t), 0.25).map_err(bad)?;
        Ok(Frame::from(render(&d, paper)))
    })?;
    Ok(DemoPart {
        what: "a polyline deformation: the snake bent along its spine (30 frames)",
        wrote: vec![dir, gif],
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Renders the demo into `out` (created if missing), the parts one after another; `done` is
/// told of each part as it finishes.
pub fn demo(
    out: &Path,
    report: &dyn Report,
    done: &mut dyn FnMut(&DemoPart),
) -> Result<Vec<DemoPart>, Error> {
    std::fs::create_dir_all(out).map_err(|e| warpmorph_io::image::ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(out),
        reason: warpmorph_core::fmt::io_reason(&e),
    })?;
    let mut parts = Vec::new();
    for part in [morph_part, tween_part, deform_part] {
        let p = part(out, report)?;
        done(&p);
        parts.push(p);
    }
    Ok(parts)
}
