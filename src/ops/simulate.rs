//! `simulate`: an image or SVG drawing as mass-spring bodies under gravity (XPBD), rendered
//! frame by frame through their deformed meshes.

use super::{write_frames, Done, Report};
use image::RgbaImage;
use std::path::PathBuf;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::geom::{Affine, Point, Vec2};
use warpmorph_core::map::{Map, PlanRequest};
use warpmorph_core::physics::{BodyMesh, Carry, Sim, SimSettings};
use warpmorph_core::raster::{draw, Filter, Sampling};
use warpmorph_io::inputs::load_image;
use warpmorph_io::sequence::{Frame, Sequence};
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::render::render;
use warpmorph_vector::{svg, Drawing, Rgba};

/// A simulation of an image or SVG drawing.
#[derive(Clone, Debug)]
pub struct SimulateJob {
    /// The image, or an SVG drawing (each filled element one body).
    pub input: PathBuf,
    /// Pinned points (each snaps to the nearest vertex within two mesh sizes).
    pub pins: Vec<Point>,
    /// The physics.
    pub settings: SimSettings,
    /// Target edge length of the meshes (default: about 3000 vertices in all).
    pub mesh_size: Option<f64>,
    /// Pixels added on every side of the canvas, for bodies that leave it.
    pub pad: u32,
    /// Where the frames go (its count is the number of frames; frame 0 is the rest state).
    pub sequence: Sequence,
    /// SVG: how far a deformed outline may stray from the exact deformed shape.
    pub tolerance: f64,
    /// Reconstruction filter of images.
    pub filter: Filter,
    /// SVG: background of rendered frames (default transparent).
    pub background: Option<Rgba>,
    /// Largest input, in pixels.
    pub max_pixels: u64,
}

/// Target vertex count of the default meshes.
const DEFAULT_VERTICES: f64 = 3000.0;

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

/// Runs a simulation job.
pub fn simulate(job: &SimulateJob, report: &dyn Report) -> Result<Done, Error> {
    job.settings
        .check()
        .map_err(|e| Error::from(Invalid::Combination(e.to_string())))?;
    if let Some(s) = job.mesh_size {
        if !(s.is_finite() && s > 0.0) {
            return Err(Invalid::number("the mesh size", s, "must be a positive number").into());
        }
    }
    if job.sequence.count < 1 {
        return Err(Invalid::Combination("--frames must be 1 or more".into()).into());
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
    let pins = pin_vertices(&mesh, &job.pins, size)?;
    let (fw, fh) = (w as f64, h as f64);
    let bounds = (
        Point::new(-49.5 * fw, -49.5 * fh),
        Point::new(50.5 * fw, 50.5 * fh),
    );
    let settings = SimSettings {
        radius: warpmorph_core::physics::sim::contact_radius(size),
        ..job.settings
    };
    let mut sim = Sim::from_mesh(&mesh, body, &pins, settings, bounds)
        .map_err(|e| Error::from(Invalid::Combination(e.to_string())))?;
    let last = job
        .sequence
        .slice
        .as_ref()
        .map_or(job.sequence.count - 1, |s| *s.end());
    let mut states = vec![mesh.points.clone()];
    for _ in 0..last {
        sim.step()
            .map_err(|e| Error::from(Invalid::Combination(e.to_string())))?;
        states.push(sim.positions().to_vec());
    }
    let frames = Frames {
        job,
        mesh: &mesh,
        states: &states,
        size: (w, h),
    };
    match content {
        Content::Image(img) => frames.image(&img, report),
        Content::Svg(d) => frames.svg(&d, report),
    }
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

/// The vertex of `mesh` nearest each pin, refused beyond two mesh sizes.
fn pin_vertices(mesh: &BodyMesh, pins: &[Point], size: f64) -> Result<Vec<u32>, Error> {
    let mut ids = Vec::new();
    for p in pins {
        let (k, d) = mesh.nearest(*p).unwrap_or((0, f64::INFINITY));
        if d > 2.0 * size {
            return Err(Invalid::Combination(format!(
                "--pin {},{}: no vertex of the body within {} (two mesh sizes); pins must lie on the body",
                warpmorph_core::fmt::Num(p.x),
                warpmorph_core::fmt::Num(p.y),
                warpmorph_core::fmt::Num(2.0 * size)
            ))
            .into());
        }
        ids.push(k);
    }
    Ok(ids)
}

/// The frames of a simulation: its mesh's states, drawn on a canvas padded on every side.
struct Frames<'a> {
    job: &'a SimulateJob,
    mesh: &'a BodyMesh,
    states: &'a [Vec<Point>],
    size: (u32, u32),
}

impl Frames<'_> {
    /// The padded canvas and the shift onto it.
    fn canvas(&self) -> (u32, u32, Vec2) {
        let pad = self.job.pad;
        let (w, h) = self.size;
        (w + 2 * pad, h + 2 * pad, Vec2::new(pad as f64, pad as f64))
    }

    /// The map from the rest mesh to frame `k`'s state.
    fn carry(&self, k: usize) -> Result<Carry, Error> {
        Ok(Carry::new(
            self.mesh.points.clone(),
            self.states[k].clone(),
            self.mesh.triangles.clone(),
        )?)
    }

    /// Writes the frames of an image (its pixels carried by the mesh; RGBA).
    fn image(&self, img: &warpmorph_io::image::Loaded, report: &dyn Report) -> Result<Done, Error> {
        let (job, (w, h)) = (self.job, self.size);
        let (cw, ch, shift) = self.canvas();
        let mut seq = job.sequence.clone();
        seq.encoding = warpmorph_io::image::Encoding::png(true);
        let source = warpmorph_io::inputs::source(img);
        let sampling = Sampling {
            filter: job.filter,
            ..Sampling::default()
        };
        write_frames(&seq, report, |k| {
            let mut out = RgbaImage::new(cw, ch);
            if k == 0 {
                image::imageops::replace(&mut out, &img.image, job.pad as i64, job.pad as i64);
                return Ok(out.into());
            }
            let plan = self
                .carry(k)?
                .plan(&PlanRequest::same_size(w, h))?
                .map_positions(|p| p + shift, |p| p);
            draw(&source, &plan, sampling, &mut out);
            Ok(out.into())
        })
    }

    /// Writes the frames of a drawing (its outlines' vertices carried; SVG too when asked).
    fn svg(&self, d: &Drawing, report: &dyn Report) -> Result<Done, Error> {
        let job = self.job;
        let (cw, ch, shift) = self.canvas();
        let mut seq = job.sequence.clone();
        seq.encoding = warpmorph_io::image::Encoding::png(job.background.is_none());
        let name = warpmorph_core::fmt::display_name(&job.input);
        let want_svg = seq.svg;
        let place = |mut d: Drawing| {
            d.transform(&Affine::translate(shift));
            (d.width, d.height) = (cw as f32, ch as f32);
            d
        };
        write_frames(&seq, report, |k| {
            let moved = if k == 0 {
                d.clone()
            } else {
                deform_drawing(d, &self.carry(k)?, job.tolerance)
                    .map_err(|e| Error::from(e).within(name.clone()))?
            };
            let out = place(moved);
            Ok(Frame {
                image: render(&out, job.background),
                svg: want_svg.then(|| svg::write_svg_on(&out, job.background)),
            })
        })
    }
}

fn polygon_area(p: &[Point]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i].x * p[(i + 1) % n].y - p[(i + 1) % n].x * p[i].y)
        .sum::<f64>()
        / 2.0
}
