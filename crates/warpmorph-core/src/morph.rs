//! Image morphing: both images warped to in-between points and cross-dissolved.
//!
//! At time t the points are P(t) = (1 - b(t))·Pa + b(t)·Pb with the warp ease b, and the frame is
//! (1 - d(t))·A' + d(t)·B' with the dissolve ease d, where A' and B' are A and B warped onto P(t)
//! through one triangulation (of the mean points) shared by every frame.

use crate::ease::Ease;
use crate::flow::Flow;
use crate::geom::Point;
use crate::geom::Segment;
use crate::map::{ImageMesh, Timed};
use crate::mesh::{border_points, Mesh, SetError};
use crate::raster::{
    draw_blend, draw_dense, draw_dense_blend, draw_layer, BlendSpace, DestMesh, Layer, Sampling,
    Source,
};
use crate::warp::cubic::CubicField;
use crate::warp::lines::{line_plans, lines_at, LineField, LineParams};
use crate::warp::scattered::{Scattered, ScatteredMap};
use image::RgbaImage;
use rayon::prelude::*;

/// What moves the pixels of a morph.
#[derive(Clone, Debug)]
pub enum MorphMap {
    /// A triangle mesh (feature-point Delaunay, or a spline grid sampled finely): piecewise
    /// affine, `points_a` in A and `points_b` in B.
    Mesh(Mesh),
    /// Scattered points interpolated by TPS or MLS, the fields sampled at nodes `step` pixels
    /// apart (default [`Scattered::default_step`]).
    Scattered {
        /// Points in A.
        a: Vec<Point>,
        /// The same points in B.
        b: Vec<Point>,
        /// The interpolation.
        method: Scattered,
        /// Node spacing of the drawn fields (1 = exact at every pixel).
        step: Option<usize>,
    },
    /// Dense optical flow both ways (no points): A is carried forward by b(t)·F(A→B) and B
    /// back by (1 - b(t))·F(B→A), each by a fine mesh over its image, and where only one side
    /// sees a pixel (forward-backward consistency) that side is favoured.
    Flow(Box<FlowMorph>),
    /// Beier–Neely feature lines: `a[i]` in A is `b[i]` in B; in between, the lines move by
    /// their midpoints, lengths and angles.
    Lines {
        /// Lines in A.
        a: Vec<Segment>,
        /// The same lines in B.
        b: Vec<Segment>,
        /// The weights.
        params: LineParams,
    },
}

/// The fields of a flow morph.
#[derive(Clone, Debug)]
pub struct FlowMorph {
    /// A to B.
    pub forward: Flow,
    /// B to A.
    pub backward: Flow,
    /// Per pixel of A: whether its flow is consistent with the way back (else occluded).
    pub seen_a: Vec<bool>,
    /// Per pixel of B, the same.
    pub seen_b: Vec<bool>,
    /// Node spacing of the carrying meshes, pixels.
    pub step: usize,
}

impl FlowMorph {
    /// The morph fields of two flows (A to B and back).
    pub fn new(forward: Flow, backward: Flow, step: usize) -> FlowMorph {
        let seen_a = forward.consistent(&backward);
        let seen_b = backward.consistent(&forward);
        FlowMorph {
            forward,
            backward,
            seen_a,
            seen_b,
            step: step.max(1),
        }
    }

    /// The share of pixels of A and of B whose flow fails the consistency check.
    pub fn inconsistent(&self) -> f64 {
        let bad = self
            .seen_a
            .iter()
            .chain(&self.seen_b)
            .filter(|s| !**s)
            .count();
        bad as f64 / (self.seen_a.len() + self.seen_b.len()).max(1) as f64
    }

    /// A mesh over the image of `flow` whose nodes are moved by `k`·flow: the mesh (its nodes
    /// the source positions) and the moved nodes.
    fn carried(flow: &Flow, k: f64, step: usize) -> (ImageMesh, Vec<Point>) {
        let mesh = ImageMesh::new(flow.w, flow.h, step);
        let dst = mesh
            .points
            .iter()
            .map(|p| {
                let (u, v) = flow.sample(p.x as f32, p.y as f32);
                Point::new(p.x + k * u as f64, p.y + k * v as f64)
            })
            .collect();
        (mesh, dst)
    }
}

/// A morph through several key images at increasing times (first 0, last 1): segment i morphs
/// key i into key i + 1 with its own settings (eases). At a key's time the frame is that key,
/// byte for byte, when its segments end on the inputs as a two-image morph does.
pub struct KeyMorph {
    segments: Vec<Morph>,
    times: Vec<f64>,
}

impl KeyMorph {
    /// The morph of `segments` (segment i from key i to key i + 1) with key `times`.
    pub fn new(segments: Vec<Morph>, times: Vec<f64>) -> KeyMorph {
        assert!(
            times.len() == segments.len() + 1 && times.len() >= 2,
            "one time per key, two keys at least"
        );
        KeyMorph { segments, times }
    }

