//! The morph and warp methods by name, as the command line and scene scripts write them, and
//! which correspondence files each reads.

use crate::error::Invalid;
use crate::warp::mls::MlsKind;
use crate::warp::Scattered;

/// What kind of correspondence files a job was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Inputs {
    /// Two point files.
    Points,
    /// Two control-grid files.
    Grids,
    /// Two line files.
    Lines,
    /// None: optical flow.
    Flow,
}

/// How correspondences move the pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Delaunay triangles of the points, each warped affinely (seam-free, exact at the points).
    Triangles,
    /// A spline (Catmull-Rom) through a control grid: a smooth field (grid files, not points).
    Mesh,
    /// Thin-plate spline through the points: the smoothest interpolating field.
    Tps,
    /// Moving least squares, local affine maps.
    MlsAffine,
    /// Moving least squares, local similarities.
    MlsSimilarity,
    /// Moving least squares, local rotations (as rigid as possible).
    MlsRigid,
    /// Beier–Neely feature lines (line files, not points).
    Lines,
}

/// The settings of the smooth-field methods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MethodOptions {
    /// Thin-plate smoothing λ (0 interpolates).
    pub smooth: f64,
    /// Moving-least-squares weight exponent α.
    pub alpha: f64,
    /// Node spacing of the drawn field, in pixels (default per method).
    pub step: Option<usize>,
    /// The weights of feature lines.
    pub lines: crate::warp::lines::LineParams,
}

impl Default for MethodOptions {
    fn default() -> Self {
        MethodOptions {
            smooth: 0.0,
            alpha: 1.0,
            step: None,
            lines: crate::warp::lines::LineParams::default(),
        }
    }
}

impl Method {
    /// Every method, in the order the command line lists them.
    pub const ALL: [Method; 7] = [
        Method::Triangles,
        Method::Mesh,
        Method::Tps,
        Method::MlsAffine,
        Method::MlsSimilarity,
        Method::MlsRigid,
        Method::Lines,
    ];

    /// Every method's name, as the command line and scene scripts write them.
    pub const NAMES: [&'static str; 7] = [
        "triangles",
        "mesh",
        "tps",
        "mls-affine",
        "mls-similarity",
        "mls-rigid",
        "lines",
    ];

    /// The method named `s` (one of [`Method::NAMES`]).
    ///
    /// ```
    /// use warpmorph_core::method::Method;
    /// assert_eq!(Method::parse("mls-rigid"), Some(Method::MlsRigid));
    /// assert_eq!(Method::parse("spline"), None);
    /// assert!(Method::ALL.iter().all(|m| Method::parse(m.name()) == Some(*m)));
    /// ```
    pub fn parse(s: &str) -> Option<Method> {
        Method::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|i| Method::ALL[i])
    }

    /// Its name (one of [`Method::NAMES`]).
    pub fn name(self) -> &'static str {
        Method::NAMES[Method::ALL
            .iter()
            .position(|m| *m == self)
            .expect("every method is listed")]
    }

    /// What it does, in a line (the command line's help shows it).
    pub fn about(self) -> &'static str {
        match self {
            Method::Triangles => {
                "Delaunay triangles of the points, each warped affinely (seam-free, exact at the points)"
            }
            Method::Mesh => {
                "A spline (Catmull-Rom) through a control grid: a smooth field (grid files, not points)"
            }
            Method::Tps => "Thin-plate spline through the points: the smoothest interpolating field",
            Method::MlsAffine => "Moving least squares, local affine maps",
            Method::MlsSimilarity => "Moving least squares, local similarities",
            Method::MlsRigid => "Moving least squares, local rotations (as rigid as possible)",
            Method::Lines => {
                "Beier–Neely feature lines (line files: --from-lines/--to-lines, --lines-a/--lines-b)"
            }
        }
    }

    /// The method to use: the one asked for (checked against the inputs), else triangles for
    /// points and mesh for grids. This one resolver serves every operation.
    pub fn resolve(asked: Option<Method>, inputs: Inputs) -> Result<Method, Invalid> {
        if inputs == Inputs::Flow {
            return match asked {
                None => Ok(Method::Triangles),
                Some(_) => Err(Invalid::Method(
                    "--auto finds its own correspondence by optical flow; --method does not apply",
                )),
            };
        }
        let m = asked.unwrap_or(match inputs {
            Inputs::Flow => Method::Triangles,
            Inputs::Grids => Method::Mesh,
            Inputs::Lines => Method::Lines,
            Inputs::Points => Method::Triangles,
        });
        let wants = match m {
            Method::Mesh => Inputs::Grids,
            Method::Lines => Inputs::Lines,
            _ => Inputs::Points,
        };
        if wants != inputs {
            return Err(Invalid::Method(match (inputs, wants) {
                (Inputs::Grids, _) => {
                    "grid files go with the mesh method; the other methods read point files"
                }
                (Inputs::Lines, _) => "line files go with --method lines",
                (_, Inputs::Grids) => {
                    "the mesh method reads control grids: give two grid files (see `warpmorph grid`)"
                }
                _ => "--method lines reads line files: give two line files (x1 y1 x2 y2 a line)",
            }));
        }
        Ok(m)
    }

    /// The scattered-point interpolation of a tps or mls method, with its options checked.
    pub fn scattered(self, o: &MethodOptions) -> Result<Option<Scattered>, Invalid> {
        if !(o.smooth.is_finite() && o.smooth >= 0.0) {
            return Err(Invalid::number(
                "smoothing",
                o.smooth,
                "must be a number >= 0",
            ));
        }
        if !(o.alpha.is_finite() && o.alpha > 0.0) {
            return Err(Invalid::number("alpha", o.alpha, "must be a number > 0"));
        }
        let mls = |kind| Scattered::Mls {
            kind,
            alpha: o.alpha,
        };
        Ok(match self {
            Method::Tps => Some(Scattered::Tps { smooth: o.smooth }),
            Method::MlsAffine => Some(mls(MlsKind::Affine)),
            Method::MlsSimilarity => Some(mls(MlsKind::Similarity)),
            Method::MlsRigid => Some(mls(MlsKind::Rigid)),
            Method::Triangles | Method::Mesh | Method::Lines => None,
        })
    }
}

