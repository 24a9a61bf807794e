//! `overlay`: an image with its points (numbered) and the mesh a morph or warp would use.

use super::{Done, Report};
use std::path::PathBuf;
use warpmorph_core::error::{Error, Warning};
use warpmorph_core::mesh::Correspondence;
use warpmorph_core::records::points::PointFile;
use warpmorph_io::inputs::load_image;
use warpmorph_io::ReadRecord;
use warpmorph_vector::overlay::{draw_lines, draw_overlay, Labels};

/// A picture of an image's points and mesh.
#[derive(Clone, Debug)]
pub struct OverlayJob {
    /// The image.
    pub image: PathBuf,
    /// Its points (or none, with `lines`).
    pub points: Option<PathBuf>,
    /// Its feature lines, drawn over the points' picture.
    pub lines: Option<PathBuf>,
    /// The corresponding points of the morph's other image: then the mesh drawn is the morph's
    /// (Delaunay of the mean of both sets, at this image's positions) and fold-overs are red.
    pub points_b: Option<PathBuf>,
    /// Add the 8 border points.
    pub border: bool,
    /// Which points are numbered.
    pub labels: Labels,
    /// The output PNG.
    pub output: PathBuf,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// Runs an overlay job.
pub fn overlay(job: &OverlayJob, report: &dyn Report) -> Result<Done, Error> {
    let img = load_image(&job.image, job.max_pixels)?;
    let lines = match &job.lines {
        Some(l) => Some(warpmorph_core::records::lines::LineFile::read(l)?),
        None => None,
    };
    let mut out = match &job.points {
        Some(points) => points_overlay(job, points, &img, report)?,
        None => img.image.clone(),
    };
    if let Some(l) = lines {
        let (drawn, unnumbered) = draw_lines(&out, &l.segments, job.labels);
        if unnumbered > 0 {
            report.warn(&Warning::Note(format!(
                "{unnumbered} of {} lines are too crowded for their numbers and are drawn without (--labels on numbers them all)",
                l.segments.len()
            )));
        }
        out = drawn;
    }
    warpmorph_io::image::save_png(&job.output, &out, img.has_alpha)?;
    Ok(Done { frames: 1 })
}

/// The points and mesh drawn over the image.
fn points_overlay(
    job: &OverlayJob,
    points: &std::path::Path,
    img: &super::Loaded,
    report: &dyn Report,
) -> Result<image::RgbaImage, Error> {
    let size = img.image.dimensions();
    let mut c = Correspondence::new(
        PointFile::read(points)?,
        PointFile::read(job.points_b.as_deref().unwrap_or(points))?,
    )?;
    let (w, h) = (size.0 as f64 - 0.5, size.1 as f64 - 0.5);
    let outside = c.a[..c.user_points()]
        .iter()
        .filter(|p| !(-0.5..=w).contains(&p.x) || !(-0.5..=h).contains(&p.y))
        .count();
    if outside > 0 {
        report.warn(&Warning::Note(format!(
            "{outside} of the points lie outside the image and are not shown"
        )));
    }
    let labelled = c.user_points();
    if job.border {
        c = c.with_border(size.0, size.1);
    }
    let mesh = c.morph_mesh()?;
    let folds = if job.points_b.is_some() {
        for points in c.fold_overs(&mesh) {
            report.warn(&Warning::FoldOver {
                points,
                first: "A",
                second: "B",
            });
        }
        mesh.fold_overs()
    } else {
        Vec::new()
    };
    let (out, unnumbered) = draw_overlay(
        &img.image,
        mesh.points_a(),
        mesh.triangles(),
        labelled,
        &folds,
        job.labels,
    );
    if unnumbered > 0 {
        report.warn(&Warning::Note(format!(
            "{unnumbered} of {labelled} points are too crowded for their numbers and are drawn without (--labels on numbers them all)"
        )));
    }
    Ok(out)
}
