//! `warpmorph morph`.

use super::{run_job, Common, MethodArgs, SamplingArgs, SequenceArgs};
use crate::ops::{key_morph, morph, KeyMorphJob, MorphJob, Output, Resize};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::{BlendSpace, Ease, MorphSettings};
use warpmorph_io::inputs::MorphFiles;

/// Morph image A into image B: a PNG frame sequence (or one frame with --at).
///
/// Frame k of N is at t = k/(N-1): the points move to P(t) = (1-b(t))·Pa + b(t)·Pb, both images
/// are warped onto P(t) through one Delaunay triangulation of the mean points, and mixed as
/// (1-d(t))·A' + d(t)·B'. Frame 0 is A and frame N-1 is B, byte for byte. Frames are written as
/// DIR/frame_0000.png, frame_0001.png, ... each atomically.
///
/// Three or more images with --points (one file per image) morph through key images at the
/// --keys frames, one triangulation of the mean of all point sets serving every segment; frames
/// at key times are the keys, byte for byte.
///
/// Besides the frames (or instead, with --no-frames): --gif, --apng, --video (.mp4 / .webm, by
/// an installed ffmpeg) and --sheet (a contact sheet) of the frames written.
///
/// Eases: linear, smooth (3v²(1-v)+v³), ease-in, ease-out, ease-in-out, cubic-bezier(x1,y1,x2,y2).
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --frames 30 --out frames/\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --at 0.5 -o mid.png\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt \\\n      --frames 300 --slice 100..199 --out part/\n  warpmorph morph a.png b.png --method lines --lines-a a.lines \\\n      --lines-b b.lines --frames 30 --out frames/\n  warpmorph morph a.png b.png --auto --frames 30 --out frames/\n  warpmorph morph a.png b.png --points a.txt b.txt --frames 60 --out frames/ \\\n      --video morph.mp4 --apng morph.png --sheet sheet.png\n  warpmorph morph a.png b.png c.png --points a.txt b.txt c.txt --keys 0,30,60 \\\n      --frames 61 --out frames/"
)]
pub struct MorphArgs {
    /// Image A (t = 0) and image B (t = 1), of A's size unless --resize; or three or more key
    /// images, with --points.
    #[arg(required = true, num_args = 2.., value_name = "IMAGE")]
    pub images: Vec<PathBuf>,
    /// Feature points in A.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b", "lines_a", "lines_b", "auto", "points"], conflicts_with = "points")]
    pub points_a: Option<PathBuf>,
    /// The same features in B, in the same order.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["grid_a", "grid_b", "lines_a", "lines_b", "auto", "points"], conflicts_with = "points")]
    pub points_b: Option<PathBuf>,
    /// One point file per image, in the images' order, all listing the same features in the
    /// same order (two images, or a multi-key morph of three or more).
    #[arg(long, value_name = "FILE", num_args = 2.., conflicts_with_all = ["grid_a", "grid_b", "lines_a", "lines_b", "auto"])]
    pub points: Vec<PathBuf>,
    /// Frame of each key image, increasing from 0 to the last frame (default: evenly spread,
    /// key i of K on frame round(i·(N-1)/(K-1))). Frames at key times are the key images byte
    /// for byte.
    #[arg(
        long,
        value_name = "F0,F1,...",
        value_delimiter = ',',
        requires = "points"
    )]
    pub keys: Option<Vec<usize>>,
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
    /// Number of frames, both ends included (at least 2; default: the last --keys frame + 1,
    /// else 30).
    #[arg(long, short = 'n', value_parser = clap::value_parser!(u64).range(2..))]
    pub frames: Option<u64>,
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
    /// Warp curve b(t): how the points move (with key images: one for all segments, or one
    /// per segment, comma-separated).
    #[arg(long, default_value = "linear", value_name = "EASE[,EASE...]")]
    pub warp_ease: String,
    /// Dissolve curve d(t): how the colours mix (one, or one per segment).
    #[arg(long, default_value = "linear", value_name = "EASE[,EASE...]")]
    pub dissolve_ease: String,
    /// What alpha is flattened onto in --video and --sheet (#rrggbb, #rgb or a CSS name).
    #[arg(long, value_name = "COLOUR", value_parser = super::parse_colour, default_value = "white")]
    pub background: [f32; 4],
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

/// The eases of a comma-separated list.
fn eases(list: &str, flag: &str) -> anyhow::Result<Vec<Ease>> {
    super::tween::split_top_level(list)
        .iter()
        .map(|e| e.parse::<Ease>())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("{flag}: {e}"))
}