/// A correspondence read from its files, the second side already placed on the first's frame.
#[derive(Clone, Debug)]
pub enum Pairs {
    /// Two point sets (with where each point came from).
    Points(crate::mesh::Correspondence),
    /// Two control grids of one size.
    Grids(
        crate::records::grid::GridFile,
        crate::records::grid::GridFile,
    ),
    /// Two line sets of one count.
    Lines(
        crate::records::lines::LineFile,
        crate::records::lines::LineFile,
    ),
    /// None: optical flow finds the correspondence.
    Flow,
}

impl Pairs {
    /// The kind of files.
    pub fn inputs(&self) -> Inputs {
        match self {
            Pairs::Points(_) => Inputs::Points,
            Pairs::Grids(..) => Inputs::Grids,
            Pairs::Lines(..) => Inputs::Lines,
            Pairs::Flow => Inputs::Flow,
        }
    }
}

/// Warns of the cells of two grids that turn over between them.
pub fn warn_folded_cells(
    a: &crate::records::grid::GridFile,
    b: &crate::records::grid::GridFile,
    report: &dyn crate::Report,
) {
    for (col, row) in crate::warp::spline::folded_cells(&a.grid, &b.grid) {
        report.warn(&crate::error::Warning::FoldedCell {
            col,
            row,
            a: a.name.clone(),
            b: b.name.clone(),
        });
    }
}

/// Names of a morph's two images, as messages show them.
#[derive(Clone, Copy, Debug)]
pub struct Names<'a> {
    /// Image A.
    pub a: &'a str,
    /// Image B.
    pub b: &'a str,
}