    /// The frame at time `t` in [0, 1].
    pub fn at(&self, t: f64) -> RgbaImage {
        let (i, u) = crate::keys::locate(&self.times, t);
        self.segments[i].at(u)
    }

    /// Width and height of the frames.
    pub fn size(&self) -> (u32, u32) {
        self.segments[0].size()
    }
}

/// A picture of which pixels are seen: opaque white where seen, opaque black where not.
fn seen_picture(seen: &[bool], w: u32, h: u32) -> RgbaImage {
    let mut img = RgbaImage::new(w, h);
    for (p, s) in img.pixels_mut().zip(seen) {
        let v = if *s { 255 } else { 0 };
        *p = image::Rgba([v, v, v, 255]);
    }
    img
}

/// How a morph is rendered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorphSettings {
    /// b(t): how the points move.
    pub warp_ease: Ease,
    /// d(t): how the colours mix.
    pub dissolve_ease: Ease,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// Where colours are mixed.
    pub blend: BlendSpace,
}

impl Default for MorphSettings {
    fn default() -> Self {
        MorphSettings {
            warp_ease: Ease::Linear,
            dissolve_ease: Ease::Linear,
            sampling: Sampling::default(),
            blend: BlendSpace::Srgb,
        }
    }
}

/// Why a morph cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MorphError {
    /// The images differ in size.
    #[error("the images differ in size: {}x{} and {}x{}", .a.0, .a.1, .b.0, .b.1)]
    SizeMismatch {
        /// Width and height of A.
        a: (u32, u32),
        /// Of B.
        b: (u32, u32),
    },
    /// The points cannot be triangulated.
    #[error(transparent)]
    Mesh(#[from] SetError),
}

/// A morph of image A (at t = 0) into image B (at t = 1).
pub struct Morph {
    a: Source<'static>,
    b: Source<'static>,
    map: MorphMap,
    settings: MorphSettings,
}

impl Morph {
    /// A morph of `a` into `b` (of one size) moved by `map`.
    pub fn new(
        a: RgbaImage,
        b: RgbaImage,
        map: MorphMap,
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        if a.dimensions() != b.dimensions() {
            return Err(MorphError::SizeMismatch {
                a: a.dimensions(),
                b: b.dimensions(),
            });
        }
        Ok(Morph {
            a: Source::owned(a),
            b: Source::owned(b),
            map,
            settings,
        })
    }

    /// The classic morph: corresponding feature points in A and B (same count, same order),
    /// the 8 border points of the frame added to both, one Delaunay triangulation of their mean.
    pub fn from_points(
        a: RgbaImage,
        b: RgbaImage,
        points_a: &[Point],
        points_b: &[Point],
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        let (w, h) = a.dimensions();
        let (mut pa, mut pb) = (points_a.to_vec(), points_b.to_vec());
        for p in border_points(w, h) {
            if !pa.contains(&p) && !pb.contains(&p) {
                pa.push(p);
                pb.push(p);
            }
        }
        let mesh = Mesh::for_morph(pa, pb)?;
        Morph::new(a, b, MorphMap::Mesh(mesh), settings)
    }

    /// What moves the pixels.
    pub fn map(&self) -> &MorphMap {
        &self.map
    }

    /// Width and height of the frames.
    pub fn size(&self) -> (u32, u32) {
        self.a.image().dimensions()
    }

    /// Image B as the morph holds it (of A's size): the frame at t = 1, byte for byte.
    pub fn target(&self) -> &RgbaImage {
        self.b.image()
    }

    /// Whether either input has a pixel that is not opaque.
    pub fn has_alpha(&self) -> bool {
        !self.a.is_opaque() || !self.b.is_opaque()
    }

