//! `warpmorph grid`.

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Write the regular control grid of an image, a starting point to edit for a mesh warp.
///
/// The grid has --cols x --rows points from the top-left pixel centre (0,0) to the bottom-right
/// one (W-1,H-1), evenly spaced, in the grid-file format: `grid COLS ROWS`, then the points row by
/// row (`x y` per line, `#` comments). Move points in a copy and pass both files to
/// `warpmorph warp --from-grid G1 --to-grid G2` or `warpmorph morph --grid-a G1 --grid-b G2`.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Example:\n  warpmorph grid face.png --cols 9 --rows 9 -o face-grid.txt"
)]
pub struct GridArgs {
    /// The image (only its size is read).
    pub image: PathBuf,
    /// Points per row (2 to 1000, default 9).
    #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub cols: u32,
    /// Rows of points (2 to 1000, default 9).
    #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub rows: u32,
    /// Output grid file (`-`: standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
}

/// Runs `warpmorph grid`.
pub fn run(args: GridArgs) -> anyhow::Result<ExitCode> {
    crate::ops::write_grid(
        &args.image,
        args.cols as usize,
        args.rows as usize,
        &args.output,
    )
    .map_err(super::explain)?;
    Ok(ExitCode::SUCCESS)
}
