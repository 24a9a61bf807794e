//! Scenes from script files: render (`animate`), show the graph (`graph`), validate (`check`).

use super::{write_frames, Done, Report};
use std::path::{Path, PathBuf};
use warpmorph_anim::scene::Kind;
use warpmorph_anim::{compile_file, Compiled, Renderer, SceneGraph};
use warpmorph_core::error::{Error, Invalid};
use warpmorph_io::sequence::{Frame, Sequence};

/// Where an animation goes.
#[derive(Clone, Debug)]
pub enum SceneOutput {
    /// A sequence of frames (its `count` is set from the scene; a slice, a GIF, SVG side-cars).
    Frames(Sequence),
    /// One frame, as PNG (or SVG when the name ends in `.svg`).
    One {
        /// The frame number.
        frame: usize,
        /// The file.
        path: PathBuf,
    },
}

/// A scene to render.
#[derive(Clone, Debug)]
pub struct AnimateJob {
    /// The script.
    pub script: PathBuf,
    /// Where the frames go.
    pub output: SceneOutput,
    /// Output scale (0.5 for half-size previews).
    pub scale: f64,
    /// Evaluate static nodes once per render (off only to measure the cache).
    pub cache: bool,
    /// Where simulations keep checkpoints (every 24 frames), so that a slice starts from the
    /// nearest one at or before it.
    pub checkpoints: Option<PathBuf>,
}

/// A compiled scene with its graph.
pub struct LoadedScene {
    /// The compiled script.
    pub compiled: Compiled,
    /// Its graph.
    pub graph: SceneGraph,
}

/// Compiles a script and builds its graph; warnings go to `report`.
pub fn load_scene(script: &Path, report: &dyn Report) -> Result<LoadedScene, Error> {
    let compiled = compile_file(script)?;
    for w in &compiled.warnings {
        report.warn(&warpmorph_core::error::Warning::Note(format!(
            "{w} (not drawn)"
        )));
    }
    let graph = SceneGraph::build(&compiled.scene, &compiled.lines);
    Ok(LoadedScene { compiled, graph })
}

/// What `check` reports.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSummary {
    /// Canvas size.
    pub size: (u32, u32),
    /// Frames.
    pub frames: usize,
    /// Objects (shapes, images, groups).
    pub objects: usize,
    /// Commands after expansion.
    pub commands: usize,
    /// Graph nodes, and how many depend on time.
    pub nodes: (usize, usize),
}

/// Parses and validates a script (files read, keys resolved, cycles refused); renders nothing.
pub fn check_scene(script: &Path, report: &dyn Report) -> Result<SceneSummary, Error> {
    let s = load_scene(script, report)?;
    let g = &s.graph.graph;
    Ok(SceneSummary {
        size: (s.compiled.scene.width, s.compiled.scene.height),
        frames: s.compiled.scene.frames,
        objects: s.compiled.scene.objects.len(),
        commands: s.compiled.commands,
        nodes: (
            g.node_count(),
            g.node_indices().filter(|&v| g[v].timed).count(),
        ),
    })
}

/// The scene's graph in Graphviz DOT.
pub fn scene_dot(script: &Path, report: &dyn Report) -> Result<String, Error> {
    Ok(load_scene(script, report)?.graph.dot())
}

/// Renders a scene.
pub fn animate(job: &AnimateJob, report: &dyn Report) -> Result<Done, Error> {
    if !(job.scale > 0.0 && job.scale <= 4.0) {
        return Err(Invalid::number("the scale", job.scale, "must lie in (0, 4]").into());
    }
    let s = load_scene(&job.script, report)?;
    let scene = &s.compiled.scene;
    let n = scene.frames;
    let raster: Vec<&str> = scene
        .objects
        .iter()
        .filter(|o| matches!(o.kind, Kind::Image { .. }))
        .map(|o| o.name.as_str())
        .collect();
    if let Some(dir) = &job.checkpoints {
        scene.use_checkpoints(dir, s.compiled.sources.fingerprint());
    }
    let r = Renderer::new(scene, &s.graph, job.scale, job.cache);
    match &job.output {
        SceneOutput::One { frame, path } => {
            if *frame >= n {
                return Err(Invalid::Combination(format!(
                    "--at {frame}: the scene has frames 0..{}",
                    n - 1
                ))
                .into());
            }
            let svg = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
            if svg {
                if let Some(name) = raster.first() {
                    return Err(Invalid::Combination(format!(
                        "{}: the scene draws the image '{name}', so its frames cannot be SVG; name a .png file",
                        path.display()
                    ))
                    .into());
                }
                warpmorph_io::atomic::check_writable(path).map_err(|e| write_error(path, &e))?;
                warpmorph_io::atomic::write_atomic(path, r.svg(*frame)?.as_bytes())
                    .map_err(|e| write_error(path, &e))?;
            } else {
                let out = super::Output::image(path.clone());
                super::check_output(&out, false)?;
                let enc = out.encoding(scene.background.is_none())?;
                warpmorph_io::image::save(path, &r.frame(*frame)?, enc)?;
            }
            Ok(Done { frames: 1 })
        }
        SceneOutput::Frames(seq) => {
            let mut seq = seq.clone();
            seq.count = n;
            seq.fps = scene.fps;
            seq.encoding = warpmorph_io::image::Encoding::png(scene.background.is_none());
            if let Some(sl) = &seq.slice {
                if *sl.end() >= n || sl.start() > sl.end() {
                    return Err(Invalid::Combination(format!(
                        "--slice {}..{}: the scene has frames 0..{}",
                        sl.start(),
                        sl.end(),
                        n - 1
                    ))
                    .into());
                }
            }
            if seq.svg {
                if let Some(name) = raster.first() {
                    return Err(Invalid::Combination(format!(
                        "--svg: the scene draws the image '{name}', so its frames cannot be SVG"
                    ))
                    .into());
                }
            }
            warpmorph_io::sequence::prepare::<Error>(&seq)?;
            let want_svg = seq.svg;
            write_frames(&seq, report, |k| {
                let d = r.drawing(k)?;
                Ok(Frame {
                    image: warpmorph_vector::render::render(&d, scene.background),
                    svg: want_svg
                        .then(|| warpmorph_vector::svg::write_svg_on(&d, scene.background)),
                })
            })
        }
    }
}

/// Writes `text` to `path` atomically (a DOT graph, a report).
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    warpmorph_io::atomic::write_atomic(path, text.as_bytes())
        .map_err(|e| write_error(path, &e).into())
}

fn write_error(path: &Path, e: &std::io::Error) -> warpmorph_io::image::ImageIoError {
    warpmorph_io::image::ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason: warpmorph_core::fmt::io_reason(e),
    }
}
