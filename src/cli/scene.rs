//! `warpmorph animate`, `warpmorph graph` and `warpmorph check`: scene scripts.

use super::{run_job, Common};
use crate::ops::{animate, check_scene, scene_dot, AnimateJob, SceneOutput};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_io::sequence::Sequence;

/// Render a scene script (.wm) to PNG frames.
///
/// A script says where things are at which frame and how they change: `canvas W H`, `frames N`,
/// objects (`shape`, `image`, `group … { … }`), tracks (`set`, `change`, `move`, `drive`), the
/// library's operations as nodes (`key` shapes, `morph` of an image, the deformers `lattice`,
/// `ffd`, `bend` and `pull` with their own keys) and programming (`let`, `repeat`, `def`/`use`,
/// `include`). README.md describes the language.
/// Frames are numbered 0..N-1; each is a pure function of its number, so a --slice is
/// byte-identical to the same frames of a full render.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph animate samples/scenes/ball.wm --out frames/\n  warpmorph animate samples/scenes/panel.wm --out frames/ --gif panel.gif\n  warpmorph animate scene.wm --out frames/ --gif scene.gif\n  warpmorph animate scene.wm --at 42 -o frame42.png --scale 0.5\n  warpmorph animate scene.wm --slice 30..59 --out part/"
)]
pub struct SceneArgs {
    /// The scene script.
    pub script: PathBuf,
    /// Folder of the frames (frame_0000.png, …; created if missing).
    #[arg(
        long,
        value_name = "DIR",
        default_value = "frames",
        conflicts_with = "at"
    )]
    pub out: PathBuf,
    /// Render one frame only (a frame number), to -o.
    #[arg(long, value_name = "FRAME", requires = "output")]
    pub at: Option<usize>,
    /// The file of --at's frame (.png, .jpg, or .svg for vector scenes).
    #[arg(short = 'o', long = "output", value_name = "FILE", requires = "at")]
    pub output: Option<PathBuf>,
    /// Scale of the output (0.5 for quick half-size previews), in (0, 4].
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub scale: f64,
    /// Render only frames A..B (inclusive), named and made exactly as in a full render.
    #[arg(long, value_name = "A..B", value_parser = super::parse_slice, conflicts_with = "at")]
    pub slice: Option<std::ops::RangeInclusive<usize>>,
    /// Remove the folder's frame_* files before writing (not with --slice).
    #[arg(long, conflicts_with_all = ["slice", "at"])]
    pub clean: bool,
    /// Also write an animated GIF of the frames written (at the scene's fps).
    #[arg(long, value_name = "FILE", conflicts_with = "at")]
    pub gif: Option<PathBuf>,
    #[command(flatten)]
    pub animated: super::AnimatedArgs,
    /// Also write each frame as SVG (scenes without images).
    #[arg(long, conflicts_with = "at")]
    pub svg: bool,
    /// Evaluate every node on every frame (to measure what the cache of static nodes saves).
    #[arg(long)]
    pub no_cache: bool,
    /// Folder where simulations keep checkpoints (every 24 frames; created if missing): a
    /// --slice then starts from the nearest one at or before it instead of frame 0 (the
    /// frames are the same bytes either way).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph animate`.
pub fn run(args: SceneArgs) -> anyhow::Result<ExitCode> {
    let output = match (args.at, &args.output) {
        (Some(frame), Some(path)) => SceneOutput::One {
            frame,
            path: path.clone(),
        },
        _ => {
            let mut s = Sequence::new(0, args.out.clone(), false);
            s.slice = args.slice.clone();
            s.clean = args.clean;
            args.animated.apply(&mut s, args.gif.clone());
            s.svg = args.svg;
            SceneOutput::Frames(s)
        }
    };
    let job = AnimateJob {
        script: args.script.clone(),
        output,
        scale: args.scale,
        cache: !args.no_cache,
        checkpoints: args.cache.clone(),
    };
    run_job(&args.common, "rendering", |r| animate(&job, r))?;
    Ok(ExitCode::SUCCESS)
}

/// Print a scene's compiled graph in Graphviz DOT.
///
/// Nodes are the scene's operators: sources (primitives, SVG and image files), transforms
/// (an object's tracks after its parent's), paints, draws, groups (containers) and the
/// compositor; each names its kind, its object, its source line and whether it depends on time
/// (timed nodes are filled). Static nodes are evaluated once per render. `dot -Tpng scene.dot -o
/// scene.png` draws it (Graphviz).
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph graph samples/scenes/face.wm -o face.dot\n  warpmorph graph scene.wm | dot -Tsvg -o scene.svg"
)]
pub struct GraphArgs {
    /// The scene script.
    pub script: PathBuf,
    /// Write the DOT here instead of standard output.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `warpmorph graph`.
pub fn run_graph(args: GraphArgs) -> anyhow::Result<ExitCode> {
    let term = super::Terminal::new(true, "");
    let dot = scene_dot(&args.script, &term).map_err(super::explain)?;
    match &args.output {
        Some(p) => crate::ops::write_text(p, &dot).map_err(super::explain)?,
        None => print!("{dot}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// Parse and validate a scene script; render nothing.
///
/// Reads every file the script names, resolves every track's keys (conflicts refused, naming
/// both lines), checks frames against `frames` and drives for reference cycles, and reports the
/// scene's size, objects, commands and graph nodes.
#[derive(Args, Debug)]
#[command(after_help = "Example:\n  warpmorph check samples/scenes/face.wm")]
pub struct CheckArgs {
    /// The scene script.
    pub script: PathBuf,
}

/// Runs `warpmorph check`.
pub fn run_check(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let term = super::Terminal::new(true, "");
    let s = check_scene(&args.script, &term).map_err(super::explain)?;
    println!(
        "{}: ok: {}x{}, {} frames, {} objects, {} commands, {} graph nodes ({} depend on time)",
        args.script.display(),
        s.size.0,
        s.size.1,
        s.frames,
        s.objects,
        s.commands,
        s.nodes.0,
        s.nodes.1
    );
    Ok(ExitCode::SUCCESS)
}
