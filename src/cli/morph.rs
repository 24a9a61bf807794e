//! `warpmorph morph`.

use super::{run_job, Common, MethodArgs, SamplingArgs, SequenceArgs};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::ops::{morph, MorphJob, Output, Resize};
use warpmorph::{BlendSpace, Ease, MorphSettings};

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
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --frames 30 --out frames/\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --at 0.5 -o mid.png\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --frames 300 --slice 100..199 --out part/\n  warpmorph morph a.png b.png --method lines --lines-a a.lines \\\n      --lines-b b.lines --frames 30 --out frames/\n  warpmorph morph a.png b.png --auto --frames 30 --out frames/"
)]
pub struct MorphArgs {
    /// Image A (t = 0).
    pub a: PathBuf,
    /// Image B (t = 1), of A's size unless --resize.
    pub b: PathBuf,
    /// Feature points in A.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b", "lines_a", "lines_b", "auto"])]
    pub points_a: Option<PathBuf>,
    /// The same features in B, in the same order.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b", "lines_a", "lines_b", "auto"])]
    pub points_b: Option<PathBuf>,
    /// No points: find the correspondence by dense optical flow both ways (A is carried along
    /// the flow A→B, B back along B→A, occlusions found by forward-backward consistency). For
    /// the same subject moved or bent between the two images; different subjects are warned
    /// about (points or lines serve them better).
    #[arg(long, conflicts_with_all = ["points_a", "points_b", "grid_a", "grid_b", "lines_a", "lines_b", "method"])]
    pub auto: bool,
    /// Feature lines in A, `x1 y1 x2 y2` a line (method lines, Beier–Neely).
    #[arg(long, value_name = "FILE", requires = "lines_b", conflicts_with_all = ["points_a", "points_b", "grid_a", "grid_b"])]
    pub lines_a: Option<PathBuf>,
    /// The same lines in B, in the same order.
    #[arg(long, value_name = "FILE", requires = "lines_a")]
    pub lines_b: Option<PathBuf>,
    /// Control grid over A (method mesh).
    #[arg(long, value_name = "FILE", requires = "grid_b", conflicts_with_all = ["points_a", "points_b"])]
    pub grid_a: Option<PathBuf>,
    /// The same grid over B (method mesh).
    #[arg(long, value_name = "FILE", requires = "grid_a")]
    pub grid_b: Option<PathBuf>,
    /// Number of frames, both ends included (at least 2).
    #[arg(long, short = 'n', default_value_t = 30, value_parser = clap::value_parser!(u64).range(2..))]
    pub frames: u64,
    /// Folder for the frames (created if missing).
    #[arg(
        long,
        value_name = "DIR",
        default_value = "frames",
        conflicts_with = "at"
    )]
    pub out: PathBuf,
    /// Render only the frame at time T in [0, 1] into the file given by -o.
    #[arg(
        long,
        value_name = "T",
        requires = "output",
        allow_negative_numbers = true
    )]
    pub at: Option<f64>,
    /// Output file of --at (.png, or .jpg; `-`: PNG to standard output).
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
    /// When B's size differs from A's, scale B (and its points) onto A's frame: stretch (to A's
    /// size exactly, the default when --resize is given alone; a changed aspect ratio is
    /// warned about), fit (uniformly, inside A, centred, transparent margins) or fill
    /// (uniformly, covering A, centred, the overhang cut off). Without --resize, B of another
    /// size is refused.
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "stretch", value_name = "HOW")]
    pub resize: Option<ResizeArg>,
    /// JPEG quality (1-100) of a .jpg output.
    #[arg(long, default_value_t = 90, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub quality: u8,
    #[command(flatten)]
    pub sequence: SequenceArgs,
    #[command(flatten)]
    pub method: MethodArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    #[command(flatten)]
    pub common: Common,
}

/// `--resize` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ResizeArg {
    /// To A's size exactly.
    Stretch,
    /// Uniformly, inside A.
    Fit,
    /// Uniformly, covering A.
    Fill,
}

/// Runs `warpmorph morph`.
pub fn run(args: MorphArgs) -> anyhow::Result<ExitCode> {
    let correspond = if args.auto {
        warpmorph::ops::Correspond::Flow
    } else {
        super::correspond(
            (&args.points_a, &args.points_b),
            (&args.grid_a, &args.grid_b),
            (&args.lines_a, &args.lines_b),
        )?
    };
    let output = match (args.at, &args.output) {
        (Some(t), Some(path)) => Output::Image {
            path: path.clone(),
            t,
            quality: args.quality,
            background: [255, 255, 255],
        },
        _ => Output::Frames {
            sequence: args
                .sequence
                .sequence(args.frames as usize, args.out.clone(), false),
            ease: Ease::Linear,
        },
    };
    let job = MorphJob {
        a: args.a.clone(),
        b: args.b.clone(),
        correspond,
        method: args.method.method(),
        options: args.method.options(),
        border: !args.sampling.no_border,
        resize: match args.resize {
            None => Resize::No,
            Some(ResizeArg::Stretch) => Resize::Stretch,
            Some(ResizeArg::Fit) => Resize::Fit,
            Some(ResizeArg::Fill) => Resize::Fill,
        },
        settings: MorphSettings {
            warp_ease: args.warp_ease,
            dissolve_ease: args.dissolve_ease,
            sampling: args.sampling.sampling(),
            blend: if args.linear {
                BlendSpace::Linear
            } else {
                BlendSpace::Srgb
            },
        },
        output,
        max_pixels: args.common.max_pixels,
    };
    args.method.warn_unused(job.correspond.inputs());
    run_job(&args.common, "morphing", |r| morph(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
