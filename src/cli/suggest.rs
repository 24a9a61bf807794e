//! `warpmorph suggest`.

use super::{run_job, Common};
use crate::ops::suggest::{suggest, SuggestJob};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::suggest::SuggestSettings;

/// Suggest corresponding points in two images, as two point files ready to edit and morph with.
///
/// Corners are found on an image pyramid in both images, matched by descriptor (a ratio test and
/// a mutual check), verified against one similarity (RANSAC, generous: the same subject may bend)
/// and against their neighbours, refined to sub-pixel, spread over the image by a bucket grid,
/// and thinned until the morph mesh folds nowhere. Images that share too little are refused
/// (exit 2, no files written): place points by hand, or draw feature lines, for those.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph suggest a.png b.png -o a.txt b.txt\n  warpmorph suggest a.png b.png -o a.txt b.txt --count 120 --overlay pairs.png\n  warpmorph morph a.png b.png --points-a a.txt --points-b b.txt --out frames/"
)]
pub struct SuggestArgs {
    /// Image A.
    pub a: PathBuf,
    /// Image B.
    pub b: PathBuf,
    /// The two point files to write: A's, then B's.
    #[arg(short = 'o', long = "output", num_args = 2, value_names = ["A.txt", "B.txt"], required = true)]
    pub output: Vec<PathBuf>,
    /// How many pairs at most (at least 8).
    #[arg(long, default_value_t = 80)]
    pub count: usize,
    /// A side-by-side picture of the pairs (PNG), numbered as in the files.
    #[arg(long, value_name = "FILE")]
    pub overlay: Option<PathBuf>,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph suggest`.
pub fn run(args: SuggestArgs) -> anyhow::Result<ExitCode> {
    let job = SuggestJob {
        a: args.a.clone(),
        b: args.b.clone(),
        out_a: args.output[0].clone(),
        out_b: args.output[1].clone(),
        overlay: args.overlay.clone(),
        settings: SuggestSettings { count: args.count },
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "suggesting", |r| suggest(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
