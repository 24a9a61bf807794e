//! Whole operations as the command line runs them: files in, checked library values out.

use crate::error::Error;
use crate::io::image::{load, Loaded};
use crate::io::points::{Correspondence, PointFile, Which};
use crate::mesh::{Mesh, MeshError};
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
    let a = load(a_path)?;
    let mut b = load(b_path)?;
    let pa = PointFile::read(pa_path)?;
    let mut pb = PointFile::read(pb_path)?;
    if a.image.dimensions() != b.image.dimensions() {
        let (aw, ah) = a.image.dimensions();
        let (bw, bh) = b.image.dimensions();
        if !opts.resize {
            return Err(Error::Input(format!(
                "{} is {aw}x{ah} but {} is {bw}x{bh}: give images of one size, or --resize to scale B to A",
                a_path.display(),
                b_path.display()
            )));
        }
        pb.check_inside(bw, bh)?;
        pb.rescale((bw, bh), (aw, ah));
        b.image = image::imageops::resize(&b.image, aw, ah, FilterType::CatmullRom);
    }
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
    result.map_err(|e| {
        // Name the set that failed: re-run the checks one set at a time.
        let which = if crate::mesh::delaunay(&points.a).is_err() {
            Which::A
        } else if matches!(kind, MeshKind::Warp) || crate::mesh::delaunay(&points.b).is_err() {
            Which::B
        } else {
            Which::Mean
        };
        let e = match (&e, which) {
            (MeshError::CountMismatch { .. }, _) => e,
            (_, Which::A) => crate::mesh::delaunay(&points.a).unwrap_err(),
            (_, Which::B) => crate::mesh::delaunay(&points.b).unwrap_err(),
            _ => e,
        };
        Error::Points(points.explain(&e, which))
    })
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
