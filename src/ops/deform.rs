//! `deform`: an image or an SVG drawing moved by a chain of deformers (and warps).

use super::{Correspond, Done, Method, MethodOptions, Output, Report};
use image::RgbaImage;
use std::path::{Path, PathBuf};
use warpmorph_core::deform::{folded_triangles, Chain, Ffd, Frame, Lattice, PolylineDeform, Pull};
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::map::{Map, PlanRequest, Timed};
use warpmorph_core::mesh::border_points_in;
use warpmorph_core::method::warp_map;
use warpmorph_core::raster::{draw, Filter, Sampling};
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::records::points::PointFile;
use warpmorph_io::inputs::load_image;
use warpmorph_io::ReadRecord;
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::{svg, Rgba};

/// An FFD: its moved control lattice (a grid file of (l+1) x (m+1) points) on a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FfdSpec {
    /// The grid file of the moved control points.
    pub lattice: PathBuf,
    /// The frame: origin x, y, then S, then T.
    pub frame: [f64; 6],
    /// Nested in the FFD before it (frame and lattice in its local (s, t) units).
    pub inner: bool,
}

/// One deformer of a chain, as given.
#[derive(Clone, Debug, PartialEq)]
pub enum DeformerSpec {
    /// 2D grid deformation: rest and moved grid files.
    Lattice {
        /// Rest grid.
        rest: PathBuf,
        /// Moved grid.
        moved: PathBuf,
    },
    /// Free-form deformation.
    Ffd(FfdSpec),
    /// Polyline deformation: rest and moved point files.
    Polyline {
        /// Rest polyline.
        rest: PathBuf,
        /// Moved polyline.
        moved: PathBuf,
    },
    /// Picking and pulling.
    Pull {
        /// The pick.
        at: Point,
        /// The seed's displacement.
        by: Vec2,
        /// Range (rings, or pixels when Euclidean).
        range: f64,
        /// Falloff power.
        power: f64,
        /// Euclidean falloff.
        euclidean: bool,
    },
    /// A warp of a correspondence (points or grids) by a method.
    Warp {
        /// Points or grids, and where they go.
        correspond: Correspond,
        /// The method.
        method: Option<Method>,
        /// Settings of smooth-field methods.
        options: MethodOptions,
        /// Add border points (of the image, or the SVG canvas).
        border: bool,
    },
}

