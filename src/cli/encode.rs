//! `warpmorph encode`.

use super::{run_job, AnimatedArgs, Common};
use crate::ops::{encode, EncodeJob};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_io::sequence::Sequence;

/// Join frames already on disk into a video, APNG, GIF or contact sheet.
///
/// Reads DIR/frame_*.png in number order (a whole render, or slices rendered apart — on other
/// machines, by GNU parallel or a job array — gathered in one folder); the numbers must run
/// without gaps and the frames share one size. Nothing in DIR is changed.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph encode frames/ --video morph.mp4 --fps 30\n  warpmorph encode frames/ --apng morph.png --sheet sheet.png --sheet-cols 6\n  warpmorph encode frames/ --gif morph.gif --gif-palette global --gif-dither"
)]
pub struct EncodeArgs {
    /// The folder of the frames.
    pub dir: PathBuf,
    /// Write an animated GIF.
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Frame rate.
    #[arg(long, default_value_t = 25.0, value_name = "FPS")]
    pub fps: f64,
    /// What alpha is flattened onto in --video and --sheet.
    #[arg(long, value_name = "COLOUR", value_parser = super::parse_colour, default_value = "white")]
    pub background: [f32; 4],
    #[command(flatten)]
    pub animated: AnimatedArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph encode`.
pub fn run(args: EncodeArgs) -> anyhow::Result<ExitCode> {
    let mut sequence = Sequence::new(2, args.dir.clone(), false);
    args.animated.apply(&mut sequence, args.gif.clone());
    sequence.outputs.matte = super::colour_bytes(args.background);
    sequence.fps = args.fps;
    if !sequence.outputs.any() {
        anyhow::bail!("nothing to write: give --video, --apng, --gif or --sheet");
    }
    let job = EncodeJob {
        dir: args.dir.clone(),
        sequence,
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "encoding", |r| encode(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
