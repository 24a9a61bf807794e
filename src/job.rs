//! Whole operations as the command line runs them: files in, checked library values out.

use crate::error::Error;
use crate::io::grid::Grid;
use crate::io::image::{load, Loaded};
use crate::io::points::{Correspondence, PointFile};
use crate::mesh::Mesh;
use crate::warp::scattered::{Scattered, ScatteredMap};
use crate::warp::spline::{folded_cells, sampled_mesh, subdivisions};
use image::imageops::FilterType;
use std::path::Path;

/// A morph's inputs, read and checked: the two images (same size), their correspondence with the
/// border points added, the shared mesh, and warnings (fold-overs) for the user.
pub struct MorphInputs {
    /// Image A.
    pub a: Loaded,
    /// Image B (resized to A's size when asked).
    pub b: Loaded,
    /// The point pairs.
    pub points: Correspondence,
    /// The mesh over the mean points.
    pub mesh: Mesh,
    /// Messages worth showing: fold-overs.
    pub warnings: Vec<String>,
}

/// How to read a morph's or warp's points.
#[derive(Clone, Copy, Debug)]
pub struct PointOptions {
    /// Add the 8 border points.
    pub border: bool,
    /// Scale B (and its points) to A's size instead of refusing different sizes.
    pub resize: bool,
}

/// Reads both images and point files of a morph and builds its mesh.
pub fn morph_inputs(
    a_path: &Path,
    b_path: &Path,
    pa_path: &Path,
    pb_path: &Path,
    opts: PointOptions,
) -> Result<MorphInputs, Error> {
    let (a, b) = image_pair(a_path, b_path, opts.resize)?;
    let pa = PointFile::read(pa_path)?;
    let mut pb = PointFile::read(pb_path)?;
    if let Some((from, to)) = b.1 {
        pb.check_inside(from.0, from.1)?;
        pb.rescale(from, to);
    }
    let b = b.0;
    let (w, h) = a.image.dimensions();
    pa.check_inside(w, h)?;
    pb.check_inside(w, h)?;
    let mut points = Correspondence::new(pa, pb)?;
    if opts.border {
        points = points.with_border(w, h);
    }
    let mesh = build_mesh(&points, MeshKind::Morph)?;
    let warnings = fold_warnings(&points, &mesh, "A", "B");
    Ok(MorphInputs {
        a,
        b,
        points,
        mesh,
        warnings,
    })
}

/// Loads A and B; B of another size is refused, or with `resize` scaled to A's size (then the
/// scaling `(from, to)` is returned for B's points).
#[allow(clippy::type_complexity)]
fn image_pair(
    a_path: &Path,
    b_path: &Path,
    resize: bool,
) -> Result<(Loaded, (Loaded, Option<((u32, u32), (u32, u32))>)), Error> {
    let a = load(a_path)?;
    let mut b = load(b_path)?;
    let (aw, ah) = a.image.dimensions();
    let (bw, bh) = b.image.dimensions();
    if (aw, ah) == (bw, bh) {
        return Ok((a, (b, None)));
    }
    if !resize {
        return Err(Error::Input(format!(
            "{} is {aw}x{ah} but {} is {bw}x{bh}: give images of one size, or --resize to scale B to A",
            a_path.display(),
            b_path.display()
        )));
    }
    b.image = image::imageops::resize(&b.image, aw, ah, FilterType::CatmullRom);
    Ok((a, (b, Some(((bw, bh), (aw, ah))))))
}

/// Checks that a scattered method can be fitted to a correspondence, both ways.
pub fn check_scattered(points: &Correspondence, method: Scattered) -> Result<(), Error> {
    for (from, to) in [(&points.a, &points.b), (&points.b, &points.a)] {
        ScatteredMap::fit(method, from, to).map_err(|e| Error::Input(format!("{method}: {e}")))?;
    }
    Ok(())
}

/// How far, in pixels, the triangle mesh that renders a spline grid warp may stray from the
/// exact spline (the mesh is refined until it does not).
pub const GRID_MESH_TOLERANCE: f64 = 0.1;

/// A spline-grid warp or morph's inputs: images, the two grids, the fine mesh, fold warnings.
pub struct GridInputs {
    /// The (first) image.
    pub a: Loaded,
    /// The second image of a morph.
    pub b: Option<Loaded>,
    /// The mesh sampled from both grid surfaces (`points_a` on the first grid).
    pub mesh: Mesh,
    /// Whether the destination grid's border runs along the image border (so every pixel is
    /// covered at every t).
    pub covers: bool,
    /// Fold warnings.
    pub warnings: Vec<String>,
}

