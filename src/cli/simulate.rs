//! `warpmorph simulate`.

use super::{run_job, Common, DrawArgs, SliceArgs};
use crate::ops::{simulate, Output, SimOutput, SimulateJob};
use anyhow::bail;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::physics::{Material, Pin, SimSettings};

/// Let an image or an SVG drawing bend, fall, hang, bounce and drip as elastic bodies, in
/// physical units.
///
/// The body (an image's pixels with alpha above 0, the whole frame when opaque; each filled
/// element of a drawing is a body of its own) is meshed by a constrained Delaunay refinement
/// and simulated as a plane-stress sheet of a real material: Young's modulus (--young, Pa),
/// Poisson's ratio (--poisson), density (--density, kg/m³) and thickness (--thickness, m), or a
/// named --material; --px-per-metre sets the scale (default 100: a 512-pixel image is 5.12 m
/// wide). Quadratic finite elements (stable neo-Hookean energy) moved by Newmark steps, each
/// solved to a residual tolerance, so the motion does not depend on --mesh-size or --substeps
/// beyond a percent or two. Gravity (default 9.81 m/s² at the scale), Rayleigh damping
/// (--damping, --damping-stiffness), pins (--pin X,Y: the nearest vertex; --pin X0,Y0,X1,Y1:
/// every node in the rectangle, a clamped edge), a ground line and walls with friction, contacts
/// between bodies, plasticity (--plastic). Frame 0 is the rest state (the input bit for bit);
/// the run is simulated before a frame is written, so one that blows up writes nothing.
/// --static writes the equilibrium under the loads and pins instead, as one image or SVG (-o).
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Materials (--material; E, ν, ρ, thickness): rubber 2 MPa 0.45 1100 kg/m³ 2 mm, gel 50 kPa 0.45 1000 5 mm, leather 20 MPa 0.4 900 2 mm, cardboard 1 GPa 0.3 700 1 mm, steel-sheet 200 GPa 0.3 7850 0.5 mm, cloth 5 MPa 0.3 300 0.5 mm.\n\nExamples:\n  warpmorph simulate samples/physics/beam.svg --pin 40,60,41,90 --material leather --frames 90 --out beam/\n  warpmorph simulate samples/physics/beam.svg --pin 40,60,41,90 --young 2e7 --static -o rest.svg\n  warpmorph simulate samples/astronaut.png --pin 0,0 --pin 511,0 --material cloth --frames 120 --pad 100 --out cloth/"
)]
pub struct SimulateArgs {
    /// The image or SVG drawing.
    pub input: PathBuf,
    /// Pin the vertex nearest X,Y, or every node inside the rectangle X0,Y0,X1,Y1 (any count).
    #[arg(long, value_name = "X,Y", action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub pin: Vec<String>,
    /// A named material (see below); --young, --poisson, --density and --thickness override
    /// its values.
    #[arg(long, value_name = "NAME", default_value = "rubber")]
    pub material: String,
    /// Young's modulus E, pascals.
    #[arg(long, value_name = "PA")]
    pub young: Option<f64>,
    /// Poisson's ratio ν, from 0 up to (not including) 0.5.
    #[arg(long, value_name = "NU")]
    pub poisson: Option<f64>,
    /// Density ρ, kg/m³.
    #[arg(long, value_name = "KG_M3")]
    pub density: Option<f64>,
    /// Thickness of the sheet out of the picture's plane, metres.
    #[arg(long, value_name = "M")]
    pub thickness: Option<f64>,
    /// The scale: pixels per metre.
    #[arg(long, default_value_t = 100.0, value_name = "S")]
    pub px_per_metre: f64,
    /// Gravity gx,gy in pixels/s², y down (default: 9.81 m/s² down at the scale, 0,981 at 100
    /// pixels per metre).
    #[arg(long, value_name = "GX,GY", allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// A ground line at y = Y.
    #[arg(long, value_name = "Y")]
    pub ground: Option<f64>,
    /// Walls at x = XL and x = XR.
    #[arg(long, value_name = "XL,XR", allow_hyphen_values = true)]
    pub walls: Option<String>,
    /// Coulomb friction at the ground, the walls and between bodies.
    #[arg(long, default_value_t = 0.5)]
    pub friction: f64,
    /// Mass-proportional Rayleigh damping α, 1/s (a drag on every velocity).
    #[arg(long, default_value_t = 0.5, value_name = "ALPHA")]
    pub damping: f64,
    /// Stiffness-proportional Rayleigh damping β, seconds (a viscosity: damps a vibration of
    /// frequency ω by the ratio βω/2, so fast ones most).
    #[arg(long, default_value_t = 1e-3, value_name = "BETA")]
    pub damping_stiffness: f64,
    /// Plastic yield: a stretch beyond it becomes rest shape (the body drips and stays drawn
    /// out).
    #[arg(long, value_name = "YIELD")]
    pub plastic: Option<f64>,
    /// Substeps per frame (default: enough that the slowest vibration is resolved, ω₁h ≤ 0.4,
    /// at least 2).
    #[arg(long, value_name = "N")]
    pub substeps: Option<u32>,
    /// Frames per second: the time step is 1/fps (and the GIF's rate).
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Frames to render (frame 0 is the rest state).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000), required_unless_present = "static_")]
    pub frames: Option<u64>,
    /// Folder of the frames (created if missing).
    #[arg(long, value_name = "DIR", required_unless_present = "static_")]
    pub out: Option<PathBuf>,
    /// Write the equilibrium under the loads and pins (every body must be pinned) to -o
    /// instead of frames.
    #[arg(long = "static", id = "static_", requires = "output", conflicts_with_all = ["frames", "out"])]
    pub static_: bool,
    /// The file of --static: .png or .jpg, or for SVG input also .svg.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        requires = "static_"
    )]
    pub output: Option<PathBuf>,
    /// Folder where checkpoints are kept (every 24 frames; created if missing): a --slice
    /// starts from the nearest one at or before it instead of from frame 0. They are named by
    /// a fingerprint of everything that decides the run, so a stale one is never used.
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    /// Target edge length of the body mesh in pixels (default: about 3000 vertices).
    #[arg(long, value_name = "PX")]
    pub mesh_size: Option<f64>,
    /// Pixels added on every side of the canvas, for bodies that leave it.
    #[arg(long, default_value_t = 0, value_name = "PX")]
    pub pad: u32,
    /// Gone: the material is --young (or --material); see README, Elastic dynamics.
    #[arg(long, hide = true, value_name = "K")]
    pub stiffness: Option<String>,
    /// Gone: bending follows from --young and the shape.
    #[arg(long, hide = true, value_name = "K")]
    pub bend_stiffness: Option<String>,
    #[command(flatten)]
    pub draw: DrawArgs,
    #[command(flatten)]
    pub frames_out: SliceArgs,
    #[command(flatten)]
    pub common: Common,
}

