//! `warpmorph overlay`.

use super::{run_job, Common};
use crate::ops::{overlay, OverlayJob};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_vector::overlay::Labels;

/// Draw an image's points (numbered) and their Delaunay mesh over it, to check them.
///
/// Points are numbered from 1 in file order.
/// With --points-b, the mesh drawn is the one `morph` uses (Delaunay of the mean of both sets,
/// drawn at this image's positions) and triangles that fold over between the two are drawn red.
/// Border points are drawn blue, unnumbered.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph overlay a.png --points a.txt --points-b b.txt -o mesh.png\n  warpmorph overlay a.png --lines a.lines -o lines.png"
)]
pub struct OverlayArgs {
    /// The image.
    pub image: PathBuf,
    /// Its points.
    #[arg(long, value_name = "FILE", required_unless_present = "lines")]
    pub points: Option<PathBuf>,
    /// Its feature lines (`x1 y1 x2 y2` a line): each drawn from a dot at its start to an
    /// arrowhead at its end, numbered at its middle.
    #[arg(long, value_name = "FILE")]
    pub lines: Option<PathBuf>,
    /// The corresponding points of the other image of a morph.
    #[arg(long, value_name = "FILE")]
    pub points_b: Option<PathBuf>,
    /// Leave out the 8 border points.
    #[arg(long)]
    pub no_border: bool,
    /// Which points get their number: auto (those with room for it without covering another
    /// number or point), on (all, each where it covers least) or off.
    #[arg(long, value_enum, default_value = "auto", value_name = "WHEN")]
    pub labels: LabelsArg,
    /// Output PNG.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub common: Common,
}

/// `--labels` values.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum LabelsArg {
    /// Numbers where they fit.
    Auto,
    /// Every number.
    On,
    /// No numbers.
    Off,
}

/// Runs `warpmorph overlay`.
pub fn run(args: OverlayArgs) -> anyhow::Result<ExitCode> {
    let job = OverlayJob {
        image: args.image.clone(),
        points: args.points.clone(),
        lines: args.lines.clone(),
        points_b: args.points_b.clone(),
        border: !args.no_border,
        labels: match args.labels {
            LabelsArg::Auto => Labels::Auto,
            LabelsArg::On => Labels::On,
            LabelsArg::Off => Labels::Off,
        },
        output: args.output.clone(),
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "drawing", |r| overlay(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
