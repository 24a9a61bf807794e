//! `warpmorph deform`.

use super::{run_job, AnimateArgs, Common, DrawArgs, MethodArgs, SequenceArgs};
use crate::ops::{deform, Correspond, DeformJob, DeformerSpec, FfdSpec};
use anyhow::{bail, Context};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::geom::{Point, Vec2};

/// Deform an image or an SVG drawing by one or more deformers, applied in the order given.
///
/// --lattice REST MOVED: 2D grid deformation (grid files as for `warpmorph grid`); each point is
/// located in its rest cell and mapped bilinearly into the moved cell; every pixel must lie in
/// some cell. --ffd LATTICE --frame x0,y0,sx,sy,tx,ty: free-form deformation (Sederberg-Parry)
/// on the frame P0 + sS + tT, s, t in [0, 1]; LATTICE is a grid file of (l+1) x (m+1) moved
/// control points for degrees l, m (1 to 256); points outside the frame stay where they are.
/// --polyline REST MOVED: point files of one polyline before and after; points keep their
/// relative place along their nearest segment and their distance from it. --pull x,y --by dx,dy
/// [--range n] [--power k]: the mesh vertex nearest (x, y) moves by (dx, dy), a vertex i rings
/// away by (1 - (i/(n+1))^k)·D (rings of the image mesh, or pixels with --euclidean).
/// --from A.txt --to B.txt [--method tps|mls-*|triangles] or --from-grid G1 --to-grid G2: a
/// warp of the points (or grid), as `warpmorph warp` makes it.
///
/// The image is laid on a fine mesh whose vertices the deformers move, drawn by the seam-free
/// piecewise-affine engine; --mesh-step sets its spacing (default: predicted from the measured
/// error so it stays within 0.25 px of a smooth map; 4 px for pulls and maps with jumps). An SVG
/// drawing has its outline vertices moved instead, edges split adaptively (--tolerance), and is
/// rendered (tiny-skia) or written as SVG. --frames N --out DIR animates from rest (t = 0) to the
/// full deformation (t = 1) with --ease.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph deform face.png --lattice g.txt g-moved.txt -o out.png\n  warpmorph deform face.png --ffd c.txt --frame 100,80,300,0,0,200 \\\n      --pull 250,180 --by 0,-30 --range 6 --power 2 -o out.png\n  warpmorph deform snake.svg --polyline spine.txt spine-bent.txt \\\n      --frames 24 --out frames/\n  warpmorph deform drawing.svg --method tps --from a.txt --to b.txt \\\n      -o moved.svg"
)]
pub struct DeformArgs {
    /// The image (PNG or any format the image crate reads), or an SVG drawing (its coordinates,
    /// and the deformers', are then SVG user units).
    pub input: PathBuf,
    /// 2D grid deformation: rest grid file, moved grid file.
    #[arg(long, num_args = 2, value_names = ["REST", "MOVED"], action = clap::ArgAction::Append)]
    pub lattice: Vec<PathBuf>,
    /// Free-form deformation: grid file of the moved control lattice ((l+1) x (m+1)).
    #[arg(long, value_name = "LATTICE", action = clap::ArgAction::Append)]
    pub ffd: Vec<PathBuf>,
    /// A hierarchical FFD nested in the --ffd before it: its control lattice, with its --frame in
    /// that FFD's local (s, t) units (0..1), so it moves with its parent.
    #[arg(long, value_name = "LATTICE", action = clap::ArgAction::Append)]
    pub ffd_inner: Vec<PathBuf>,
    /// The frame of each --ffd and --ffd-inner, in order: x0,y0,sx,sy,tx,ty (origin, S, T).
    #[arg(long, value_name = "X0,Y0,SX,SY,TX,TY", action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub frame: Vec<String>,
    /// Polyline deformation: rest polyline, moved polyline (point files, same count).
    #[arg(long, num_args = 2, value_names = ["REST", "MOVED"], action = clap::ArgAction::Append)]
    pub polyline: Vec<PathBuf>,
    /// Pick the mesh vertex nearest x,y and pull it (with --by).
    #[arg(long, value_name = "X,Y", action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub pull: Vec<String>,
    /// The displacement of each --pull, in order.
    #[arg(long, value_name = "DX,DY", action = clap::ArgAction::Append, allow_hyphen_values = true)]
    pub by: Vec<String>,
    /// Range n of each --pull (rings; pixels with --euclidean; default 10); the last one given
    /// applies to later pulls too.
    #[arg(long, value_name = "N", action = clap::ArgAction::Append)]
    pub range: Vec<f64>,
    /// Falloff power k >= 0 of each --pull (1 linear, the default; > 1 more elastic), like
    /// --range.
    #[arg(long, value_name = "K", action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub power: Vec<f64>,
    /// Pulls fall off with Euclidean distance in pixels instead of mesh rings.
    #[arg(long)]
    pub euclidean: bool,
    /// A warp: points in the input (with --to).
    #[arg(long, value_name = "FILE", requires = "to")]
    pub from: Option<PathBuf>,
    /// Where the --from points go.
    #[arg(long, value_name = "FILE", requires = "from")]
    pub to: Option<PathBuf>,
    /// A spline-grid warp: control grid in the input (with --to-grid).
    #[arg(long, value_name = "FILE", requires = "to_grid", conflicts_with_all = ["from", "to"])]
    pub from_grid: Option<PathBuf>,
    /// Where the --from-grid grid goes.
    #[arg(long, value_name = "FILE", requires = "from_grid")]
    pub to_grid: Option<PathBuf>,
    /// The warp of --from/--to adds no border points (of the image, or the SVG canvas).
    #[arg(long)]
    pub no_border: bool,
    #[command(flatten)]
    pub method: MethodArgs,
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
    /// Spacing of the image mesh in pixels.
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub mesh_step: Option<u32>,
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

fn numbers(text: &str, n: usize, what: &str) -> anyhow::Result<Vec<f64>> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()
        .filter(|v: &Vec<f64>| v.len() == n && v.iter().all(|x| x.is_finite()))
        .with_context(|| format!("{what} '{text}': expected {n} comma-separated numbers"))?;
    Ok(v)
}