fn numbers(flag: &str, text: &str) -> anyhow::Result<Vec<f64>> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .unwrap_or_default();
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        bail!("{flag} {text}: expected finite numbers separated by commas");
    }
    Ok(v)
}

fn pair(flag: &str, text: &str) -> anyhow::Result<(f64, f64)> {
    match numbers(flag, text)?[..] {
        [a, b] => Ok((a, b)),
        _ => bail!("{flag} {text}: expected two finite numbers a,b"),
    }
}

/// `X,Y` or `X0,Y0,X1,Y1`.
fn pin(text: &str) -> anyhow::Result<Pin> {
    match numbers("--pin", text)?[..] {
        [x, y] => Ok(Pin::Point(Point::new(x, y))),
        [x0, y0, x1, y1] => Ok(Pin::Rect {
            min: Point::new(x0.min(x1), y0.min(y1)),
            max: Point::new(x0.max(x1), y0.max(y1)),
        }),
        _ => bail!("--pin {text}: expected X,Y (a point) or X0,Y0,X1,Y1 (a rectangle)"),
    }
}

/// The material: the preset, then the values given.
fn material(args: &SimulateArgs) -> anyhow::Result<Material> {
    let mut m = Material::preset(&args.material).map_err(|e| anyhow::anyhow!("--material: {e}"))?;
    m.young = args.young.unwrap_or(m.young);
    m.poisson = args.poisson.unwrap_or(m.poisson);
    m.density = args.density.unwrap_or(m.density);
    m.thickness = args.thickness.unwrap_or(m.thickness);
    m.check()?;
    Ok(m)
}

/// Runs `simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    if args.stiffness.is_some() || args.bend_stiffness.is_some() {
        bail!(
            "--stiffness and --bend-stiffness are gone: bodies are now real materials; give --young E (Pa) and --poisson, or --material rubber|gel|leather|cardboard|steel-sheet|cloth (README, Elastic dynamics)"
        );
    }
    let material = material(&args)?;
    if !(args.px_per_metre.is_finite() && args.px_per_metre > 0.0) {
        bail!(
            "--px-per-metre {}: expected a positive number of pixels per metre",
            args.px_per_metre
        );
    }
    let gravity = match &args.gravity {
        Some(g) => {
            let (gx, gy) = pair("--gravity", g)?;
            Vec2::new(gx, gy)
        }
        None => Vec2::new(0.0, 9.81 * args.px_per_metre),
    };
    let pins = args
        .pin
        .iter()
        .map(|p| pin(p))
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
    let output = if args.static_ {
        let path = args.output.clone().expect("clap requires -o with --static");
        SimOutput::Equilibrium(Output::Image {
            path,
            t: 1.0,
            quality: 90,
            background: super::matte(args.draw.background),
        })
    } else {
        let frames = args.frames.expect("clap requires --frames");
        if let Some(sl) = &args.frames_out.slice {
            if *sl.end() as u64 >= frames {
                bail!(
                    "--slice {}..{}: the run has frames 0..{}",
                    sl.start(),
                    sl.end(),
                    frames - 1
                );
            }
        }
        let out = args.out.clone().expect("clap requires --out");
        let mut sequence = args
            .frames_out
            .sequence(frames as usize, out, args.draw.svg, args.fps);
        sequence.outputs.matte = super::matte(args.draw.background);
        SimOutput::Frames(sequence)
    };
    let job = SimulateJob {
        input: args.input.clone(),
        pins,
        settings: SimSettings {
            material,
            px_per_metre: args.px_per_metre,
            gravity,
            damping: args.damping,
            damping_stiffness: args.damping_stiffness,
            friction: args.friction,
            substeps: args.substeps.map(|n| n as usize),
            fps: args.fps,
            ground: args.ground,
            walls,
            plastic: args.plastic,
            ..SimSettings::default()
        },
        mesh_size: args.mesh_size,
        pad: args.pad,
        output,
        cache: args.cache.clone(),
        tolerance: args.draw.tolerance,
        filter: args.draw.filter,
        background: args.draw.background,
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "simulating", |r| simulate(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