/// Runs `warpmorph morph`.
pub fn run(args: MorphArgs) -> anyhow::Result<ExitCode> {
    let warp_eases = eases(&args.warp_ease, "--warp-ease")?;
    let dissolve_eases = eases(&args.dissolve_ease, "--dissolve-ease")?;
    let k = args.images.len();
    if k > 2 && args.points.is_empty() {
        anyhow::bail!(
            "{k} images: a morph through key images takes one point file per image (--points {})",
            (0..k)
                .map(|i| format!("P{}.txt", i + 1))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    if !args.points.is_empty() && args.points.len() != k {
        anyhow::bail!(
            "{k} images but {} point files after --points: give one point file per image, in the same order",
            args.points.len()
        );
    }
    let matte = super::colour_bytes(args.background);
    if k > 2 || args.keys.is_some() || warp_eases.len() > 1 || dissolve_eases.len() > 1 {
        return run_keys(args, warp_eases, dissolve_eases, matte);
    }
    let (a, b) = (args.images[0].clone(), args.images[1].clone());
    let correspond = if args.auto {
        crate::ops::Correspond::Flow
    } else if !args.points.is_empty() {
        crate::ops::Correspond::Points {
            a: args.points[0].clone(),
            b: args.points[1].clone(),
        }
    } else {
        super::correspond(
            (&args.points_a, &args.points_b),
            (&args.grid_a, &args.grid_b),
            (&args.lines_a, &args.lines_b),
        )?
    };
    let output = image_or_frames(&args, args.frames.unwrap_or(30) as usize, matte);
    let files = MorphFiles {
        a,
        b,
        correspond,
        method: args.method.method(),
        options: args.method.options(),
        border: !args.sampling.no_border,
        resize: resize(args.resize),
        settings: MorphSettings {
            warp_ease: warp_eases[0],
            dissolve_ease: dissolve_eases[0],
            sampling: args.sampling.sampling(),
            blend: if args.linear {
                BlendSpace::Linear
            } else {
                BlendSpace::Srgb
            },
        },
        max_pixels: args.common.max_pixels,
    };
    let job = MorphJob { files, output };
    args.method.warn_unused(job.files.correspond.inputs());
    run_job(&args.common, "morphing", |r| morph(&job, r))?;
    Ok(ExitCode::SUCCESS)
}

/// One frame at --at into -o, or a sequence of `count` frames (a key morph sets its own count)
/// with alpha flattened onto `matte` in videos and sheets.
fn image_or_frames(args: &MorphArgs, count: usize, matte: [u8; 3]) -> Output {
    match (args.at, &args.output) {
        (Some(t), Some(path)) => Output::Image {
            path: path.clone(),
            t,
            quality: args.quality,
            background: [255, 255, 255],
        },
        _ => {
            let mut sequence = args.sequence.sequence(count, args.out.clone(), false);
            sequence.outputs.matte = matte;
            Output::Frames {
                sequence,
                ease: Ease::Linear,
            }
        }
    }
}

fn resize(r: Option<ResizeArg>) -> Resize {
    match r {
        None => Resize::No,
        Some(ResizeArg::Stretch) => Resize::Stretch,
        Some(ResizeArg::Fit) => Resize::Fit,
        Some(ResizeArg::Fill) => Resize::Fill,
    }
}

/// A morph through key images (or two images with --keys or eases per segment).
fn run_keys(
    args: MorphArgs,
    warp_eases: Vec<Ease>,
    dissolve_eases: Vec<Ease>,
    matte: [u8; 3],
) -> anyhow::Result<ExitCode> {
    if args.points.is_empty() {
        anyhow::bail!(
            "--keys and eases per segment are for morphs through key images: give one point file per image with --points"
        );
    }
    let output = image_or_frames(&args, 2, matte);
    let job = KeyMorphJob {
        images: args.images.clone(),
        points: args.points.clone(),
        frames: args.frames.map(|n| n as usize),
        key_frames: args.keys.clone(),
        method: args.method.method(),
        options: args.method.options(),
        border: !args.sampling.no_border,
        resize: resize(args.resize),
        warp_eases,
        dissolve_eases,
        sampling: args.sampling.sampling(),
        blend: if args.linear {
            BlendSpace::Linear
        } else {
            BlendSpace::Srgb
        },
        output,
        max_pixels: args.common.max_pixels,
    };
    args.method.warn_unused(crate::ops::Inputs::Points);
    run_job(&args.common, "morphing", |r| key_morph(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