/// Reads the grids (and images) of a grid warp (`b_path` None) or grid morph.
pub fn grid_inputs(
    a_path: &Path,
    b_path: Option<&Path>,
    ga_path: &Path,
    gb_path: &Path,
    resize: bool,
) -> Result<GridInputs, Error> {
    let (a, b) = match b_path {
        Some(bp) => {
            let (a, (b, scale)) = image_pair(a_path, bp, resize)?;
            (a, Some((b, scale)))
        }
        None => (load(a_path)?, None),
    };
    let ga = Grid::read(ga_path)?;
    let mut gb = Grid::read(gb_path)?;
    ga.check_same_size(
        &ga_path.display().to_string(),
        &gb,
        &gb_path.display().to_string(),
    )?;
    let b = b.map(|(b, scale)| {
        if let Some((from, to)) = scale {
            let sx = to.0 as f64 / from.0 as f64;
            let sy = to.1 as f64 / from.1 as f64;
            for p in &mut gb.points {
                *p = crate::geom::Point::new((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5);
            }
        }
        b
    });
    let (w, h) = a.image.dimensions();
    let warnings = folded_cells(&ga, &gb)
        .into_iter()
        .map(|(i, j)| {
            format!(
                "grid cell (column {i}, row {j}) between points ({i},{j}) and ({},{}) turns over between {} and {}",
                i + 1,
                j + 1,
                ga_path.display(),
                gb_path.display()
            )
        })
        .collect();
    let covers = [&ga, &gb].iter().all(|g| grid_on_border(g, w, h));
    let sub = subdivisions(&ga, &gb, GRID_MESH_TOLERANCE);
    Ok(GridInputs {
        a,
        b,
        mesh: sampled_mesh(&ga, &gb, sub),
        covers,
        warnings,
    })
}

/// Whether the grid's outer points lie on the image's outer pixel centres, side by side.
fn grid_on_border(g: &Grid, w: u32, h: u32) -> bool {
    let (r, b) = ((w - 1) as f64, (h - 1) as f64);
    (0..g.rows).all(|j| g.at(0, j).x == 0.0 && g.at(g.cols - 1, j).x == r)
        && (0..g.cols).all(|i| g.at(i, 0).y == 0.0 && g.at(i, g.rows - 1).y == b)
}

/// A warp's inputs: the image, its source-to-destination correspondence, the mesh over the
/// destination points, warnings.
pub struct WarpInputs {
    /// The image.
    pub image: Loaded,
    /// Source (a) and destination (b) points.
    pub points: Correspondence,
    /// The mesh over the destination points.
    pub mesh: Mesh,
    /// Fold-over warnings.
    pub warnings: Vec<String>,
}

/// Reads a warp's image and point files and builds its mesh.
pub fn warp_inputs(
    img: &Path,
    from: &Path,
    to: &Path,
    opts: PointOptions,
) -> Result<WarpInputs, Error> {
    let image = load(img)?;
    let (w, h) = image.image.dimensions();
    let pa = PointFile::read(from)?;
    let pb = PointFile::read(to)?;
    pa.check_inside(w, h)?;
    pb.check_inside(w, h)?;
    let mut points = Correspondence::new(pa, pb)?;
    if opts.border {
        points = points.with_border(w, h);
    }
    let mesh = build_mesh(&points, MeshKind::Warp)?;
    let warnings = fold_warnings(&points, &mesh, "source", "destination");
    Ok(WarpInputs {
        image,
        points,
        mesh,
        warnings,
    })
}

/// Which triangulation a mesh uses.
#[derive(Clone, Copy, Debug)]
pub enum MeshKind {
    /// Delaunay of the mean points (morph).
    Morph,
    /// Delaunay of the destination points (warp).
    Warp,
}

/// Triangulates a correspondence, with errors told in terms of its files.
pub fn build_mesh(points: &Correspondence, kind: MeshKind) -> Result<Mesh, Error> {
    let (a, b) = (points.a.clone(), points.b.clone());
    let result = match kind {
        MeshKind::Morph => Mesh::for_morph(a, b),
        MeshKind::Warp => Mesh::for_warp(a, b),
    };
    result.map_err(|e| Error::Points(points.explain(&e.error, e.set)))
}

/// One warning line per fold-over triangle, naming its points.
pub fn fold_warnings(points: &Correspondence, mesh: &Mesh, a: &str, b: &str) -> Vec<String> {
    mesh.fold_overs()
        .iter()
        .map(|t| {
            let names: Vec<String> = t.iter().map(|&i| points.describe(i as usize)).collect();
            format!(
                "the triangle of {} turns over between {a} and {b} (a fold-over: the warp overlaps itself there)",
                names.join(", ")
            )
        })
        .collect()
}
