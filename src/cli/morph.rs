//! `warpmorph morph`.

use super::{print_warnings, with_threads, Common, MethodArgs, SamplingArgs};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::ease::Ease;
use warpmorph::io::frames::{write_sequence, SequenceOutput};
use warpmorph::job::{check_scattered, grid_inputs, morph_inputs, PointOptions};
use warpmorph::morph::{Morph, MorphMap, MorphSettings};
use warpmorph::raster::BlendSpace;

/// Morph image A into image B: a PNG frame sequence (or one frame with --at).
///
/// Frame k of N is at t = k/(N-1): the points move to P(t) = (1-b(t))·Pa + b(t)·Pb, both images
/// are warped onto P(t) through one Delaunay triangulation of the mean points, and mixed as
/// (1-d(t))·A' + d(t)·B'. Frame 0 is A and frame N-1 is B, byte for byte. Frames are written as
/// DIR/frame_0000.png, frame_0001.png, ... each atomically.
///
/// Eases: linear, smooth (3v²(1-v)+v³), ease-in, ease-out, ease-in-out, cubic-bezier(x1,y1,x2,y2).
#[derive(Args, Debug)]
#[command(
    after_help = "Example:\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt --frames 30 --out frames/"
)]
pub struct MorphArgs {
    /// Image A (t = 0).
    pub a: PathBuf,
    /// Image B (t = 1), of A's size unless --resize.
    pub b: PathBuf,
    /// Feature points in A.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b"])]
    pub points_a: Option<PathBuf>,
    /// The same features in B, in the same order.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b"])]
    pub points_b: Option<PathBuf>,
    /// Control grid over A (method mesh).
    #[arg(long, value_name = "FILE", requires = "grid_b", conflicts_with_all = ["points_a", "points_b"])]
    pub grid_a: Option<PathBuf>,
    /// The same grid over B (method mesh).
    #[arg(long, value_name = "FILE", requires = "grid_a")]
    pub grid_b: Option<PathBuf>,
    /// Number of frames, both ends included (at least 2).
    #[arg(long, short = 'n', default_value_t = 30, value_parser = clap::value_parser!(u32).range(2..))]
    pub frames: u32,
    /// Folder for the frames (created if missing).
    #[arg(
        long,
        value_name = "DIR",
        default_value = "frames",
        conflicts_with = "at"
    )]
    pub out: PathBuf,
    /// Render only the frame at time T in [0, 1] into the file given by -o.
    #[arg(long, value_name = "T", requires = "output")]
    pub at: Option<f64>,
    /// Output file of --at.
    #[arg(short = 'o', long = "output", value_name = "FILE", requires = "at")]
    pub output: Option<PathBuf>,
    /// Warp curve b(t): how the points move.
    #[arg(long, default_value = "linear", value_name = "EASE")]
    pub warp_ease: Ease,
    /// Dissolve curve d(t): how the colours mix.
    #[arg(long, default_value = "linear", value_name = "EASE")]
    pub dissolve_ease: Ease,
    /// Mix the colours in linear light instead of sRGB.
    #[arg(long)]
    pub linear: bool,
    /// Scale B (and its points) to A's size when the sizes differ.
    #[arg(long)]
    pub resize: bool,
    /// Also write an animated GIF of the sequence.
    #[arg(long, value_name = "FILE", conflicts_with = "at")]
    pub gif: Option<PathBuf>,
    /// Frame rate of the GIF.
    #[arg(long, default_value_t = 25.0, value_name = "FPS")]
    pub fps: f64,
    #[command(flatten)]
    pub method: MethodArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph morph`.
pub fn run(args: MorphArgs) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.at {
        if !(0.0..=1.0).contains(&t) {
            anyhow::bail!("--at {t}: the time must lie in [0, 1]");
        }
    }
    if !(args.fps.is_finite() && args.fps > 0.0) {
        anyhow::bail!("--fps {}: must be a positive number", args.fps);
    }
    let method = args.method.method(args.grid_a.is_some())?;
    let edge_alpha = args.sampling.edge == warpmorph::raster::EdgeMode::Transparent;
    let (a, b, map, alpha) = if let (Some(ga), Some(gb)) = (&args.grid_a, &args.grid_b) {
        let g = grid_inputs(&args.a, Some(&args.b), ga, gb, args.resize)?;
        print_warnings(&g.warnings);
        let b = g.b.expect("two images");
        let alpha = g.a.has_alpha || b.has_alpha || !g.covers || edge_alpha;
        (g.a, b, MorphMap::Mesh(g.mesh), alpha)
    } else {
        let (pa, pb) = (
            args.points_a.as_ref().unwrap(),
            args.points_b.as_ref().unwrap(),
        );
        let inputs = morph_inputs(
            &args.a,
            &args.b,
            pa,
            pb,
            PointOptions {
                border: !args.sampling.no_border,
                resize: args.resize,
            },
        )?;
        let in_alpha = inputs.a.has_alpha || inputs.b.has_alpha || edge_alpha;
        match args.method.scattered(method) {
            Some(scattered) => {
                check_scattered(&inputs.points, scattered)?;
                let map = MorphMap::Scattered {
                    a: inputs.points.a.clone(),
                    b: inputs.points.b.clone(),
                    method: scattered,
                    grid_step: args.method.grid_step(method),
                };
                (inputs.a, inputs.b, map, in_alpha)
            }
            None => {
                print_warnings(&inputs.warnings);
                let alpha = in_alpha || args.sampling.no_border;
                (inputs.a, inputs.b, MorphMap::Mesh(inputs.mesh), alpha)
            }
        }
    };
    let settings = MorphSettings {
        warp_ease: args.warp_ease,
        dissolve_ease: args.dissolve_ease,
        sampling: args.sampling.sampling(),
        blend: if args.linear {
            BlendSpace::Linear
        } else {
            BlendSpace::Srgb
        },
    };
    let morph = Morph::with_map(&a.image, &b.image, alpha, map, settings)?;

    if let (Some(t), Some(out)) = (args.at, &args.output) {
        let frame = with_threads(args.common.threads, || morph.frame_at(t))?;
        warpmorph::io::image::save_png(out, &frame, alpha)?;
        return Ok(ExitCode::SUCCESS);
    }

    let n = args.frames as usize;
    let bar = if args.common.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(n as u64).with_style(
            ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, {eta} left")
                .expect("valid template")
                .progress_chars("=> "),
        )
    };
    bar.set_message("morphing");
    let out = SequenceOutput {
        dir: &args.out,
        alpha,
        gif: args.gif.as_deref(),
        fps: args.fps,
    };
    let progress = |done: usize| bar.set_position(done as u64);
    with_threads(args.common.threads, || {
        write_sequence(
            n,
            &out,
            |k| morph.frame_at(k as f64 / (n - 1) as f64),
            &progress,
        )
    })??;
    bar.finish_and_clear();
    Ok(ExitCode::SUCCESS)
}