/// What moves the pixels of a morph of `images` (A and B, of one size) by `pairs` and `method`
/// (already resolved against the pairs), with whether it covers the whole frame. Point pairs
/// get the 8 border points when `border`; fold-overs, folded grid cells and a flow that looks
/// like two different subjects are warned about.
pub fn morph_map(
    pairs: Pairs,
    method: Method,
    options: &MethodOptions,
    border: bool,
    images: (&image::RgbaImage, &image::RgbaImage),
    names: Names,
    report: &dyn crate::Report,
) -> Result<(Box<dyn crate::morph::MorphGeometry>, bool), crate::Error> {
    use crate::flow::FlowMorph;
    use crate::warp::spline::{sampled_mesh, subdivisions, GRID_MESH_TOLERANCE};
    let scattered = method.scattered(options)?;
    let size = images.0.dimensions();
    Ok(match pairs {
        Pairs::Grids(ga, gb) => {
            warn_folded_cells(&ga, &gb, report);
            let covers = ga.grid.on_border(size.0, size.1) && gb.grid.on_border(size.0, size.1);
            let sub = subdivisions(&ga.grid, &gb.grid, GRID_MESH_TOLERANCE);
            (Box::new(sampled_mesh(&ga.grid, &gb.grid, sub)?), covers)
        }
        Pairs::Flow => {
            let (w, h) = size;
            if w < 8 || h < 8 {
                return Err(Invalid::Combination(format!(
                    "{}: the images are {w}x{h}; a morph by optical flow (--auto) needs at least 8x8 pixels",
                    names.a
                ))
                .into());
            }
            let settings = crate::flow::FlowSettings::default();
            let (fa, fb) = crate::flow::optical_flow_both(images.0, images.1, &settings)
                .map_err(|e| Invalid::Combination(e.to_string()))?;
            let fm = FlowMorph::new(fa, fb, 2).map_err(|e| Invalid::Combination(e.to_string()))?;
            let bad = fm.inconsistent();
            if bad > 0.3 {
                report.warn(&crate::error::Warning::Note(format!(
                    "{:.0} % of the pixels fail the optical flow's forward-backward check: {} and {} look like different subjects; a morph by points (--points-a/--points-b) or lines (--lines-a/--lines-b) serves better",
                    bad * 100.0,
                    names.a,
                    names.b
                )));
            }
            (Box::new(fm), true)
        }
        Pairs::Lines(la, lb) => {
            let lines =
                crate::warp::lines::LinesMorph::new(la.segments, lb.segments, options.lines)?;
            (Box::new(lines), true)
        }
        Pairs::Points(mut c) => {
            if border {
                c = c.with_border(size.0, size.1);
            }
            match scattered {
                Some(method) => {
                    // Both directions are fitted by the frames; checked now.
                    let m = crate::warp::ScatteredMorph::new(c.a, c.b, method, options.step)?;
                    (Box::new(m), true)
                }
                None => {
                    let mesh = c.morph_mesh()?;
                    for points in c.fold_overs(&mesh) {
                        report.warn(&crate::error::Warning::FoldOver {
                            points,
                            first: "A",
                            second: "B",
                        });
                    }
                    (Box::new(mesh), border)
                }
            }
        }
    })
}

/// The map of a warp by `pairs` and `method` (already resolved against the pairs), with
/// whether it covers the whole frame of an image of `size` (a drawing has no frame: `None`).
/// Point pairs get `border` (the 8 border points of the frame or of a drawing's bounds) added
/// when given; fold-overs of triangles and folded grid cells are warned about.
pub fn warp_map(
    pairs: Pairs,
    method: Method,
    options: &MethodOptions,
    border: Option<[crate::geom::Point; 8]>,
    size: Option<(u32, u32)>,
    report: &dyn crate::Report,
) -> Result<(Box<dyn crate::deform::Deformer>, bool), crate::Error> {
    use crate::warp::{PiecewiseAffine, ScatteredWarp, SplineWarp};
    let scattered = method.scattered(options)?;
    Ok(match pairs {
        Pairs::Grids(ga, gb) => {
            warn_folded_cells(&ga, &gb, report);
            let covers =
                size.is_none_or(|(w, h)| ga.grid.on_border(w, h) && gb.grid.on_border(w, h));
            (Box::new(SplineWarp::new(ga.grid, gb.grid)?), covers)
        }
        Pairs::Flow => {
            return Err(Invalid::Combination(
                "--auto (optical flow) is a morph option: a warp needs points, grids or lines"
                    .into(),
            )
            .into())
        }
        Pairs::Lines(la, lb) => (
            Box::new(crate::warp::lines::LinesWarp::new(
                la.segments,
                lb.segments,
                options.lines,
            )?),
            true,
        ),
        Pairs::Points(mut c) => {
            if let Some(points) = border {
                c = c.with_border_points(points);
            }
            match scattered {
                Some(s) => (
                    Box::new(ScatteredWarp::new(c.a.clone(), c.b.clone(), s)?),
                    true,
                ),
                None => {
                    let mesh = c.warp_mesh()?;
                    for points in c.fold_overs(&mesh) {
                        report.warn(&crate::error::Warning::FoldOver {
                            points,
                            first: "source",
                            second: "destination",
                        });
                    }
                    (Box::new(PiecewiseAffine::new(mesh)), border.is_some())
                }
            }
        }
    })
}
