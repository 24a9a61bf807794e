//! `warpmorph diff`.

use crate::ops::{diff, Compared, DiffJob};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Compare two images channel by channel (both read as RGBA8).
///
/// Prints the largest and mean per-channel difference, the PSNR, and how many pixels have a
/// channel that differs by more than --tolerance. Exit code 0 when at most --max-differing pixels
/// do, 1 when more do or the sizes differ, 2 on bad input.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Example:\n  warpmorph diff expected.png actual.png --tolerance 1 --heatmap where.png"
)]
pub struct DiffArgs {
    /// The reference image.
    pub expected: PathBuf,
    /// The image to check.
    pub actual: PathBuf,
    /// Largest per-channel difference (0-255) that still counts as equal.
    #[arg(long, default_value_t = 0)]
    pub tolerance: u8,
    /// How many pixels may differ beyond the tolerance and still pass.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub max_differing: usize,
    /// Write a picture of where and how much the images differ.
    #[arg(long, value_name = "FILE")]
    pub heatmap: Option<PathBuf>,
}

/// Runs `warpmorph diff`.
pub fn run(args: DiffArgs) -> anyhow::Result<ExitCode> {
    let job = DiffJob {
        expected: args.expected.clone(),
        actual: args.actual.clone(),
        tolerance: args.tolerance,
        heatmap: args.heatmap.clone(),
        max_pixels: warpmorph_io::image::DEFAULT_MAX_PIXELS,
    };
    let r = match diff(&job).map_err(super::explain)? {
        Compared::Sizes(e, a) => {
            println!(
                "sizes differ: {} is {}x{}, {} is {}x{}",
                args.expected.display(),
                e.0,
                e.1,
                args.actual.display(),
                a.0,
                a.1
            );
            return Ok(ExitCode::from(1));
        }
        Compared::Report(r) => r,
    };
    let share = 100.0 * r.differing as f64 / r.pixels.max(1) as f64;
    println!(
        "max {}  mean {:.4}  psnr {}  differing {} of {} pixels ({share:.3}%) beyond tolerance {}",
        r.max,
        r.mean,
        if r.psnr.is_infinite() {
            "inf".to_string()
        } else {
            format!("{:.2} dB", r.psnr)
        },
        r.differing,
        r.pixels,
        r.tolerance
    );
    Ok(if r.passes(args.max_differing) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