/// The deformer flags in the order given, as (command-line index, flag, occurrence).
fn order(m: &clap::ArgMatches) -> Vec<(usize, &'static str, usize)> {
    let mut out = Vec::new();
    for id in [
        "lattice",
        "ffd",
        "ffd_inner",
        "polyline",
        "pull",
        "from",
        "from_grid",
    ] {
        if let Some(idx) = m.indices_of(id) {
            let idx: Vec<usize> = idx.collect();
            // Two-value flags report both values' indices: one occurrence per pair.
            let per = if id == "lattice" || id == "polyline" {
                2
            } else {
                1
            };
            for (k, chunk) in idx.chunks(per).enumerate() {
                out.push((chunk[0], id, k));
            }
        }
    }
    out.sort();
    out
}

fn specs(args: &DeformArgs, m: &clap::ArgMatches) -> anyhow::Result<Vec<DeformerSpec>> {
    let kinds = order(m);
    let count = |k: &str| kinds.iter().filter(|x| x.1 == k).count();
    let ffds = count("ffd") + count("ffd_inner");
    if ffds != args.frame.len() {
        bail!(
            "{ffds} --ffd/--ffd-inner but {} --frame: give one --frame x0,y0,sx,sy,tx,ty per FFD, in order",
            args.frame.len()
        );
    }
    if count("pull") != args.by.len() {
        bail!(
            "{} --pull but {} --by: give one --by dx,dy per --pull",
            count("pull"),
            args.by.len()
        );
    }
    if kinds.is_empty() {
        bail!("no deformer given: use --lattice, --ffd, --polyline, --pull or --from/--to (see --help)");
    }
    let mut frames = args.frame.iter();
    let mut seen_ffd = false;
    let mut out = Vec::new();
    for (_, kind, k) in kinds {
        out.push(match kind {
            "lattice" => DeformerSpec::Lattice {
                rest: args.lattice[2 * k].clone(),
                moved: args.lattice[2 * k + 1].clone(),
            },
            "polyline" => DeformerSpec::Polyline {
                rest: args.polyline[2 * k].clone(),
                moved: args.polyline[2 * k + 1].clone(),
            },
            "ffd" | "ffd_inner" => {
                let inner = kind == "ffd_inner";
                let lattice = if inner {
                    &args.ffd_inner[k]
                } else {
                    &args.ffd[k]
                };
                if inner && !seen_ffd {
                    bail!(
                        "--ffd-inner {} must follow the --ffd it nests in",
                        lattice.display()
                    );
                }
                seen_ffd |= !inner;
                let f = numbers(frames.next().expect("counted"), 6, "--frame")?;
                DeformerSpec::Ffd(FfdSpec {
                    lattice: lattice.clone(),
                    frame: [f[0], f[1], f[2], f[3], f[4], f[5]],
                    inner,
                })
            }
            "pull" => {
                let at = numbers(&args.pull[k], 2, "--pull")?;
                let by = numbers(&args.by[k], 2, "--by")?;
                let pick =
                    |v: &[f64], default: f64| v.get(k).or(v.last()).copied().unwrap_or(default);
                DeformerSpec::Pull {
                    at: Point::new(at[0], at[1]),
                    by: Vec2::new(by[0], by[1]),
                    range: pick(&args.range, 10.0),
                    power: pick(&args.power, 1.0),
                    euclidean: args.euclidean,
                }
            }
            "from" => DeformerSpec::Warp {
                correspond: Correspond::Points {
                    a: args.from.clone().expect("present"),
                    b: args.to.clone().expect("required with --from"),
                },
                method: args.method.method(),
                options: args.method.options(),
                border: !args.no_border,
            },
            "from_grid" => DeformerSpec::Warp {
                correspond: Correspond::Grids {
                    a: args.from_grid.clone().expect("present"),
                    b: args.to_grid.clone().expect("required with --from-grid"),
                },
                method: args.method.method(),
                options: args.method.options(),
                border: false,
            },
            _ => unreachable!("listed above"),
        });
    }
    Ok(out)
}

