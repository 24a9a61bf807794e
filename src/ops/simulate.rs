//! `simulate`: an image or SVG drawing as elastic bodies in physical units (quadratic finite
//! elements, Newmark steps; see warpmorph-core's `physics::sim`), rendered frame by frame
//! through their deformed meshes, or their equilibrium as one picture (`--static`).

use super::{write_frames, Done, Output, Report};
use image::RgbaImage;
use std::path::PathBuf;
use std::sync::Arc;
use warpmorph_core::error::{Error, Invalid, Warning};
use warpmorph_core::geom::{Affine, Point, Vec2};
use warpmorph_core::map::{Map, PlanRequest};
use warpmorph_core::physics::{BodyMesh, Carry, Pin, Sim, SimRun, SimSettings};
use warpmorph_core::raster::{draw, Filter, Sampling};
use warpmorph_io::inputs::load_image;
use warpmorph_io::sequence::{Frame, Sequence};
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::render::render;
use warpmorph_vector::{svg, Drawing, Rgba};

/// What a simulation writes.
#[derive(Clone, Debug)]
pub enum SimOutput {
    /// The frames of the run (its count is the number of frames; frame 0 is the rest state).
    Frames(Sequence),
    /// The equilibrium under the loads and pins, as one image (or SVG, for a drawing).
    Equilibrium(Output),
}

/// A simulation of an image or SVG drawing.
#[derive(Clone, Debug)]
pub struct SimulateJob {
    /// The image, or an SVG drawing (each filled element one body).
    pub input: PathBuf,
    /// What holds the bodies.
    pub pins: Vec<Pin>,
    /// The physics.
    pub settings: SimSettings,
    /// Target edge length of the meshes (default: about 3000 vertices in all).
    pub mesh_size: Option<f64>,
    /// Pixels added on every side of the canvas, for bodies that leave it.
    pub pad: u32,
    /// Where the frames or the equilibrium go.
    pub output: SimOutput,
    /// Where checkpoints are kept (every 24 frames), so that a slice starts from the nearest.
    pub cache: Option<PathBuf>,
    /// SVG: how far a deformed outline may stray from the exact deformed shape.
    pub tolerance: f64,
    /// Reconstruction filter of images.
    pub filter: Filter,
    /// SVG: background of rendered frames (default transparent).
    pub background: Option<Rgba>,
    /// Largest input, in pixels.
    pub max_pixels: u64,
}

/// Target vertex count of the default meshes (each triangle a quadratic element: about four
/// times as many nodes).
const DEFAULT_VERTICES: f64 = 1000.0;

/// The bodies of the input, meshed into one vertex set: the mesh and each vertex's body.
fn bodies(polygons_by_body: &[Vec<Vec<Point>>], size: f64) -> Result<(BodyMesh, Vec<u32>), Error> {
    let mut all = BodyMesh {
        points: Vec::new(),
        triangles: Vec::new(),
        chosen: Vec::new(),
    };
    let mut body = Vec::new();
    for (b, polys) in polygons_by_body.iter().enumerate() {
        let m = match BodyMesh::from_polygons(polys, size, &[]) {
            Ok(m) => m,
            Err(warpmorph_core::physics::BodyError::Empty) => continue,
            Err(e) => return Err(Invalid::Combination(e.to_string()).into()),
        };
        let base = all.points.len() as u32;
        all.points.extend(&m.points);
        all.triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
        body.extend(std::iter::repeat_n(b as u32, m.points.len()));
    }
    if all.points.is_empty() {
        return Err(Invalid::Combination(
            "nothing to simulate: no filled shape (or no pixel with alpha above 0)".into(),
        )
        .into());
    }
    Ok((all, body))
}

/// What a simulation moves: a raster image or an SVG drawing.
enum Content {
    Image(warpmorph_io::image::Loaded),
    Svg(Drawing),
}

fn sim_error(e: warpmorph_core::physics::SimError) -> Error {
    Invalid::Combination(e.to_string()).into()
}

