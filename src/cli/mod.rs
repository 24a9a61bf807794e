//! Command-line definitions (clap derive), one file per subcommand. No algorithms live here.

pub mod diff;
pub mod morph;
pub mod overlay;
pub mod warp;

use clap::{Args, Parser, Subcommand};
use std::process::ExitCode;

/// 2D image warping and morphing with seam-free triangle meshes.
///
/// Coordinates are pixels, x right, y down, pixel centres at integers: pixel (0,0) covers
/// [-0.5, 0.5]². Point files hold one `x y` per line (spaces, tabs or one comma between, `#`
/// comments); image A's file and image B's file list the same features in the same order.
#[derive(Parser, Debug)]
#[command(
    name = "warpmorph",
    version,
    propagate_version = true,
    max_term_width = 100
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    Morph(morph::MorphArgs),
    Warp(warp::WarpArgs),
    Diff(diff::DiffArgs),
    Overlay(overlay::OverlayArgs),
}

/// Options every rendering command shares.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Worker threads (default: all cores). Output bytes do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Sampling options shared by warp and morph.
#[derive(Args, Debug, Clone)]
pub struct SamplingArgs {
    /// Reconstruction filter: nearest, bilinear or bicubic (Catmull-Rom).
    #[arg(long, default_value = "bilinear", value_name = "NAME")]
    pub filter: warpmorph::raster::Filter,
    /// What is read beyond the image edge: clamp, transparent or reflect.
    #[arg(long, default_value = "clamp", value_name = "MODE")]
    pub edge: warpmorph::raster::EdgeMode,
    /// Leave out the 8 border points (4 corners, 4 edge midpoints) that make the mesh cover the
    /// whole frame; pixels outside the mesh are then transparent.
    #[arg(long)]
    pub no_border: bool,
}

impl SamplingArgs {
    /// The engine's sampling settings.
    pub fn sampling(&self) -> warpmorph::raster::Sampling {
        warpmorph::raster::Sampling {
            filter: self.filter,
            edge: self.edge,
        }
    }
}

/// Runs `f` on a pool of `threads` workers (all cores when `None`).
pub fn with_threads<T: Send>(
    threads: Option<u16>,
    f: impl FnOnce() -> T + Send,
) -> anyhow::Result<T> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n as usize);
    }
    Ok(b.build()?.install(f))
}

/// Prints warnings, at most a handful in full.
pub fn print_warnings(warnings: &[String]) {
    const SHOWN: usize = 8;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("warpmorph: warning: {w}");
    }
    if warnings.len() > SHOWN {
        eprintln!(
            "warpmorph: warning: ... and {} more fold-over triangles (see them in red with `warpmorph overlay --points-b`)",
            warnings.len() - SHOWN
        );
    }
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Morph(a) => morph::run(a),
        Command::Warp(a) => warp::run(a),
        Command::Diff(a) => diff::run(a),
        Command::Overlay(a) => overlay::run(a),
    }
}