    /// The frame at time `t` in [0, 1] drawn into `out` (of the frames' size; pixels the mesh
    /// does not cover are left as they are). t = 0 gives A and t = 1 gives B, byte for byte.
    pub fn frame_into(&self, t: f64, out: &mut RgbaImage) {
        let s = &self.settings;
        let bt = s.warp_ease.apply(t);
        let d = s.dissolve_ease.apply(t) as f32;
        match &self.map {
            MorphMap::Mesh(m) => {
                // The ends are the inputs themselves when the mesh holds the frame's corners (as
                // with border points): drawn through a mesh that folds over, the identity would
                // leave the folded triangles' gaps.
                let (w, h) = (out.width() as f64 - 1.0, out.height() as f64 - 1.0);
                let framed = |pts: &[Point]| {
                    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
                        .iter()
                        .all(|&(x, y)| pts.contains(&Point::new(x, y)))
                };
                if bt == 0.0 && d == 0.0 && framed(&m.points_a) {
                    out.copy_from_slice(self.a.image());
                    return;
                }
                if bt == 1.0 && d == 1.0 && framed(&m.points_b) {
                    out.copy_from_slice(self.b.image());
                    return;
                }
                let dst = m.points_at(bt);
                let mesh = DestMesh {
                    dst: &dst,
                    triangles: &m.triangles,
                    lattice: None,
                };
                self.layers(mesh, &m.points_a, &m.points_b, d, out);
            }
            MorphMap::Flow(fm) => {
                if self.copy_end(bt, d, out) {
                    return;
                }
                self.flow_frame(fm, bt, d, out);
            }
            MorphMap::Lines { a, b, params } => {
                if self.copy_end(bt, d, out) {
                    return;
                }
                let dst = lines_at(a, b, bt);
                let fa = (d < 1.0).then(|| LineField::new(&dst, a, *params));
                let fb = (d > 0.0).then(|| LineField::new(&dst, b, *params));
                let fields: Vec<&LineField> =
                    [fa.as_ref(), fb.as_ref()].into_iter().flatten().collect();
                let mut plans = line_plans(&fields, out.dimensions()).into_iter();
                let sa = fa
                    .map(|_| plans.next().expect("A's plan"))
                    .unwrap_or_default();
                let sb = fb
                    .map(|_| plans.next().expect("B's plan"))
                    .unwrap_or_default();
                let shared = if sa.dst.is_empty() { &sb } else { &sa };
                let mesh = DestMesh {
                    dst: &shared.dst,
                    triangles: &shared.triangles,
                    lattice: None,
                };
                self.layers(mesh, &sa.src, &sb.src, d, out);
            }
            MorphMap::Scattered { a, b, method, step } => {
                // The ends are the inputs themselves (the fitted identity would only come close).
                if self.copy_end(bt, d, out) {
                    return;
                }
                let dst: Vec<Point> = a.iter().zip(b).map(|(p, q)| p.lerp(*q, bt)).collect();
                if step.is_none() {
                    // Each field read at every pixel, within FIELD_TOLERANCE of the exact one.
                    let fa = (d < 1.0).then(|| ScatteredMap::fit(*method, &dst, a).ok());
                    let fb = (d > 0.0).then(|| ScatteredMap::fit(*method, &dst, b).ok());
                    if !matches!(fa, Some(None)) && !matches!(fb, Some(None)) {
                        let size = out.dimensions();
                        let ca = fa
                            .as_ref()
                            .and_then(Option::as_ref)
                            .map(|m| CubicField::new(m, size, method.dense_step()));
                        let cb = fb
                            .as_ref()
                            .and_then(Option::as_ref)
                            .map(|m| CubicField::new(m, size, method.dense_step()));
                        self.dense_layers(ca.as_ref(), cb.as_ref(), d, out);
                        return;
                    }
                }
                let nodes = ImageMesh::new(
                    out.width() as usize,
                    out.height() as usize,
                    step.unwrap_or(method.default_step()),
                );
                let field = |src: &[Point]| -> Vec<Point> {
                    // A fit can only fail where P(t) degenerates (all points on a line): hold
                    // still there.
                    let map = ScatteredMap::fit(*method, &dst, src).ok();
                    nodes
                        .points
                        .par_iter()
                        .map(|&p| map.as_ref().map_or(p, |m| m.eval(p)))
                        .collect()
                };
                let sa = if d < 1.0 { field(a) } else { Vec::new() };
                let sb = if d > 0.0 { field(b) } else { Vec::new() };
                let mesh = DestMesh {
                    dst: &nodes.points,
                    triangles: &nodes.triangles,
                    lattice: Some((nodes.cols, nodes.rows)),
                };
                self.layers(mesh, &sa, &sb, d, out);
            }
        }
    }

    /// At an end (nothing moved and nothing mixed, or everything), the input itself copied
    /// into `out`: whether it was.
    fn copy_end(&self, bt: f64, d: f32, out: &mut RgbaImage) -> bool {
        if bt == 0.0 && d == 0.0 {
            out.copy_from_slice(self.a.image());
        } else if bt == 1.0 && d == 1.0 {
            out.copy_from_slice(self.b.image());
        } else {
            return false;
        }
        true
    }

