//! `warpmorph warp`.

use super::{run_job, AnimateArgs, Common, MethodArgs, SamplingArgs, SequenceArgs};
use crate::ops::{warp, WarpJob};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Warp an image so that each --from point lands on its --to point.
///
/// Every destination pixel is pulled from the source (inverse mapping), so there are no holes.
/// Methods: triangles (default: the destination points are Delaunay-triangulated with the 8
/// border points unless --no-border, each triangle mapped affinely, seam-free); tps and mls-*
/// (smooth fields through the same points, sampled within 0.1 px of exact); mesh (a spline
/// through a control grid, with --from-grid and --to-grid instead of point files); lines
/// (Beier–Neely feature lines, with --from-lines and --to-lines: each line carries the pixels
/// around it, weighted by (length^p / (a + dist))^b; sampled within 0.1 px of exact). Equal
/// --from and --to (or grids) return the input bit for bit. With --frames N --out DIR, N frames
/// from the input (t = 0) to the whole warp (t = 1).
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph warp face.png --from face.txt --to smile.txt -o smile.png\n  warpmorph warp face.png --method tps --from face.txt --to smile.txt \\\n      -o smooth.png\n  warpmorph warp face.png --from-grid g.txt --to-grid g2.txt -o bent.png\n  warpmorph warp face.png --from-lines a.lines --to-lines b.lines -o out.png\n  warpmorph warp face.png --from face.txt --to smile.txt \\\n      --frames 20 --out frames/"
)]
pub struct WarpArgs {
    /// The image to warp (`-`: standard input).
    pub image: PathBuf,
    /// Points in the input image.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["from_grid", "to_grid", "from_lines", "to_lines"])]
    pub from: Option<PathBuf>,
    /// Where those points go in the output, in the same order.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["from_grid", "to_grid", "from_lines", "to_lines"])]
    pub to: Option<PathBuf>,
    /// Feature lines in the input image, `x1 y1 x2 y2` a line (method lines, Beier–Neely).
    #[arg(long, value_name = "FILE", requires = "to_lines", conflicts_with_all = ["from", "to", "from_grid", "to_grid"])]
    pub from_lines: Option<PathBuf>,
    /// Where those lines go in the output, in the same order.
    #[arg(long, value_name = "FILE", requires = "from_lines")]
    pub to_lines: Option<PathBuf>,
    /// Control grid in the input image (method mesh).
    #[arg(long, value_name = "FILE", requires = "to_grid", conflicts_with_all = ["from", "to"])]
    pub from_grid: Option<PathBuf>,
    /// Where the grid goes in the output (method mesh).
    #[arg(long, value_name = "FILE", requires = "from_grid")]
    pub to_grid: Option<PathBuf>,
    /// Output image (same size as the input): .png, or .jpg; `-` writes PNG to standard output.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        required_unless_present = "frames",
        conflicts_with = "frames"
    )]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub animate: AnimateArgs,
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

/// Runs `warpmorph warp`.
pub fn run(args: WarpArgs) -> anyhow::Result<ExitCode> {
    let correspond = super::correspond(
        (&args.from, &args.to),
        (&args.from_grid, &args.to_grid),
        (&args.from_lines, &args.to_lines),
    )?;
    let output = args.animate.output(
        args.output.as_ref(),
        args.quality,
        [255, 255, 255],
        &args.sequence,
        false,
    )?;
    let job = WarpJob {
        image: args.image.clone(),
        correspond,
        method: args.method.method(),
        options: args.method.options(),
        border: !args.sampling.no_border,
        sampling: args.sampling.sampling(),
        output,
        max_pixels: args.common.max_pixels,
    };
    args.method.warn_unused(job.correspond.inputs());
    run_job(&args.common, "warping", |r| warp(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
