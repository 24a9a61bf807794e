//! `warpmorph flow`.

use super::{run_job, Common};
use crate::ops::flow::{flow, FlowJob};
use crate::ops::Resize;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::flow::FlowSettings;

/// Dense optical flow from image A to image B: where each pixel of A went in B.
///
/// Dense inverse search (patches aligned coarse to fine, blended, refined variationally) run
/// down to full resolution. -o writes the Middlebury colour picture (hue: direction, saturation:
/// length over the largest), --raw the field as a Middlebury .flo file (for other tools).
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph flow a.png b.png -o flow.png\n  warpmorph flow a.png b.png --raw flow.flo"
)]
pub struct FlowArgs {
    /// Image A.
    pub a: PathBuf,
    /// Image B, of A's size unless --resize.
    pub b: PathBuf,
    /// The colour picture of the flow (PNG).
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        required_unless_present = "raw"
    )]
    pub output: Option<PathBuf>,
    /// The flow as a Middlebury .flo file (little-endian float pairs).
    #[arg(long, value_name = "FILE")]
    pub raw: Option<PathBuf>,
    /// Scale B onto A's size when they differ.
    #[arg(long)]
    pub resize: bool,
    /// Patch side, pixels.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(4..=64))]
    pub patch: u32,
    /// Patch spacing, pixels.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub stride: u32,
    #[command(flatten)]
    pub common: Common,
}

/// Runs `warpmorph flow`.
pub fn run(args: FlowArgs) -> anyhow::Result<ExitCode> {
    let job = FlowJob {
        a: args.a.clone(),
        b: args.b.clone(),
        resize: if args.resize {
            Resize::Stretch
        } else {
            Resize::No
        },
        output: args.output.clone(),
        raw: args.raw.clone(),
        settings: FlowSettings {
            patch: args.patch as usize,
            stride: args.stride as usize,
            ..FlowSettings::default()
        },
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "flow", |r| flow(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