    /// A flow morph's frame: each side carried by its mesh, with its seen-mask carried the same
    /// way, mixed with weights (1 - d)·(ε + seen_a) and d·(ε + seen_b) where both cover.
    fn flow_frame(&self, fm: &FlowMorph, bt: f64, d: f32, out: &mut RgbaImage) {
        let (w, h) = out.dimensions();
        let s = &self.settings;
        let side = |flow: &Flow, k: f64, source: &Source, seen: &[bool]| {
            let (mesh, dst) = FlowMorph::carried(flow, k, fm.step);
            let dm = DestMesh {
                dst: &dst,
                triangles: &mesh.triangles,
                lattice: None,
            };
            let layer = |src: &Source| {
                let mut img = RgbaImage::new(w, h);
                let l = Layer {
                    source: src,
                    src: &mesh.points,
                };
                draw_layer(l, dm, s.sampling, &mut img);
                img
            };
            let seen_src = Source::owned(seen_picture(seen, w, h));
            (layer(source), layer(&seen_src))
        };
        let blank = || (RgbaImage::new(w, h), RgbaImage::new(w, h));
        let (ia, va) = if d < 1.0 {
            side(&fm.forward, bt, &self.a, &fm.seen_a)
        } else {
            blank()
        };
        let (ib, vb) = if d > 0.0 {
            side(&fm.backward, 1.0 - bt, &self.b, &fm.seen_b)
        } else {
            blank()
        };
        let linear = s.blend == BlendSpace::Linear;
        let to_lin = |c: u8| {
            let v = c as f32 / 255.0;
            if linear {
                crate::raster::srgb_to_linear(v)
            } else {
                v
            }
        };
        let from_lin = |v: f32| {
            let v = if linear {
                crate::raster::linear_to_srgb(v)
            } else {
                v
            };
            (v * 255.0).round().clamp(0.0, 255.0) as u8
        };
        let row_len = 4 * w as usize;
        out.par_chunks_mut(row_len)
            .enumerate()
            .for_each(|(y, row)| {
                let at = |img: &RgbaImage, x: usize| {
                    let k = y * row_len + 4 * x;
                    let r = &img.as_raw()[k..k + 4];
                    [r[0], r[1], r[2], r[3]]
                };
                for (x, px) in row.chunks_exact_mut(4).enumerate() {
                    let (pa, pb) = (at(&ia, x), at(&ib, x));
                    let (sa, sb) = (at(&va, x), at(&vb, x));
                    // Coverage from the seen-masks' alpha, visibility from their grey.
                    let wa = (1.0 - d) * (sa[3] as f32 / 255.0) * (0.05 + sa[0] as f32 / 255.0);
                    let wb = d * (sb[3] as f32 / 255.0) * (0.05 + sb[0] as f32 / 255.0);
                    let total = wa + wb;
                    if total <= 0.0 {
                        // Neither side reaches this pixel: the nearer one in time.
                        px.copy_from_slice(if d < 0.5 { &pa } else { &pb });
                        continue;
                    }
                    let (fa, fb) = (wa / total, wb / total);
                    let alpha = fa * pa[3] as f32 + fb * pb[3] as f32;
                    for c in 0..3 {
                        // Mixed premultiplied.
                        let m =
                            fa * to_lin(pa[c]) * pa[3] as f32 + fb * to_lin(pb[c]) * pb[3] as f32;
                        px[c] = if alpha > 0.0 { from_lin(m / alpha) } else { 0 };
                    }
                    px[3] = alpha.round().clamp(0.0, 255.0) as u8;
                }
            });
    }

    /// [`Morph::layers`] through dense fields: A's (absent when d = 1) and B's (absent when
    /// d = 0).
    fn dense_layers(
        &self,
        fa: Option<&CubicField>,
        fb: Option<&CubicField>,
        d: f32,
        out: &mut RgbaImage,
    ) {
        let s = &self.settings;
        match (fa, fb) {
            (Some(fa), Some(fb)) => {
                draw_dense_blend((&self.a, fa), (&self.b, fb), (d, s.blend), s.sampling, out)
            }
            (Some(fa), None) => draw_dense(&self.a, fa, s.sampling, out),
            (None, Some(fb)) => draw_dense(&self.b, fb, s.sampling, out),
            (None, None) => {}
        }
    }

    /// Draws A through `src_a` and B through `src_b` (each only where its weight is not 0).
    fn layers(
        &self,
        mesh: DestMesh,
        src_a: &[Point],
        src_b: &[Point],
        d: f32,
        out: &mut RgbaImage,
    ) {
        let s = &self.settings;
        let la = Layer {
            source: &self.a,
            src: src_a,
        };
        let lb = Layer {
            source: &self.b,
            src: src_b,
        };
        if d == 0.0 {
            draw_layer(la, mesh, s.sampling, out);
        } else if d == 1.0 {
            draw_layer(lb, mesh, s.sampling, out);
        } else {
            draw_blend(la, lb, mesh, (d, s.blend), s.sampling, out);
        }
    }
}

impl Timed for Morph {
    type Output = RgbaImage;
    /// The frame at time `t` in [0, 1]; pixels the mesh does not cover are transparent.
    fn at(&self, t: f64) -> RgbaImage {
        let (w, h) = self.size();
        let mut out = RgbaImage::new(w, h);
        self.frame_into(t, &mut out);
        out
    }
}
