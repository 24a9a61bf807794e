//! `warpmorph deform`.

use super::{with_threads, Common};
use anyhow::{bail, Context};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use warpmorph::deform::{
    deform_image, folded_triangles, image_mesh, Chain, Deformer, Ffd, Frame, Lattice,
    PolylineDeform, Pull,
};
use warpmorph::ease::Ease;
use warpmorph::geom::{Point, Vec2};
use warpmorph::io::frames::{write_sequence, SequenceOutput};
use warpmorph::io::grid::Grid;
use warpmorph::io::points::PointFile;

/// Deform an image by one or more deformers, applied in the order given.
///
/// --lattice REST MOVED: 2D grid deformation (grid files as for `warpmorph grid`); each point is
/// located in its rest cell and mapped bilinearly into the moved cell; every pixel must lie in
/// some cell. --ffd LATTICE --frame x0,y0,sx,sy,tx,ty: free-form deformation (Sederberg-Parry)
/// on the frame P0 + sS + tT, s, t in [0, 1]; LATTICE is a grid file of (l+1) x (m+1) moved
/// control points for degrees l, m; points outside the frame stay where they are. --polyline
/// REST MOVED: point files of one polyline before and after; points keep their relative place
/// along their nearest segment and their distance from it. --pull x,y --by dx,dy [--range n]
/// [--power k]: the mesh vertex nearest (x, y) moves by (dx, dy), a vertex i rings away by
/// (1 - (i/(n+1))^k)·D (rings of the image mesh, or pixels with --euclidean).
///
/// The image is laid on a fine mesh whose vertices the deformers move, drawn by the seam-free
/// piecewise-affine engine; --mesh-step sets its spacing (default: predicted from the measured
/// error so it stays within 0.25 px of a smooth map; 4 px for pulls and maps with jumps). An SVG
/// drawing has its outline vertices moved instead, edges split adaptively (--tolerance), and is
/// rendered (tiny-skia) or written as SVG. --frames N --out DIR animates from rest (t = 0) to the
/// full deformation (t = 1) with --ease.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph deform face.png --lattice g.txt g-moved.txt -o out.png\n  warpmorph deform face.png --ffd c.txt --frame 100,80,300,0,0,200 --pull 250,180 --by 0,-30 --range 6 --power 2 -o out.png\n  warpmorph deform snake.png --polyline spine.txt spine-bent.txt --frames 24 --out frames/"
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
    #[arg(long, value_name = "X0,Y0,SX,SY,TX,TY", action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub frame: Vec<String>,
    /// Polyline deformation: rest polyline, moved polyline (point files, same count).
    #[arg(long, num_args = 2, value_names = ["REST", "MOVED"], action = clap::ArgAction::Append)]
    pub polyline: Vec<PathBuf>,
    /// Pick the mesh vertex nearest x,y and pull it (with --by).
    #[arg(long, value_name = "X,Y", action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub pull: Vec<String>,
    /// The displacement of each --pull, in order.
    #[arg(long, value_name = "DX,DY", action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub by: Vec<String>,
    /// Range n of each --pull (rings; pixels with --euclidean); the last one given applies to
    /// later pulls too.
    #[arg(long, value_name = "N", action = clap::ArgAction::Append)]
    pub range: Vec<f64>,
    /// Falloff power k >= 0 of each --pull (1 linear, > 1 more elastic), like --range.
    #[arg(long, value_name = "K", action = clap::ArgAction::Append, allow_negative_numbers = true)]
    pub power: Vec<f64>,
    /// Pulls fall off with Euclidean distance in pixels instead of mesh rings.
    #[arg(long)]
    pub euclidean: bool,
    /// Output file: PNG, or for SVG input .png (rendered) or .svg (or use --frames and --out).
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        required_unless_present = "frames"
    )]
    pub output: Option<PathBuf>,
    /// Animate: N frames from rest to the full deformation.
    #[arg(long, value_name = "N", requires = "out", value_parser = clap::value_parser!(u32).range(2..))]
    pub frames: Option<u32>,
    /// Folder of the frames.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Ease of the animation.
    #[arg(long, default_value = "linear", value_name = "EASE")]
    pub ease: Ease,
    /// Spacing of the image mesh in pixels.
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub mesh_step: Option<u32>,
    /// SVG input: also write every frame as SVG beside the PNG.
    #[arg(long)]
    pub svg: bool,
    /// SVG input: how far, in user units, a deformed outline may stray from the exact deformed
    /// shape (edges are split where they bend more).
    #[arg(long, default_value_t = 0.25, value_name = "PX")]
    pub tolerance: f64,
    /// SVG input: background colour of rendered PNGs, #rrggbb (default transparent).
    #[arg(long, value_name = "#RRGGBB")]
    pub background: Option<String>,
    /// Reconstruction filter: nearest, bilinear or bicubic.
    #[arg(long, default_value = "bilinear", value_name = "NAME")]
    pub filter: warpmorph::raster::Filter,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Lattice,
    Ffd,
    FfdInner,
    Polyline,
    Pull,
}