/// Runs a simulation job.
pub fn simulate(job: &SimulateJob, report: &dyn Report) -> Result<Done, Error> {
    job.settings.check().map_err(sim_error)?;
    let density = job.settings.material.density;
    if density < 10.0 {
        report.warn(&Warning::Note(format!(
            "--density {} kg/m³ is lighter than air: densities are kg/m³ now (rubber is 1100), a value meant per pixel² no longer applies",
            warpmorph_core::fmt::Num(density)
        )));
    }
    if let Some(s) = job.mesh_size {
        if !(s.is_finite() && s > 0.0) {
            return Err(Invalid::number("the mesh size", s, "must be a positive number").into());
        }
    }
    match &job.output {
        SimOutput::Frames(seq) if seq.count < 1 => {
            return Err(Invalid::Combination("--frames must be 1 or more".into()).into())
        }
        SimOutput::Frames(seq) => warpmorph_io::sequence::prepare::<Error>(seq)?,
        SimOutput::Equilibrium(out) => super::check_output(out, super::is_svg(&job.input))?,
    }
    let (content, w, h, polygons) = read_content(job)?;
    let area: f64 = polygons
        .iter()
        .flatten()
        .map(|p| polygon_area(p).abs())
        .sum::<f64>()
        .max(1.0);
    let size = job
        .mesh_size
        .unwrap_or_else(|| (area / DEFAULT_VERTICES).sqrt().max(0.5));
    let (mesh, body) = bodies(&polygons, size)?;
    let (fw, fh) = (w as f64, h as f64);
    let bounds = (
        Point::new(-49.5 * fw, -49.5 * fh),
        Point::new(50.5 * fw, 50.5 * fh),
    );
    let sim = Sim::from_mesh(&mesh, body, &job.pins, job.settings, bounds).map_err(sim_error)?;
    let frames = match &job.output {
        SimOutput::Equilibrium(_) => {
            let mut held = sim.clone();
            held.settle().map_err(sim_error)?;
            Frames {
                job,
                rest: sim.rest().to_vec(),
                triangles: sim.triangles().to_vec(),
                states: vec![None, Some(Arc::new(held.positions().to_vec()))],
                size: (w, h),
            }
        }
        SimOutput::Frames(seq) => run(job, seq, sim, (w, h), report)?,
    };
    match content {
        Content::Image(img) => frames.image(&img, report),
        Content::Svg(d) => frames.svg(&d, report),
    }
}

/// The states of the frames a sequence writes, simulated in order (from the nearest
/// checkpoint in `--cache`, if any), all before the first frame is written.
fn run<'a>(
    job: &'a SimulateJob,
    seq: &Sequence,
    sim: Sim,
    size: (u32, u32),
    report: &dyn Report,
) -> Result<Frames<'a>, Error> {
    let rest = sim.rest().to_vec();
    let triangles = sim.triangles().to_vec();
    let run = SimRun::new(sim);
    if let Some(dir) = &job.cache {
        run.use_checkpoints(Arc::new(warpmorph_io::checkpoints::DirStore::new(
            dir,
            run.fingerprint(),
        )));
    }
    let wanted: Vec<usize> = match &seq.slice {
        Some(s) => s.clone().collect(),
        None => (0..seq.count).collect(),
    };
    let mut states = vec![None; seq.count];
    for &k in &wanted {
        if k > 0 {
            states[k] = Some(run.positions(k).map_err(sim_error)?);
        }
    }
    for w in run.warnings() {
        report.warn(&Warning::Note(w));
    }
    Ok(Frames {
        job,
        rest,
        triangles,
        states,
        size,
    })
}

/// The input read, with its size and the filled outlines of its bodies (one list per body).
#[allow(clippy::type_complexity)]
fn read_content(job: &SimulateJob) -> Result<(Content, u32, u32, Vec<Vec<Vec<Point>>>), Error> {
    if super::is_svg(&job.input) {
        let d = svg::read_svg_limited(&job.input, job.max_pixels)?;
        let polys: Vec<Vec<Vec<Point>>> = d
            .shapes
            .iter()
            .filter(|s| s.style.fill.is_some())
            .map(|s| {
                s.subpaths
                    .iter()
                    .map(|sp| sp.flatten(0.05))
                    .filter(|p| p.len() >= 3)
                    .collect()
            })
            .collect();
        let (w, h) = (d.width.ceil() as u32, d.height.ceil() as u32);
        return Ok((Content::Svg(d), w.max(1), h.max(1), polys));
    }
    let img = load_image(&job.input, job.max_pixels)?;
    let (w, h) = img.image.dimensions();
    let (alpha, size) = super::image_body(&img, job.mesh_size, DEFAULT_VERTICES);
    let poly = vec![warpmorph_core::physics::body::image_polygons(
        w,
        h,
        alpha.as_deref(),
        size,
    )];
    Ok((Content::Image(img), w, h, poly))
}