/// A deformation of an image or SVG drawing.
#[derive(Clone, Debug)]
pub struct DeformJob {
    /// The image, or an SVG drawing (`.svg`; its coordinates, and the deformers', are then SVG
    /// user units).
    pub input: PathBuf,
    /// The deformers, in order.
    pub deformers: Vec<DeformerSpec>,
    /// Image mesh spacing in pixels (default: chosen from the measured error).
    pub mesh_step: Option<usize>,
    /// SVG: how far a deformed outline may stray from the exact deformed shape.
    pub tolerance: f64,
    /// Reconstruction filter of images.
    pub filter: Filter,
    /// SVG: background of rendered images (default transparent).
    pub background: Option<Rgba>,
    /// One file (PNG/JPEG, or SVG for SVG input), or frames from rest to the full deformation.
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

fn is_svg(p: &Path) -> bool {
    super::is_svg(p)
}

/// The FFD of a frame (origin, S, T) and the control lattice of a grid file.
fn ffd_of(g: GridFile, frame: [f64; 6]) -> Result<Ffd, Error> {
    let [x0, y0, sx, sy, tx, ty] = frame;
    let frame = Frame::new(Point::new(x0, y0), Vec2::new(sx, sy), Vec2::new(tx, ty))?;
    Ok(Ffd::new(
        frame,
        g.grid.cols() - 1,
        g.grid.rows() - 1,
        g.grid.into_points(),
    )?)
}

/// The chain of deformers of `specs` over the input's extent `(lo, hi)` (`what`: "image" or
/// "canvas", for warnings).
fn build_chain(
    specs: &[DeformerSpec],
    (lo, hi): (Point, Point),
    what: &str,
    report: &dyn Report,
) -> Result<Chain, Error> {
    let mut chain = Chain::new();
    let mut last_ffd: Option<(usize, Ffd)> = None;
    let flush = |chain: &mut Chain, f: &mut Option<(usize, Ffd)>| {
        if let Some((_, ffd)) = f.take() {
            chain.push(Box::new(ffd));
        }
    };
    for spec in specs {
        match spec {
            DeformerSpec::Ffd(f) => {
                let name = warpmorph_core::fmt::display_name(&f.lattice);
                let g = GridFile::read(&f.lattice)?;
                let ffd =
                    ffd_of(g, f.frame).map_err(|err| err.within(format!("the FFD of {name}")))?;
                if f.inner {
                    match last_ffd.take() {
                        Some((k, parent)) => last_ffd = Some((k, parent.with_child(ffd))),
                        None => {
                            return Err(Invalid::Combination(format!(
                                "the inner FFD of {name} must follow the FFD it nests in"
                            ))
                            .into())
                        }
                    }
                } else {
                    flush(&mut chain, &mut last_ffd);
                    last_ffd = Some((0, ffd));
                }
                continue;
            }
            _ => flush(&mut chain, &mut last_ffd),
        }
        match spec {
            DeformerSpec::Lattice { rest, moved } => {
                let (r, m) = (GridFile::read(rest)?, GridFile::read(moved)?);
                r.check_same_size(&m)?;
                chain.push(Box::new(Lattice::new(r.grid, m.grid)?));
            }
            DeformerSpec::Polyline { rest, moved } => {
                let (r, m) = (PointFile::read(rest)?, PointFile::read(moved)?);
                let d = PolylineDeform::new(r.points, m.points).map_err(|x| {
                    Error::from(x).within(format!("the polyline of {} and {}", r.name, m.name))
                })?;
                chain.push(Box::new(d));
            }
            DeformerSpec::Pull {
                at,
                by,
                range,
                power,
                euclidean,
            } => {
                let p = Pull::new(*at, *by, *range, *power, *euclidean).map_err(|x| {
                    Error::from(x).within(format!(
                        "the pull at ({}, {})",
                        warpmorph_core::fmt::Num(at.x),
                        warpmorph_core::fmt::Num(at.y)
                    ))
                })?;
                // The seed is the nearest vertex, so a pick outside pulls the edge instead.
                let m = 0.5;
                if !(at.x >= lo.x - m && at.x <= hi.x + m && at.y >= lo.y - m && at.y <= hi.y + m) {
                    report.warn(&Warning::Note(format!(
                        "--pull ({}, {}) lies outside the {} ({}..{} x {}..{}): the vertex nearest to it is pulled",
                        warpmorph_core::fmt::Num(at.x),
                        warpmorph_core::fmt::Num(at.y),
                        what,
                        warpmorph_core::fmt::Num(lo.x),
                        warpmorph_core::fmt::Num(hi.x),
                        warpmorph_core::fmt::Num(lo.y),
                        warpmorph_core::fmt::Num(hi.y),
                    )));
                }
                chain.push(Box::new(p));
            }
            DeformerSpec::Warp {
                correspond,
                method,
                options,
                border,
            } => {
                let method = Method::resolve(*method, correspond.inputs())?;
                method.scattered(options)?;
                if *correspond == Correspond::Flow {
                    return Err(Invalid::Combination(
                        "optical flow is a morph option; a deformer needs points, grids or lines"
                            .into(),
                    )
                    .into());
                }
                let pairs = correspond.read(|p| p)?;
                let border = border.then(|| border_points_in(lo, hi));
                let (map, _) = warp_map(pairs, method, options, border, None, &super::Silent)?;
                chain.push(map);
            }
            DeformerSpec::Ffd(_) => unreachable!("handled above"),
        }
    }
    flush(&mut chain, &mut last_ffd);
    if chain.deformers().is_empty() {
        return Err(Invalid::Combination(
            "no deformer given: a lattice, an FFD, a polyline, a pull or a warp".into(),
        )
        .into());
    }
    Ok(chain)
}

/// Runs a deform job.
pub fn deform(job: &DeformJob, report: &dyn Report) -> Result<Done, Error> {
    super::check_output(&job.output, is_svg(&job.input))?;
    if is_svg(&job.input) {
        return deform_svg(job, report);
    }
    let img = load_image(&job.input, job.max_pixels)?;
    let (w, h) = img.image.dimensions();
    let chain = build_chain(
        &job.deformers,
        (
            Point::new(0.0, 0.0),
            Point::new(w as f64 - 1.0, h as f64 - 1.0),
        ),
        "image",
        report,
    )?;
    let request = PlanRequest {
        source: (w, h),
        target: (w, h),
        tolerance: 0.25,
        step: job.mesh_step,
    };
    let sampling = Sampling {
        filter: job.filter,
        ..Sampling::default()
    };
    let source = warpmorph_io::inputs::source(&img);
    let name = warpmorph_core::fmt::display_name(&job.input);
    let plan_of = |m: &dyn Map| {
        m.plan(&request)
            .map_err(|e| Error::from(e).within(name.clone()))
    };
    let render = |plan: &warpmorph_core::map::Plan| {
        let mut out = RgbaImage::new(w, h);
        draw(&source, plan, sampling, &mut out);
        out
    };
    // The full deformation first: its errors and fold-overs before anything is written.
    let plan = plan_of(&chain)?;
    let folds = folded_triangles(&plan);
    if folds > 0 {
        report.warn(&Warning::FoldedTriangles {
            count: folds,
            total: plan.triangles().len(),
            remedy: "for a pull: a larger range, a smaller displacement or power 1 softens it",
        });
    }
    let full = render(&plan);
    let alpha = img.has_alpha || full.pixels().any(|p| p[3] < 255);
    let encoding = job.output.encoding(alpha)?;
    super::emit(&job.output, encoding, report, |t| {
        if t >= 1.0 {
            return Ok(full.clone().into());
        }
        Ok(render(&plan_of(&chain.at(t.max(0.0)))?).into())
    })
}

fn deform_svg(job: &DeformJob, report: &dyn Report) -> Result<Done, Error> {
    if !(job.tolerance.is_finite() && job.tolerance > 0.0) {
        return Err(
            Invalid::number("the tolerance", job.tolerance, "must be a positive number").into(),
        );
    }
    let drawing = svg::read_svg_limited(&job.input, job.max_pixels)?;
    for note in &drawing.unsupported {
        report.warn(&Warning::Note(format!(
            "{}: {note}",
            warpmorph_core::fmt::display_name(&job.input)
        )));
    }
    let (w, h) = (drawing.width as f64, drawing.height as f64);
    let chain = build_chain(
        &job.deformers,
        (Point::new(0.0, 0.0), Point::new(w, h)),
        "canvas",
        report,
    )?;
    let name = warpmorph_core::fmt::display_name(&job.input);
    let deformed = |m: &dyn Map| {
        deform_drawing(&drawing, m, job.tolerance).map_err(|e| Error::from(e).within(name.clone()))
    };
    let full = deformed(&chain)?;
    super::emit_drawings(&job.output, job.background, report, |t| {
        if t >= 1.0 {
            Ok(full.clone())
        } else {
            deformed(&chain.at(t.max(0.0)))
        }
    })
}