/// The deformer flags in the order the user wrote them.
fn order() -> Vec<Kind> {
    std::env::args()
        .filter_map(|a| {
            let name = a.split('=').next().unwrap_or("").to_string();
            match name.as_str() {
                "--lattice" => Some(Kind::Lattice),
                "--ffd" => Some(Kind::Ffd),
                "--ffd-inner" => Some(Kind::FfdInner),
                "--polyline" => Some(Kind::Polyline),
                "--pull" => Some(Kind::Pull),
                _ => None,
            }
        })
        .collect()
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

fn read_polyline(p: &Path) -> anyhow::Result<Vec<Point>> {
    Ok(PointFile::read(p)?.points)
}

fn build_chain(args: &DeformArgs) -> anyhow::Result<Chain> {
    let kinds = order();
    let count = |k| kinds.iter().filter(|&&x| x == k).count();
    let ffds = count(Kind::Ffd) + count(Kind::FfdInner);
    if ffds != args.frame.len() {
        bail!(
            "{ffds} --ffd/--ffd-inner but {} --frame: give one --frame x0,y0,sx,sy,tx,ty per FFD, in order",
            args.frame.len()
        );
    }
    if count(Kind::Pull) != args.by.len() {
        bail!(
            "{} --pull but {} --by: give one --by dx,dy per --pull",
            count(Kind::Pull),
            args.by.len()
        );
    }
    if kinds.is_empty() {
        bail!("no deformer given: use --lattice, --ffd, --polyline or --pull (see --help)");
    }
    let (mut li, mut fi, mut ii, mut ri, mut pi, mut ui) = (0, 0, 0, 0, 0, 0);
    let mut chain = Vec::new();
    for k in kinds {
        match k {
            Kind::Lattice => {
                let (rest_p, moved_p) = (&args.lattice[2 * li], &args.lattice[2 * li + 1]);
                li += 1;
                let (rest, moved) = (Grid::read(rest_p)?, Grid::read(moved_p)?);
                rest.check_same_size(
                    &rest_p.display().to_string(),
                    &moved,
                    &moved_p.display().to_string(),
                )?;
                chain.push(Deformer::Lattice(Lattice::new(rest, moved)));
            }
            Kind::Ffd | Kind::FfdInner => {
                let path = if k == Kind::Ffd {
                    &args.ffd[fi]
                } else {
                    &args.ffd_inner[ii]
                };
                let f = numbers(&args.frame[ri], 6, "--frame")?;
                let frame = Frame::new(
                    Point::new(f[0], f[1]),
                    Vec2::new(f[2], f[3]),
                    Vec2::new(f[4], f[5]),
                )
                .with_context(|| format!("--frame {}", args.frame[ri]))?;
                ri += 1;
                let g = Grid::read(path)?;
                let ffd = Ffd::new(frame, g.cols - 1, g.rows - 1, g.points);
                if k == Kind::Ffd {
                    fi += 1;
                    chain.push(Deformer::Ffd(ffd));
                } else {
                    ii += 1;
                    match chain.last_mut() {
                        Some(Deformer::Ffd(parent)) => *parent = parent.clone().with_child(ffd),
                        _ => bail!(
                            "--ffd-inner {} must follow the --ffd it nests in",
                            path.display()
                        ),
                    }
                }
            }
            Kind::Polyline => {
                let (rest_p, moved_p) = (&args.polyline[2 * pi], &args.polyline[2 * pi + 1]);
                pi += 1;
                let d = PolylineDeform::new(read_polyline(rest_p)?, read_polyline(moved_p)?)
                    .with_context(|| {
                        format!("--polyline {} {}", rest_p.display(), moved_p.display())
                    })?;
                chain.push(Deformer::Polyline(d));
            }
            Kind::Pull => {
                let at = numbers(&args.pull[ui], 2, "--pull")?;
                let by = numbers(&args.by[ui], 2, "--by")?;
                let pick =
                    |v: &[f64], default: f64| v.get(ui).or(v.last()).copied().unwrap_or(default);
                let (range, power) = (pick(&args.range, 10.0), pick(&args.power, 1.0));
                ui += 1;
                let p = Pull::new(
                    Point::new(at[0], at[1]),
                    Vec2::new(by[0], by[1]),
                    range,
                    power,
                    args.euclidean,
                )
                .with_context(|| format!("--pull {}", args.pull[ui - 1]))?;
                chain.push(Deformer::Pull(p));
            }
        }
    }
    Ok(Chain(chain))
}

/// `deform` of an SVG drawing.
fn run_svg(args: &DeformArgs, chain: &Chain) -> anyhow::Result<ExitCode> {
    use warpmorph::shape::{deform::deform_drawing, render::render, svg};
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        bail!("--tolerance {}: must be a positive number", args.tolerance);
    }
    let drawing = svg::read_svg(&args.input)?;
    let background = args
        .background
        .as_deref()
        .map(super::parse_colour)
        .transpose()?;
    let shapes_at = |t: f64| deform_drawing(&drawing, &chain.at(t), args.tolerance);
    let full = shapes_at(1.0).map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
    match (args.frames, &args.out, &args.output) {
        (Some(n), Some(dir), _) => {
            let n = n as usize;
            std::fs::create_dir_all(dir)
                .with_context(|| format!("{}: cannot create", dir.display()))?;
            let out = SequenceOutput {
                dir,
                alpha: true,
                gif: None,
                fps: 25.0,
            };
            let frame = |k: usize| {
                let t = args.ease.apply(k as f64 / (n - 1) as f64);
                let d = shapes_at(t).expect("checked at t = 1");
                if args.svg {
                    let name = warpmorph::io::frames::frame_name(k, n).replace(".png", ".svg");
                    // A failed SVG write shows up as a missing file; PNG errors are reported.
                    let _ = warpmorph::io::atomic::write_atomic(
                        &dir.join(name),
                        svg::write_svg(&d).as_bytes(),
                    );
                }
                render(&d, background)
            };
            with_threads(args.common.threads, || {
                write_sequence(n, &out, frame, &|_| {})
            })??;
        }
        (_, _, Some(path)) => {
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
            {
                warpmorph::io::atomic::write_atomic(path, svg::write_svg(&full).as_bytes())
                    .with_context(|| format!("{}: cannot write", path.display()))?;
            } else {
                warpmorph::io::image::save_png(path, &render(&full, background), true)?;
            }
        }
        _ => bail!("give -o FILE, or --frames N with --out DIR"),
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `warpmorph deform`.
pub fn run(args: DeformArgs) -> anyhow::Result<ExitCode> {
    let chain = build_chain(&args)?;
    if args
        .input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        return run_svg(&args, &chain);
    }
    let img = warpmorph::io::image::load(&args.input)?;
    let (w, h) = (img.image.width() as usize, img.image.height() as usize);
    let step = args.mesh_step.map(|s| s as usize);
    let sampling = warpmorph::raster::Sampling {
        filter: args.filter,
        ..Default::default()
    };
    let mesh_at = |t: f64| {
        image_mesh(&chain.at(t), w, h, step, 0.25).map_err(|e| {
            anyhow::anyhow!(
                "{}: {e} (the lattice must cover every pixel of the image; `warpmorph grid` makes one that does)",
                args.input.display()
            )
        })
    };
    let render = |t: f64| -> anyhow::Result<image::RgbaImage> {
        let (mesh, moved) = mesh_at(t)?;
        Ok(deform_image(&img.image, true, &mesh, &moved, sampling))
    };
    // Check the full deformation (and its errors) before anything is written.
    let (mesh, moved) = mesh_at(1.0)?;
    let folds = folded_triangles(&mesh, &moved);
    if folds > 0 {
        super::print_warnings(&[format!(
            "{folds} of {} mesh triangles turn over: the deformation folds the image onto itself there (for a pull: a larger --range, a smaller --by or --power 1 softens it)",
            mesh.triangles.len()
        )]);
    }
    let full = with_threads(args.common.threads, || {
        deform_image(&img.image, true, &mesh, &moved, sampling)
    })?;
    let alpha = img.has_alpha || full.pixels().any(|p| p[3] < 255);
    match (args.frames, &args.out, &args.output) {
        (Some(n), Some(dir), _) => {
            let n = n as usize;
            let out = SequenceOutput {
                dir,
                alpha,
                gif: None,
                fps: 25.0,
            };
            let frame = |k: usize| {
                let t = args.ease.apply(k as f64 / (n - 1) as f64);
                render(t).expect("checked at t = 1")
            };
            with_threads(args.common.threads, || {
                write_sequence(n, &out, frame, &|_| {})
            })??;
        }
        (_, _, Some(path)) => warpmorph::io::image::save_png(path, &full, alpha)?,
        _ => bail!("give -o FILE, or --frames N with --out DIR"),
    }
    Ok(ExitCode::SUCCESS)
}