/// Runs `warpmorph deform`.
pub fn run(args: DeformArgs, matches: &clap::ArgMatches) -> anyhow::Result<ExitCode> {
    let deformers = specs(&args, matches)?;
    if args.from.is_some() || args.from_grid.is_some() {
        args.method.warn_unused(if args.from_grid.is_some() {
            crate::ops::Inputs::Grids
        } else {
            crate::ops::Inputs::Points
        });
    } else if args.method.method.is_some() {
        super::warn_flags("--method applies to a warp of --from/--to or --from-grid/--to-grid; it is ignored here");
    }
    let svg_input = args
        .input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if !svg_input {
        let flattened = args.sequence.frames.animated.video.is_some()
            || args.sequence.frames.animated.sheet.is_some();
        if args.draw.background.is_some()
            && !flattened
            && !args.output.as_ref().is_some_and(|p| {
                p.extension().is_some_and(|e| {
                    e.eq_ignore_ascii_case("jpg") || e.eq_ignore_ascii_case("jpeg")
                })
            })
        {
            super::warn_flags(
                "--background applies to SVG input (and JPEG, --video and --sheet output); it is ignored here",
            );
        }
        if args.draw.tolerance != 0.25 {
            super::warn_flags(
                "--tolerance applies to SVG input; images use --mesh-step; it is ignored here",
            );
        }
        if args.draw.svg {
            super::warn_flags("--svg applies to SVG input; it is ignored here");
        }
    } else if args.mesh_step.is_some() {
        super::warn_flags(
            "--mesh-step applies to image input; SVG outlines use --tolerance; it is ignored here",
        );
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
    let job = DeformJob {
        input: args.input.clone(),
        deformers,
        mesh_step: args.mesh_step.map(|s| s as usize),
        tolerance: args.draw.tolerance,
        filter: args.draw.filter,
        background: args.draw.background,
        output,
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "deforming", |r| deform(&job, r))?;
    Ok(ExitCode::SUCCESS)
}
