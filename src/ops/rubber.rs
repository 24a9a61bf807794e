//! `rubber`: an image or SVG drawing made of rubber, pulled by handles (as-rigid-as-possible
//! with optional bending, spring and gravity terms), one frame or frames from rest.

use super::{Done, Output, Report};
use image::RgbaImage;
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::geom::Point;
use warpmorph_core::map::{Map, PlanRequest};
use warpmorph_core::physics::{
    plate_pose, BodyError, BodyMesh, Carry, PlateSettings, Rubber, RubberSettings,
};
use warpmorph_core::raster::{draw, Filter, Sampling};
use warpmorph_core::records::points::PointFile;
use warpmorph_io::inputs::load_image;
use warpmorph_io::ReadRecord;
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::{svg, Rgba};

/// A rubber-sheet deformation of an image or SVG drawing.
#[derive(Clone, Debug)]
pub struct RubberJob {
    /// The image, or an SVG drawing (`.svg`: handles in its user units).
    pub input: PathBuf,
    /// Handle positions at rest (a point file, each inside the body).
    pub rest: PathBuf,
    /// Where the handles go (same count and order).
    pub moved: PathBuf,
    /// Target edge length of the body mesh (default: a mesh of about 10 000 vertices).
    pub mesh_size: Option<f64>,
    /// Energy weights and iterations (ARAP).
    pub settings: RubberSettings,
    /// The lecture's plate functional instead of ARAP, with its parameters.
    pub plate: Option<PlateSettings>,
    /// SVG: how far a deformed outline may stray from the exact deformed shape.
    pub tolerance: f64,
    /// Reconstruction filter of images.
    pub filter: Filter,
    /// SVG: background of rendered images (default transparent).
    pub background: Option<Rgba>,
    /// One file, or frames from rest to the full pull.
    pub output: Output,
    /// Largest input, in pixels.
    pub max_pixels: u64,
}

/// What poses the mesh: the factored ARAP sheet, or the plate functional.
enum Poser {
    Arap(Box<Rubber>),
    Plate(PlateSettings),
}

impl Poser {
    fn new(mesh: &BodyMesh, job: &RubberJob) -> Result<Poser, Error> {
        Ok(match job.plate {
            Some(p) => Poser::Plate(p),
            None => Poser::Arap(Box::new(
                Rubber::new(mesh, &mesh.chosen, job.settings)
                    .map_err(|e| Error::from(Invalid::Combination(e.to_string())))?,
            )),
        })
    }

    fn pose(&self, mesh: &BodyMesh, handles: &[Point]) -> Result<Vec<Point>, Error> {
        match self {
            Poser::Arap(sheet) => Ok(sheet.solve(handles).points),
            Poser::Plate(p) => plate_pose(mesh, &mesh.chosen, handles, *p)
                .map_err(|e| Error::from(Invalid::Combination(e.to_string()))),
        }
    }
}

/// Target vertex count of the default mesh.
const DEFAULT_VERTICES: f64 = 10_000.0;

/// What avoids turned-over triangles in a rubber sheet.
const RUBBER_FOLD_REMEDY: &str =
    "a handle pulled far on a fine mesh folds its neighbourhood: a larger --mesh-size, a smaller pull or more handles around it avoid it";

fn body_error(e: BodyError, rest: &PointFile) -> Error {
    match e {
        BodyError::Outside { index, x, y } => Invalid::Combination(format!(
            "{} line {}: handle {index} ({}, {}) lies outside the body (every handle must lie on the drawing's filled shapes, or on the image's pixels with alpha above 0)",
            rest.name,
            rest.lines.get(index - 1).copied().unwrap_or(0),
            warpmorph_core::fmt::Num(x),
            warpmorph_core::fmt::Num(y)
        ))
        .into(),
        other => Invalid::Combination(other.to_string()).into(),
    }
}

/// Runs a rubber job.
pub fn rubber(job: &RubberJob, report: &dyn Report) -> Result<Done, Error> {
    let svg_input = super::is_svg(&job.input);
    super::check_output(&job.output, svg_input)?;
    let (rest, moved) = (PointFile::read(&job.rest)?, PointFile::read(&job.moved)?);
    if rest.points.is_empty() {
        return Err(Invalid::Combination(format!(
            "{}: no handle given: at least one point",
            rest.name
        ))
        .into());
    }
    if rest.points.len() != moved.points.len() {
        return Err(Invalid::Combination(format!(
            "{} holds {} handles and {} holds {}: give the same handles in both",
            rest.name,
            rest.points.len(),
            moved.name,
            moved.points.len()
        ))
        .into());
    }
    if let Some(size) = job.mesh_size {
        if !(size.is_finite() && size > 0.0) {
            return Err(Invalid::number("the mesh size", size, "must be a positive number").into());
        }
    }
    let handles = Handles {
        rest: &rest,
        moved: &moved,
    };
    if svg_input {
        rubber_svg(job, &handles, report)
    } else {
        rubber_image(job, &handles, report)
    }
}

