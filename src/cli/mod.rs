//! Command-line definitions (clap derive), one file per subcommand. No algorithms live here.

pub mod deform;
pub mod diff;
pub mod grid;
pub mod morph;
pub mod overlay;
pub mod tween;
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
    Grid(grid::GridArgs),
    Deform(deform::DeformArgs),
    Tween(tween::TweenArgs),
    Align(tween::AlignArgs),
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

/// How the correspondences move the pixels.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Delaunay triangles of the points, each warped affinely (seam-free, exact at the points).
    Triangles,
    /// A spline (Catmull-Rom) through a control grid: a smooth field (grid files, not points).
    Mesh,
    /// Thin-plate spline through the points: the smoothest interpolating field.
    Tps,
    /// Moving least squares, local affine maps.
    MlsAffine,
    /// Moving least squares, local similarities.
    MlsSimilarity,
    /// Moving least squares, local rotations (as rigid as possible).
    MlsRigid,
}

/// Options of the warp methods, shared by warp and morph.
#[derive(Args, Debug, Clone)]
pub struct MethodArgs {
    /// How the points move the pixels (default: triangles, or mesh when grids are given).
    #[arg(long, value_enum, value_name = "METHOD")]
    pub method: Option<Method>,
    /// Thin-plate smoothing λ (0 passes exactly through the points; larger is smoother), in
    /// units of the problem normalised to unit RMS point radius.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "λ",
        allow_negative_numbers = true
    )]
    pub smooth: f64,
    /// Moving-least-squares weight exponent α: weights 1/d^(2α).
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "α",
        allow_negative_numbers = true
    )]
    pub alpha: f64,
    /// Node spacing in pixels at which tps and mls are evaluated, bilinear in between; 1 is exact
    /// at every pixel. Default 4 for tps, 2 for mls: on the sample morph (a strong deformation)
    /// positions then stay within 0.38 px (tps) and 0.48 px (mls-rigid) of exact, 99% of pixels
    /// within 0.07 and 0.10 px. README has the whole table.
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub grid_step: Option<u32>,
}

impl MethodArgs {
    /// The method, given whether grid files were passed.
    pub fn method(&self, grids: bool) -> anyhow::Result<Method> {
        let m = self.method.unwrap_or(if grids {
            Method::Mesh
        } else {
            Method::Triangles
        });
        if grids != (m == Method::Mesh) {
            anyhow::bail!(if grids {
                "grid files go with --method mesh; the other methods read point files"
            } else {
                "--method mesh reads control grids: give the two grid files (see `warpmorph grid`)"
            });
        }
        if !(self.smooth.is_finite() && self.smooth >= 0.0) {
            anyhow::bail!("--smooth {}: must be a number >= 0", self.smooth);
        }
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            anyhow::bail!("--alpha {}: must be a number > 0", self.alpha);
        }
        Ok(m)
    }

    /// The node spacing of the evaluated field for method `m`.
    pub fn grid_step(&self, m: Method) -> usize {
        let default = if m == Method::Tps { 4 } else { 2 };
        self.grid_step.map_or(default, |s| s as usize)
    }

    /// The scattered-point interpolation of a tps or mls method.
    pub fn scattered(&self, m: Method) -> Option<warpmorph::warp::scattered::Scattered> {
        use warpmorph::warp::mls::MlsKind;
        use warpmorph::warp::scattered::Scattered;
        let mls = |kind| {
            Some(Scattered::Mls {
                kind,
                alpha: self.alpha,
            })
        };
        match m {
            Method::Tps => Some(Scattered::Tps {
                smooth: self.smooth,
            }),
            Method::MlsAffine => mls(MlsKind::Affine),
            Method::MlsSimilarity => mls(MlsKind::Similarity),
            Method::MlsRigid => mls(MlsKind::Rigid),
            Method::Triangles | Method::Mesh => None,
        }
    }
}

/// A `#rrggbb` colour option as straight RGBA in [0, 1].
pub fn parse_colour(text: &str) -> anyhow::Result<[f32; 4]> {
    let h = text.trim_start_matches('#');
    let v = (h.len() == 6)
        .then(|| u32::from_str_radix(h, 16).ok())
        .flatten()
        .ok_or_else(|| anyhow::anyhow!("--background '{text}': expected #rrggbb"))?;
    let c = |s: u32| ((v >> s) & 255) as f32 / 255.0;
    Ok([c(16), c(8), c(0), 1.0])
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
            "warpmorph: warning: ... and {} more like these",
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
        Command::Grid(a) => grid::run(a),
        Command::Deform(a) => deform::run(a),
        Command::Tween(a) => tween::run(a),
        Command::Align(a) => tween::run_align(a),
    }
}
