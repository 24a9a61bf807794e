//! `warpmorph warp`.

use super::{print_warnings, with_threads, Common, Method, MethodArgs, SamplingArgs};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::job::{check_scattered, grid_inputs, warp_inputs, PointOptions};
use warpmorph::raster::EdgeMode;
use warpmorph::warp::scattered::warp_scattered;
use warpmorph::warp::PiecewiseAffine;

/// Warp an image so that each --from point lands on its --to point.
///
/// Every destination pixel is pulled from the source (inverse mapping), so there are no holes.
/// Methods: triangles (default: the destination points are Delaunay-triangulated with the 8
/// border points unless --no-border, each triangle mapped affinely, seam-free); tps and mls-*
/// (smooth fields through the same points, evaluated every --grid-step pixels); mesh (a spline
/// through a control grid, with --from-grid and --to-grid instead of point files). Equal
/// --from and --to (or grids) return the input bit for bit.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph warp face.png --from face.txt --to smile.txt -o smile.png\n  warpmorph warp face.png --method tps --from face.txt --to smile.txt -o smooth.png\n  warpmorph warp face.png --from-grid g.txt --to-grid g2.txt -o bent.png"
)]
pub struct WarpArgs {
    /// The image to warp.
    pub image: PathBuf,
    /// Points in the input image.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["from_grid", "to_grid"])]
    pub from: Option<PathBuf>,
    /// Where those points go in the output, in the same order.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["from_grid", "to_grid"])]
    pub to: Option<PathBuf>,
    /// Control grid in the input image (method mesh).
    #[arg(long, value_name = "FILE", requires = "to_grid", conflicts_with_all = ["from", "to"])]
    pub from_grid: Option<PathBuf>,
    /// Where the grid goes in the output (method mesh).
    #[arg(long, value_name = "FILE", requires = "from_grid")]
    pub to_grid: Option<PathBuf>,
    /// Output PNG (same size as the input).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub method: MethodArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph warp`.
pub fn run(args: WarpArgs) -> anyhow::Result<ExitCode> {
    let method = args.method.method(args.from_grid.is_some())?;
    let sampling = args.sampling.sampling();
    let edge_alpha = args.sampling.edge == EdgeMode::Transparent;
    let (out, alpha) = if let (Some(fg), Some(tg)) = (&args.from_grid, &args.to_grid) {
        let inputs = grid_inputs(&args.image, None, fg, tg, false)?;
        print_warnings(&inputs.warnings);
        let alpha = inputs.a.has_alpha || !inputs.covers || edge_alpha;
        let warp = PiecewiseAffine::new(inputs.mesh);
        let img = &inputs.a.image;
        (
            with_threads(args.common.threads, || warp.apply(img, alpha, sampling))?,
            alpha,
        )
    } else {
        let (from, to) = (args.from.as_ref().unwrap(), args.to.as_ref().unwrap());
        let inputs = warp_inputs(
            &args.image,
            from,
            to,
            PointOptions {
                border: !args.sampling.no_border,
                resize: false,
            },
        )?;
        let img = &inputs.image.image;
        match args.method.scattered(method) {
            Some(scattered) => {
                check_scattered(&inputs.points, scattered)?;
                let alpha = inputs.image.has_alpha || edge_alpha;
                let (a, b) = (&inputs.points.a, &inputs.points.b);
                let step = args.method.grid_step(method);
                let out = with_threads(args.common.threads, || {
                    warp_scattered(img, alpha, scattered, a, b, step, sampling)
                })??;
                (out, alpha)
            }
            None => {
                debug_assert_eq!(method, Method::Triangles);
                print_warnings(&inputs.warnings);
                let alpha = inputs.image.has_alpha || args.sampling.no_border || edge_alpha;
                let warp = PiecewiseAffine::new(inputs.mesh);
                (
                    with_threads(args.common.threads, || warp.apply(img, alpha, sampling))?,
                    alpha,
                )
            }
        }
    };
    warpmorph::io::image::save_png(&args.output, &out, alpha)?;
    Ok(ExitCode::SUCCESS)
}
