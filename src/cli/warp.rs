//! `warpmorph warp`.

use super::{print_warnings, with_threads, Common, SamplingArgs};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::job::{warp_inputs, PointOptions};
use warpmorph::warp::PiecewiseAffine;

/// Warp an image so that each --from point lands on its --to point.
///
/// The destination points are Delaunay-triangulated (with the 8 border points unless
/// --no-border); every destination pixel is pulled from the source through its triangle's affine
/// map (inverse mapping), so there are no holes and no seams. --from and --to equal is the
/// identity, bit for bit.
#[derive(Args, Debug)]
#[command(
    after_help = "Example:\n  warpmorph warp face.png --from face.txt --to smile.txt -o smile.png"
)]
pub struct WarpArgs {
    /// The image to warp.
    pub image: PathBuf,
    /// Points in the input image.
    #[arg(long, value_name = "FILE")]
    pub from: PathBuf,
    /// Where those points go in the output, in the same order.
    #[arg(long, value_name = "FILE")]
    pub to: PathBuf,
    /// Output PNG (same size as the input).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph warp`.
pub fn run(args: WarpArgs) -> anyhow::Result<ExitCode> {
    let inputs = warp_inputs(
        &args.image,
        &args.from,
        &args.to,
        PointOptions {
            border: !args.sampling.no_border,
            resize: false,
        },
    )?;
    print_warnings(&inputs.warnings);
    let alpha = inputs.image.has_alpha
        || args.sampling.no_border
        || args.sampling.edge == warpmorph::raster::EdgeMode::Transparent;
    let warp = PiecewiseAffine::new(inputs.mesh);
    let sampling = args.sampling.sampling();
    let out = with_threads(args.common.threads, || {
        warp.apply(&inputs.image.image, alpha, sampling)
    })?;
    warpmorph::io::image::save_png(&args.output, &out, alpha)?;
    Ok(ExitCode::SUCCESS)
}