/// The frames of a simulation: its nodes' states, drawn on a canvas padded on every side.
struct Frames<'a> {
    job: &'a SimulateJob,
    rest: Vec<Point>,
    triangles: Vec<[u32; 3]>,
    /// By frame; None at rest (frame 0) and for frames not written.
    states: Vec<Option<Arc<Vec<Point>>>>,
    size: (u32, u32),
}

impl Frames<'_> {
    /// The padded canvas and the shift onto it.
    fn canvas(&self) -> (u32, u32, Vec2) {
        let pad = self.job.pad;
        let (w, h) = self.size;
        (w + 2 * pad, h + 2 * pad, Vec2::new(pad as f64, pad as f64))
    }

    /// The map from the rest mesh to frame `k`'s state (None: at rest).
    fn carry(&self, k: usize) -> Result<Option<Carry>, Error> {
        let Some(Some(state)) = self.states.get(k) else {
            return Ok(None);
        };
        Ok(Some(Carry::new(
            self.rest.clone(),
            state.to_vec(),
            self.triangles.clone(),
        )?))
    }

    /// The frame index of an output's time: the equilibrium is frame 1.
    fn frame_of(t: f64) -> usize {
        usize::from(t > 0.0)
    }

    /// Writes the frames (or the equilibrium) of an image: its pixels carried by the mesh.
    fn image(&self, img: &warpmorph_io::image::Loaded, report: &dyn Report) -> Result<Done, Error> {
        let job = self.job;
        let (w, h) = self.size;
        let (cw, ch, shift) = self.canvas();
        let source = warpmorph_io::inputs::source(img);
        let sampling = Sampling {
            filter: job.filter,
            ..Sampling::default()
        };
        let frame = |k: usize| -> Result<RgbaImage, Error> {
            let mut out = RgbaImage::new(cw, ch);
            match self.carry(k)? {
                None => {
                    image::imageops::replace(&mut out, &img.image, job.pad as i64, job.pad as i64)
                }
                Some(carry) => {
                    let plan = carry
                        .plan(&PlanRequest::same_size(w, h))?
                        .map_positions(|p| p + shift, |p| p);
                    draw(&source, &plan, sampling, &mut out);
                }
            }
            Ok(out)
        };
        match &job.output {
            SimOutput::Frames(seq) => {
                let mut seq = seq.clone();
                seq.encoding = warpmorph_io::image::Encoding::png(true);
                write_frames(&seq, report, |k| Ok(frame(k)?.into()))
            }
            SimOutput::Equilibrium(out) => {
                let encoding = out.encoding(true)?;
                super::emit(out, encoding, report, |t| {
                    Ok(frame(Self::frame_of(t))?.into())
                })
            }
        }
    }

    /// Writes the frames (or the equilibrium) of a drawing: its outlines' vertices carried.
    fn svg(&self, d: &Drawing, report: &dyn Report) -> Result<Done, Error> {
        let job = self.job;
        let (cw, ch, shift) = self.canvas();
        let name = warpmorph_core::fmt::display_name(&job.input);
        let drawing = |k: usize| -> Result<Drawing, Error> {
            let mut out = match self.carry(k)? {
                None => d.clone(),
                Some(carry) => deform_drawing(d, &carry, job.tolerance)
                    .map_err(|e| Error::from(e).within(name.clone()))?,
            };
            out.transform(&Affine::translate(shift));
            (out.width, out.height) = (cw as f32, ch as f32);
            Ok(out)
        };
        match &job.output {
            SimOutput::Frames(seq) => {
                let mut seq = seq.clone();
                seq.encoding = warpmorph_io::image::Encoding::png(job.background.is_none());
                let want_svg = seq.svg;
                write_frames(&seq, report, |k| {
                    let out = drawing(k)?;
                    Ok(Frame {
                        image: render(&out, job.background),
                        svg: want_svg.then(|| svg::write_svg_on(&out, job.background)),
                    })
                })
            }
            SimOutput::Equilibrium(out) => {
                super::emit_drawings(out, job.background, report, |t| drawing(Self::frame_of(t)))
            }
        }
    }
}

fn polygon_area(p: &[Point]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i].x * p[(i + 1) % n].y - p[(i + 1) % n].x * p[i].y)
        .sum::<f64>()
        / 2.0
}