/// The handles at rest and moved.
struct Handles<'a> {
    rest: &'a PointFile,
    moved: &'a PointFile,
}

impl Handles<'_> {
    /// Whether nothing moves.
    fn still(&self) -> bool {
        self.rest.points == self.moved.points
    }

    /// The handles a fraction `t` of the way from rest to moved.
    fn at(&self, t: f64) -> Vec<Point> {
        self.rest
            .points
            .iter()
            .zip(&self.moved.points)
            .map(|(a, b)| a.lerp(*b, t))
            .collect()
    }
}

/// A rubber sheet of an SVG drawing's filled outlines, its vertices carried.
fn rubber_svg(job: &RubberJob, handles: &Handles, report: &dyn Report) -> Result<Done, Error> {
    let (rest, still) = (handles.rest, handles.still());
    let handles_at = |t: f64| handles.at(t);
    let drawing = svg::read_svg_limited(&job.input, job.max_pixels)?;
    let polygons = warpmorph_vector::filled_polygons(&drawing.shapes);
    let area = (drawing.width as f64 * drawing.height as f64).max(1.0);
    let size = job
        .mesh_size
        .unwrap_or_else(|| (area / DEFAULT_VERTICES).sqrt().max(0.5));
    let mesh =
        BodyMesh::from_polygons(&polygons, size, &rest.points).map_err(|e| body_error(e, rest))?;
    let poser = Poser::new(&mesh, job)?;
    let name = warpmorph_core::fmt::display_name(&job.input);
    let carry = |t: f64| -> Result<Carry, Error> {
        Ok(Carry::new(
            mesh.points.clone(),
            poser.pose(&mesh, &handles_at(t))?,
            mesh.triangles.clone(),
        )?)
    };
    let full = carry(1.0)?;
    if full.flipped() > 0 && !still {
        report.warn(&Warning::FoldedTriangles {
            count: full.flipped(),
            total: mesh.triangles.len(),
            remedy: RUBBER_FOLD_REMEDY,
        });
    }
    super::emit_drawings(&job.output, job.background, report, |t| {
        if t <= 0.0 || still {
            return Ok(drawing.clone());
        }
        let m = if t >= 1.0 { full.clone() } else { carry(t)? };
        deform_drawing(&drawing, &m, job.tolerance).map_err(|e| Error::from(e).within(name.clone()))
    })
}

/// A rubber sheet of an image's pixels (alpha above 0), carried by its mesh.
fn rubber_image(job: &RubberJob, handles: &Handles, report: &dyn Report) -> Result<Done, Error> {
    let (rest, still) = (handles.rest, handles.still());
    let handles_at = |t: f64| handles.at(t);
    let img = load_image(&job.input, job.max_pixels)?;
    let (w, h) = img.image.dimensions();
    let (alpha, size) = super::image_body(&img, job.mesh_size, DEFAULT_VERTICES);
    let mesh = BodyMesh::from_image(w, h, alpha.as_deref(), size, &rest.points)
        .map_err(|e| body_error(e, rest))?;
    let poser = Poser::new(&mesh, job)?;
    let source = warpmorph_io::inputs::source(&img);
    let sampling = Sampling {
        filter: job.filter,
        ..Sampling::default()
    };
    let request = PlanRequest::same_size(w, h);
    let frame = |t: f64| -> Result<(RgbaImage, usize), Error> {
        if t <= 0.0 || still {
            return Ok((img.image.clone(), 0));
        }
        let carry = Carry::new(
            mesh.points.clone(),
            poser.pose(&mesh, &handles_at(t))?,
            mesh.triangles.clone(),
        )?;
        let plan = carry.plan(&request)?;
        let mut out = RgbaImage::new(w, h);
        draw(&source, &plan, sampling, &mut out);
        Ok((out, carry.flipped()))
    };
    let (full, flipped) = frame(1.0)?;
    if flipped > 0 {
        report.warn(&Warning::FoldedTriangles {
            count: flipped,
            total: mesh.triangles.len(),
            remedy: RUBBER_FOLD_REMEDY,
        });
    }
    let alpha = img.has_alpha || full.pixels().any(|p| p[3] < 255);
    let encoding = job.output.encoding(alpha)?;
    super::emit(&job.output, encoding, report, |t| {
        if t >= 1.0 {
            return Ok(full.clone().into());
        }
        Ok(frame(t)?.0.into())
    })
}
