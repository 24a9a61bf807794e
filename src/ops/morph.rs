//! `morph`: image A into image B, one frame or a sequence.

use super::inputs::load_pair;
use super::warp::{grid_on_border, read_grids, read_points};
use super::{Correspond, Done, Method, MethodOptions, Output, Report, Resize};
use crate::error::{Error, Invalid, Warning};
use crate::map::Timed;
use crate::morph::{Morph, MorphMap, MorphSettings};
use crate::raster::EdgeMode;
use crate::warp::spline::{sampled_mesh, subdivisions, GRID_MESH_TOLERANCE};
use crate::warp::ScatteredWarp;
use std::path::PathBuf;

/// A morph of two images.
#[derive(Clone, Debug)]
pub struct MorphJob {
    /// Image A (t = 0).
    pub a: PathBuf,
    /// Image B (t = 1).
    pub b: PathBuf,
    /// The same features in both (points or grids).
    pub correspond: Correspond,
    /// The method (default: triangles for points, mesh for grids).
    pub method: Option<Method>,
    /// Settings of the smooth-field methods.
    pub options: MethodOptions,
    /// Add the 8 border points to point correspondences.
    pub border: bool,
    /// What is done with a B of another size.
    pub resize: Resize,
    /// Eases, sampling, blend space.
    pub settings: MorphSettings,
    /// One frame at a time t, or the sequence (whose ease is not used: the morph has its own).
    pub output: Output,
    /// Largest input image, in pixels.
    pub max_pixels: u64,
}

impl MorphJob {
    /// Reads the inputs and makes the morph, with whether its frames need alpha.
    pub fn prepare(&self, report: &dyn Report) -> Result<(Morph, bool), Error> {
        let method = Method::resolve(self.method, self.correspond.inputs())?;
        let scattered = method.scattered(&self.options)?;
        let pair = load_pair(&self.a, &self.b, self.resize, self.max_pixels, report)?;
        let size = pair.a.image.dimensions();
        let in_alpha = pair.a.has_alpha || pair.b.has_alpha;
        let transparent_edge = self.settings.sampling.edge == EdgeMode::Transparent;
        let (map, covers) = match &self.correspond {
            Correspond::Grids { a, b } => {
                let (ga, gb) = read_grids(a, b, |p| pair.scale_b(p), report)?;
                let covers = grid_on_border(&ga.grid, size.0, size.1)
                    && grid_on_border(&gb.grid, size.0, size.1);
                let sub = subdivisions(&ga.grid, &gb.grid, GRID_MESH_TOLERANCE);
                (
                    MorphMap::Mesh(sampled_mesh(&ga.grid, &gb.grid, sub)),
                    covers,
                )
            }
            Correspond::Flow => {
                let (w, h) = size;
                if w < 8 || h < 8 {
                    return Err(Invalid::Combination(format!(
                        "{}: the images are {w}x{h}; a morph by optical flow (--auto) needs at least 8x8 pixels",
                        self.a.display()
                    ))
                    .into());
                }
                let settings = crate::flow::FlowSettings::default();
                let (fa, fb) =
                    crate::flow::optical_flow_both(&pair.a.image, &pair.b.image, &settings)
                        .map_err(|e| Invalid::Combination(e.to_string()))?;
                let fm = crate::morph::FlowMorph::new(fa, fb, 2);
                let bad = fm.inconsistent();
                if bad > 0.3 {
                    report.warn(&Warning::Note(format!(
                        "{:.0} % of the pixels fail the optical flow's forward-backward check: {} and {} look like different subjects; a morph by points (--points-a/--points-b) or lines (--lines-a/--lines-b) serves better",
                        bad * 100.0,
                        self.a.display(),
                        self.b.display()
                    )));
                }
                (MorphMap::Flow(Box::new(fm)), true)
            }
            Correspond::Lines { a, b } => {
                let (la, mut lb) = crate::io::lines::LineFile::read_pair(a, b)?;
                for s in &mut lb.segments {
                    s.p = pair.scale_b(s.p);
                    s.q = pair.scale_b(s.q);
                }
                crate::warp::lines::check_lines(&la.segments, &lb.segments, &self.options.lines)?;
                (
                    MorphMap::Lines {
                        a: la.segments,
                        b: lb.segments,
                        params: self.options.lines,
                    },
                    true,
                )
            }
            Correspond::Points { a, b } => {
                let mut c = read_points(a, b)?;
                for p in &mut c.b {
                    *p = pair.scale_b(*p);
                }
                if self.border {
                    c = c.with_border(size.0, size.1);
                }
                match scattered {
                    Some(method) => {
                        // Both directions are fitted by the frames; check both now.
                        ScatteredWarp::new(c.a.clone(), c.b.clone(), method)?;
                        (
                            MorphMap::Scattered {
                                a: c.a.clone(),
                                b: c.b.clone(),
                                method,
                                step: self.options.step,
                            },
                            true,
                        )
                    }
                    None => {
                        let mesh = c.morph_mesh()?;
                        for points in c.fold_overs(&mesh) {
                            report.warn(&Warning::FoldOver {
                                points,
                                first: "A",
                                second: "B",
                            });
                        }
                        (MorphMap::Mesh(mesh), self.border)
                    }
                }
            }
        };
        let alpha = in_alpha || !covers || transparent_edge;
        let morph = Morph::new(pair.a.image, pair.b.image, map, self.settings)?;
        Ok((morph, alpha))
    }
}

/// Runs a morph job.
pub fn morph(job: &MorphJob, report: &dyn Report) -> Result<Done, Error> {
    if let Output::Image { t, .. } = &job.output {
        if !(0.0..=1.0).contains(t) {
            return Err(Invalid::number("the time", *t, "must lie in [0, 1]").into());
        }
    }
    super::check_output(&job.output, false)?;
    let (morph, alpha) = job.prepare(report)?;
    let encoding = job.output.encoding(alpha)?;
    super::emit(&job.output, encoding, report, |t| Ok(morph.at(t).into()))
}
