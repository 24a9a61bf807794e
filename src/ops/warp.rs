//! `warp`: one image moved by a correspondence, to one image or a sequence from the identity
//! to the whole warp.

use super::inputs::load_image;
use super::{Correspond, Done, Method, MethodOptions, Output, Report};
use crate::deform::Deformer;
use crate::error::{Error, Invalid, Warning};
use crate::io::grid::GridFile;
use crate::io::points::PointFile;
use crate::mesh::Correspondence;
use crate::raster::{warp_image_into, EdgeMode, Sampling, WarpSettings};
use crate::warp::{PiecewiseAffine, ScatteredWarp, SplineWarp};
use std::path::PathBuf;

/// A warp of one image.
#[derive(Clone, Debug)]
pub struct WarpJob {
    /// The image.
    pub image: PathBuf,
    /// Its points (or grid) and where they go.
    pub correspond: Correspond,
    /// The method (default: triangles for points, mesh for grids).
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to point correspondences.
    pub border: bool,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// One image, or frames from the identity (t = 0) to the whole warp (t = 1).
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

/// A warp map built from files, with whether it covers the whole frame.
pub(crate) struct Built {
    pub(crate) map: Box<dyn Deformer>,
    pub(crate) covers: bool,
    pub(crate) settings: WarpSettings,
}

/// Whether a grid's outer points lie on the outer pixel centres of a `w` x `h` image.
pub(crate) fn grid_on_border(g: &crate::geom::Grid, w: u32, h: u32) -> bool {
    let (r, b) = ((w - 1) as f64, (h - 1) as f64);
    (0..g.rows).all(|j| g.at(0, j).x == 0.0 && g.at(g.cols - 1, j).x == r)
        && (0..g.cols).all(|i| g.at(i, 0).y == 0.0 && g.at(i, g.rows - 1).y == b)
}

/// Reads two grid files of one size (the second's points passed through `scale_b`), and warns
/// of cells that turn over.
pub(crate) fn read_grids(
    a: &std::path::Path,
    b: &std::path::Path,
    scale_b: impl Fn(crate::geom::Point) -> crate::geom::Point,
    report: &dyn Report,
) -> Result<(GridFile, GridFile), Error> {
    let ga = GridFile::read(a)?;
    let mut gb = GridFile::read(b)?;
    ga.check_same_size(&gb)?;
    for p in &mut gb.grid.points {
        *p = scale_b(*p);
    }
    for (col, row) in crate::warp::spline::folded_cells(&ga.grid, &gb.grid) {
        report.warn(&Warning::FoldedCell {
            col,
            row,
            a: ga.name.clone(),
            b: gb.name.clone(),
        });
    }
    Ok((ga, gb))
}

/// Reads two point files into a correspondence.
pub(crate) fn read_points(
    a: &std::path::Path,
    b: &std::path::Path,
) -> Result<Correspondence, Error> {
    Ok(Correspondence::new(
        PointFile::read(a)?,
        PointFile::read(b)?,
    )?)
}

impl WarpJob {
    pub(crate) fn build(&self, size: (u32, u32), report: &dyn Report) -> Result<Built, Error> {
        let method = Method::resolve(self.method, self.correspond.inputs())?;
        let scattered = method.scattered(&self.options)?;
        let settings = WarpSettings {
            sampling: self.sampling,
            tolerance: 0.25,
            step: self.options.step,
        };
        Ok(match &self.correspond {
            Correspond::Grids { a, b } => {
                let (ga, gb) = read_grids(a, b, |p| p, report)?;
                let covers = grid_on_border(&ga.grid, size.0, size.1)
                    && grid_on_border(&gb.grid, size.0, size.1);
                Built {
                    map: Box::new(SplineWarp::new(ga.grid, gb.grid)?),
                    covers,
                    settings,
                }
            }
            Correspond::Flow => {
                return Err(Invalid::Combination(
                    "--auto (optical flow) is a morph option: a warp needs points, grids or lines"
                        .into(),
                )
                .into())
            }
            Correspond::Lines { a, b } => {
                let (la, lb) = crate::io::lines::LineFile::read_pair(a, b)?;
                Built {
                    map: Box::new(crate::warp::lines::LinesWarp::new(
                        la.segments,
                        lb.segments,
                        self.options.lines,
                    )?),
                    covers: true,
                    settings,
                }
            }
            Correspond::Points { a, b } => {
                let mut c = read_points(a, b)?;
                if self.border {
                    c = c.with_border(size.0, size.1);
                }
                match scattered {
                    Some(s) => Built {
                        map: Box::new(ScatteredWarp::new(c.a.clone(), c.b.clone(), s)?),
                        covers: true,
                        settings,
                    },
                    None => {
                        let mesh = c.warp_mesh()?;
                        for points in c.fold_overs(&mesh) {
                            report.warn(&Warning::FoldOver {
                                points,
                                first: "source",
                                second: "destination",
                            });
                        }
                        Built {
                            map: Box::new(PiecewiseAffine::new(mesh)),
                            covers: self.border,
                            settings,
                        }
                    }
                }
            }
        })
    }
}

/// Runs a warp job.
pub fn warp(job: &WarpJob, report: &dyn Report) -> Result<Done, Error> {
    super::check_output(&job.output, false)?;
    let img = load_image(&job.image, job.max_pixels)?;
    let size = img.image.dimensions();
    let built = job.build(size, report)?;
    let alpha = img.has_alpha || !built.covers || job.sampling.edge == EdgeMode::Transparent;
    let encoding = job.output.encoding(alpha)?;
    let source = super::inputs::source(&img);
    super::emit(&job.output, encoding, report, |t| {
        let mut out = image::RgbaImage::new(size.0, size.1);
        if t >= 1.0 {
            warp_image_into(&source, &built.map, &built.settings, &mut out)?
        } else {
            let at = built.map.at_boxed(t.max(0.0));
            warp_image_into(&source, &at, &built.settings, &mut out)?
        };
        Ok(out.into())
    })
}
