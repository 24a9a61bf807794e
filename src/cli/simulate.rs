//! `warpmorph simulate`.

use super::{run_job, Common, DrawArgs, SliceArgs};
use crate::ops::{simulate, SimulateJob};
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::physics::SimSettings;

/// Let an image or an SVG drawing flex, fall, hang and drip as mass-spring bodies (XPBD).
///
/// The body (an image's pixels with alpha above 0, the whole frame when opaque; each filled
/// element of a drawing is a body of its own) is meshed by a constrained Delaunay refinement.
/// Masses sit at the vertices (--density times their area), distance constraints run along the
/// edges (--stiffness) and between the far vertices of neighbouring triangles (--bend-stiffness),
/// both as stiffness per unit mass (1/s²), so they do not change with --substeps or --fps.
/// Gravity, damping, pins (--pin x,y: the nearest vertex, within two mesh sizes), a ground line
/// and walls with friction, contacts between bodies, and plasticity (--plastic: a strain beyond
/// the yield is kept, so a soft body under gravity stretches and drips). A fixed time step of
/// 1/fps in --substeps substeps; frame 0 is the rest state (the input bit for bit). The frames are
/// rendered through the deformed meshes after the whole run, so a run that blows up writes
/// nothing.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph simulate samples/astronaut.png --pin 0,0 --pin 511,0 --gravity 0,980 --frames 120 --out frames/\n  warpmorph simulate samples/physics/blob.svg --gravity 0,600 --ground 400 --plastic 0.2 --frames 90 --out frames/ --svg"
)]
pub struct SimulateArgs {
    /// The image or SVG drawing.
    pub input: PathBuf,
    /// Pin the vertex nearest x,y (any count).
    #[arg(long, value_name = "X,Y", action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub pin: Vec<String>,
    /// Gravity gx,gy in pixels/s² (y down).
    #[arg(
        long,
        default_value = "0,980",
        value_name = "GX,GY",
        allow_hyphen_values = true
    )]
    pub gravity: String,
    /// A ground line at y = Y.
    #[arg(long, value_name = "Y")]
    pub ground: Option<f64>,
    /// Walls at x = XL and x = XR.
    #[arg(long, value_name = "XL,XR", allow_hyphen_values = true)]
    pub walls: Option<String>,
    /// Coulomb friction at the ground and walls.
    #[arg(long, default_value_t = 0.5)]
    pub friction: f64,
    /// Mass per unit area.
    #[arg(long, default_value_t = 1.0)]
    pub density: f64,
    /// Stiffness of the edges, per unit mass (1/s²).
    #[arg(long, default_value_t = 1e6)]
    pub stiffness: f64,
    /// Stiffness across neighbouring triangles (shear and bending), per unit mass (1/s²).
    #[arg(long, default_value_t = 1e4)]
    pub bend_stiffness: f64,
    /// Velocity damping (1/s).
    #[arg(long, default_value_t = 0.5)]
    pub damping: f64,
    /// Plastic yield: a strain beyond it is kept (dripping).
    #[arg(long, value_name = "YIELD")]
    pub plastic: Option<f64>,
    /// Substeps per frame.
    #[arg(long, default_value_t = 10)]
    pub substeps: u32,
    /// Frames per second: the time step is 1/fps (and the GIF's rate).
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Frames to render (frame 0 is the rest state).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub frames: u64,
    /// Folder of the frames (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Target edge length of the body mesh in pixels (default: about 3000 vertices).
    #[arg(long, value_name = "PX")]
    pub mesh_size: Option<f64>,
    /// Pixels added on every side of the canvas, for bodies that leave it.
    #[arg(long, default_value_t = 0, value_name = "PX")]
    pub pad: u32,
    #[command(flatten)]
    pub draw: DrawArgs,
    #[command(flatten)]
    pub frames_out: SliceArgs,
    #[command(flatten)]
    pub common: Common,
}

fn pair(flag: &str, text: &str) -> anyhow::Result<(f64, f64)> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .unwrap_or_default();
    if v.len() != 2 || v.iter().any(|x| !x.is_finite()) {
        bail!("{flag} {text}: expected two finite numbers a,b");
    }
    Ok((v[0], v[1]))
}

/// Runs `simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    let (gx, gy) = pair("--gravity", &args.gravity)?;
    let pins = args
        .pin
        .iter()
        .map(|p| pair("--pin", p).map(|(x, y)| Point::new(x, y)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let walls = args
        .walls
        .as_deref()
        .map(|w| pair("--walls", w))
        .transpose()?;
    if let Some(g) = args.ground {
        if !g.is_finite() {
            bail!("--ground {g}: expected a finite number");
        }
    }
    if let Some(sl) = &args.frames_out.slice {
        if *sl.end() as u64 >= args.frames {
            bail!(
                "--slice {}..{}: the run has frames 0..{}",
                sl.start(),
                sl.end(),
                args.frames - 1
            );
        }
    }
    let mut sequence = args.frames_out.sequence(
        args.frames as usize,
        args.out.clone(),
        args.draw.svg,
        args.fps,
    );
    sequence.outputs.matte = super::matte(args.draw.background);
    let job = SimulateJob {
        input: args.input.clone(),
        pins,
        settings: SimSettings {
            gravity: Vec2::new(gx, gy),
            density: args.density,
            stiffness: args.stiffness,
            bend_stiffness: args.bend_stiffness,
            damping: args.damping,
            friction: args.friction,
            substeps: args.substeps as usize,
            fps: args.fps,
            ground: args.ground,
            walls,
            plastic: args.plastic,
            radius: 1.0,
        },
        mesh_size: args.mesh_size,
        pad: args.pad,
        sequence,
        tolerance: args.draw.tolerance,
        filter: args.draw.filter,
        background: args.draw.background,
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "simulating", |r| simulate(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
