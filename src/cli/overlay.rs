//! `warpmorph overlay`.

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::io::image::{load, save_png};
use warpmorph::io::points::{Correspondence, PointFile};
use warpmorph::job::{build_mesh, fold_warnings, MeshKind};

/// Draw an image's points (numbered) and their Delaunay mesh over it, to check them.
///
/// Points are numbered from 1 in file order.
/// With --points-b, the mesh drawn is the one `morph` uses (Delaunay of the mean of both sets,
/// drawn at this image's positions) and triangles that fold over between the two are drawn red.
/// Border points are drawn blue, unnumbered.
#[derive(Args, Debug)]
#[command(
    after_help = "Example:\n  warpmorph overlay a.png --points a.txt --points-b b.txt -o mesh.png"
)]
pub struct OverlayArgs {
    /// The image.
    pub image: PathBuf,
    /// Its points.
    #[arg(long, value_name = "FILE")]
    pub points: PathBuf,
    /// The corresponding points of the other image of a morph.
    #[arg(long, value_name = "FILE")]
    pub points_b: Option<PathBuf>,
    /// Leave out the 8 border points.
    #[arg(long)]
    pub no_border: bool,
    /// Output PNG.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: PathBuf,
}

/// Runs `warpmorph overlay`.
pub fn run(args: OverlayArgs) -> anyhow::Result<ExitCode> {
    let img = load(&args.image)?;
    let (w, h) = img.image.dimensions();
    let pa = PointFile::read(&args.points)?;
    pa.check_inside(w, h)?;
    let labelled = pa.points.len();
    let pb = match &args.points_b {
        Some(p) => {
            let f = PointFile::read(p)?;
            f.check_inside(w, h)?;
            f
        }
        None => pa.clone(),
    };
    let mut points = Correspondence::new(pa, pb)?;
    if !args.no_border {
        points = points.with_border(w, h);
    }
    let mesh = build_mesh(&points, MeshKind::Morph)?;
    let folds = if args.points_b.is_some() {
        super::print_warnings(&fold_warnings(&points, &mesh, "A", "B"));
        mesh.fold_overs()
    } else {
        Vec::new()
    };
    let out = warpmorph::overlay::draw_overlay(
        &img.image,
        &mesh.points_a,
        &mesh.triangles,
        labelled,
        &folds,
    );
    save_png(&args.output, &out, img.has_alpha)?;
    Ok(ExitCode::SUCCESS)
}
