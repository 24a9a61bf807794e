//! `warpmorph rubber`.

use super::{run_job, AnimateArgs, Common, DrawArgs, SequenceArgs};
use crate::ops::{rubber, RubberJob};
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::geom::Vec2;
use warpmorph_core::physics::RubberSettings;

/// Pull an image or an SVG drawing made of rubber by handles (a puppet warp).
///
/// The body (an image's pixels with alpha above 0, the whole frame when opaque; a drawing's
/// filled shapes, holes kept) is meshed by a quality constrained Delaunay refinement with the
/// handles as vertices. The mesh takes the pose that minimises E = E_stretch (as-rigid-as-
/// possible, cotangent weights, a rotation fitted per vertex) + w_bend·E_bend (the Laplacian of
/// the displacement) + w_spring·E_spring (a pull back to rest) + E_gravity (against --stiffness)
/// with the handles held at their moved positions; local/global iterations with the system
/// factored once (sparse Cholesky). The image is drawn through the deformed mesh by the
/// seam-free raster engine; an SVG drawing has its outline vertices carried by their rest
/// triangles. Every frame of --frames is solved from its own handle positions (rest to moved
/// with --ease), so frame 0 is the input bit for bit and slices equal a full run.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph rubber samples/astronaut.png --handles samples/astronaut-arm-rest.txt samples/astronaut-arm-raised.txt -o raised.png\n  warpmorph rubber photo.png --handles rest.txt moved.txt --frames 30 --out frames/ --ease smooth\n  warpmorph rubber drawing.svg --handles rest.txt moved.txt -o bent.svg"
)]
pub struct RubberArgs {
    /// The image (PNG, JPEG, …) or an SVG drawing (handles in its user units).
    pub input: PathBuf,
    /// Handle point files: where the handles are at rest, and where they go (same count).
    #[arg(long, num_args = 2, value_names = ["REST", "MOVED"], required = true)]
    pub handles: Vec<PathBuf>,
    /// Target edge length of the body mesh, in pixels (default: about 10 000 vertices).
    #[arg(long, value_name = "PX")]
    pub mesh_size: Option<f64>,
    /// Most local/global iterations (stops sooner when the energy changes by less than 1e-6).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub iterations: u32,
    /// w_bend: weight of the bending term (0: none).
    #[arg(long, default_value_t = 0.0, value_name = "W")]
    pub bend: f64,
    /// ARAP: w_spring, weight of the pull back to rest (default 0: none). Plate: K, the
    /// handles' springs (default 100).
    #[arg(long, value_name = "W")]
    pub spring: Option<f64>,
    /// The energy: arap (as-rigid-as-possible with the optional terms above) or plate (the
    /// lecture's functional of the displacement from the handles' rigid motion: --kappa,
    /// --sigma, --shear-modulus, --lambda, --spring, --gravity, --edge-force, --moment).
    #[arg(long, default_value = "arap", value_parser = ["arap", "plate"])]
    pub model: String,
    /// Plate: κ, the bending rigidity.
    #[arg(long, default_value_t = 1.0)]
    pub kappa: f64,
    /// Plate: σ, the Poisson ratio of the bending term (-1 to 0.5): how much a bend one way curves
    /// the plate the other way.
    #[arg(long, default_value_t = 0.3)]
    pub sigma: f64,
    /// Plate: G, the shear modulus of the stretching term.
    #[arg(long, default_value_t = 1.0)]
    pub shear_modulus: f64,
    /// Plate: λ, Lamé's first parameter of the stretching term.
    #[arg(long, default_value_t = 1.0)]
    pub lambda: f64,
    /// Plate: a force per unit length fx,fy on the boundary.
    #[arg(long, value_name = "FX,FY", allow_hyphen_values = true)]
    pub edge_force: Option<String>,
    /// Plate: a moment about the body's centroid, carried by the boundary.
    #[arg(long, default_value_t = 0.0)]
    pub moment: f64,
    /// Gravity gx,gy acting on the sheet (per unit area), against --stiffness.
    #[arg(long, value_name = "GX,GY", allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// What gravity works against (> 0).
    #[arg(long, default_value_t = 1.0, value_name = "K")]
    pub stiffness: f64,
    /// Output file: .png or .jpg, or for SVG input also .svg (or use --frames and --out).
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        required_unless_present = "frames",
        conflicts_with = "frames"
    )]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub animate: AnimateArgs,
    #[command(flatten)]
    pub draw: DrawArgs,
    /// JPEG quality (1-100) of a .jpg output.
    #[arg(long, default_value_t = 90, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub quality: u8,
    #[command(flatten)]
    pub sequence: SequenceArgs,
    #[command(flatten)]
    pub common: Common,
}

fn pair(flag: &str, text: Option<&String>) -> anyhow::Result<Vec2> {
    match text {
        None => Ok(Vec2::new(0.0, 0.0)),
        Some(text) => {
            let v: Vec<f64> = text
                .split(',')
                .filter_map(|s| s.trim().parse().ok())
                .collect();
            if v.len() != 2 || v.iter().any(|x: &f64| !x.is_finite()) {
                bail!("{flag} {text}: expected two finite numbers x,y");
            }
            Ok(Vec2::new(v[0], v[1]))
        }
    }
}

/// Runs `rubber`.
pub fn run(args: RubberArgs) -> anyhow::Result<ExitCode> {
    let gravity = pair("--gravity", args.gravity.as_ref())?;
    let edge_force = pair("--edge-force", args.edge_force.as_ref())?;
    let plate = args.model == "plate";
    let spring = args.spring.unwrap_or(if plate { 100.0 } else { 0.0 });
    for (flag, v, positive) in [
        ("--bend", args.bend, false),
        ("--spring", spring, plate),
        ("--kappa", args.kappa, false),
        ("--shear-modulus", args.shear_modulus, false),
        ("--lambda", args.lambda, false),
        ("--stiffness", args.stiffness, true),
        ("--tolerance", args.draw.tolerance, true),
    ] {
        if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
            let want = if positive {
                "a positive number"
            } else {
                "a number of 0 or more"
            };
            bail!("{flag} {v}: expected {want}");
        }
    }
    let output = args.animate.output(
        args.output.as_ref(),
        args.quality,
        args.draw
            .background
            .map_or([255, 255, 255], super::colour_bytes),
        &args.sequence,
        args.draw.svg,
    )?;
    let job = RubberJob {
        input: args.input.clone(),
        rest: args.handles[0].clone(),
        moved: args.handles[1].clone(),
        mesh_size: args.mesh_size,
        settings: RubberSettings {
            bend: args.bend,
            spring: if plate { 0.0 } else { spring },
            gravity,
            stiffness: args.stiffness,
            iterations: args.iterations as usize,
            tolerance: 1e-6,
        },
        plate: plate.then_some(warpmorph_core::physics::PlateSettings {
            kappa: args.kappa,
            sigma: args.sigma,
            shear: args.shear_modulus,
            lambda: args.lambda,
            spring,
            gravity,
            edge_force,
            moment: args.moment,
        }),
        tolerance: args.draw.tolerance,
        filter: args.draw.filter,
        background: args.draw.background,
        output,
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "pulling", |r| rubber(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
