//! A morph frame: two sources drawn through one [`PairPlan`] and mixed. The one path every morph
//! geometry's frames take through the engine.

use super::{
    draw, draw_blend, draw_dense, draw_dense_blend, draw_layer, BlendSpace, DestMesh, Layer,
    Sampling, Source,
};
use crate::geom::Point;
use crate::map::{DenseMap, Map, MapError, Plan, PlanRequest};
use image::RgbaImage;
use rayon::prelude::*;
use std::borrow::Cow;

/// How one side of a morph frame is drawn: where each frame pixel reads in that side's image.
pub enum Drawing<'a> {
    /// A mesh over the frame, each vertex knowing where it reads (see [`Plan`]).
    Plan(Cow<'a, Plan>),
    /// A dense field: every pixel's own source position.
    Dense(Box<dyn DenseMap + 'a>),
    /// A forward map from the side's image onto the frame, drawn through its dense field when
    /// it has one, else its plan within the tolerance (pixels) given beside it.
    Map(Box<dyn Map + 'a>, f64),
}

/// What the engine draws for one morph frame (see [`crate::morph::MorphGeometry`]).
pub enum PairPlan<'a> {
    /// One destination mesh for both sides, each vertex reading at `src_a` in A and `src_b` in
    /// B (a side that is not needed may have no positions): both layers are sampled and mixed
    /// in one pass.
    Shared {
        /// Vertex positions in the frame.
        dst: Cow<'a, [Point]>,
        /// Triangles (indices into the vertex lists).
        triangles: Cow<'a, [[u32; 3]]>,
        /// Node columns and rows when `dst` is a lattice (see [`Plan::lattice`]).
        lattice: Option<(usize, usize)>,
        /// Where each vertex reads in A.
        src_a: Cow<'a, [Point]>,
        /// Where each vertex reads in B.
        src_b: Cow<'a, [Point]>,
    },
    /// Each side drawn on its own (`None`: not drawn). With `seen`, a picture per side in that
    /// side's own frame (grey: how well the side sees the pixel, alpha: where it has one),
    /// drawn the same way, weights the mix pixel by pixel, and a pixel that neither side
    /// reaches takes the side nearer in time.
    Apart {
        /// Side A.
        a: Option<Drawing<'a>>,
        /// Side B.
        b: Option<Drawing<'a>>,
        /// The two sides' visibility pictures.
        seen: Option<[&'a Source<'a>; 2]>,
    },
}

impl PairPlan<'_> {
    /// Whether both sides share one destination mesh.
    pub fn is_shared(&self) -> bool {
        matches!(self, PairPlan::Shared { .. })
    }
}

/// A drawing with its map resolved into the field or plan that draws it.
enum Resolved<'a> {
    Plan(Cow<'a, Plan>),
    Dense(&'a dyn DenseMap),
    /// A map's own dense field.
    Field(Box<dyn DenseMap + 'a>),
}

impl Resolved<'_> {
    fn field(&self) -> Option<&dyn DenseMap> {
        match self {
            Resolved::Plan(_) => None,
            Resolved::Dense(f) => Some(*f),
            Resolved::Field(f) => Some(f.as_ref()),
        }
    }
}

fn resolve<'a>(
    drawing: &'a Drawing<'a>,
    source: &Source,
    target: (u32, u32),
) -> Result<Resolved<'a>, MapError> {
    Ok(match drawing {
        Drawing::Plan(p) => Resolved::Plan(Cow::Borrowed(p.as_ref())),
        Drawing::Dense(f) => Resolved::Dense(f.as_ref()),
        Drawing::Map(m, tolerance) => {
            let (w, h) = source.dims();
            let request = PlanRequest {
                source: (w as u32, h as u32),
                target,
                tolerance: *tolerance,
                step: None,
            };
            match m.dense(&request) {
                Some(f) => Resolved::Field(f),
                None => Resolved::Plan(Cow::Owned(m.plan(&request)?)),
            }
        }
    })
}

/// Draws one side into `out`.
fn draw_side(source: &Source, side: &Resolved, sampling: Sampling, out: &mut RgbaImage) {
    match side {
        Resolved::Plan(p) => draw(source, p, sampling, out),
        Resolved::Dense(f) => draw_dense(source, *f, sampling, out),
        Resolved::Field(f) => draw_dense(source, f.as_ref(), sampling, out),
    }
}

/// Draws a morph frame: A through its side of `plan` mixed with B through its side,
/// `(1 - d)·A' + d·B'` in `space`. Pixels no drawn side covers are left as they are.
pub fn draw_pair(
    a: &Source,
    b: &Source,
    plan: PairPlan,
    (d, space): (f32, BlendSpace),
    sampling: Sampling,
    out: &mut RgbaImage,
) -> Result<(), MapError> {
    if a.dims() != b.dims() {
        return Err(MapError::SourceSizes {
            a: a.dims(),
            b: b.dims(),
        });
    }
    match plan {
        PairPlan::Shared {
            dst,
            triangles,
            lattice,
            src_a,
            src_b,
        } => {
            check_shared(&dst, &triangles, lattice, [&src_a, &src_b], d)?;
            let mesh = DestMesh {
                dst: &dst,
                triangles: &triangles,
                lattice,
            };
            let la = Layer {
                source: a,
                src: &src_a,
            };
            let lb = Layer {
                source: b,
                src: &src_b,
            };
            if d == 0.0 {
                draw_layer(la, mesh, sampling, out);
            } else if d == 1.0 {
                draw_layer(lb, mesh, sampling, out);
            } else {
                draw_blend(la, lb, mesh, (d, space), sampling, out);
            }
            Ok(())
        }
        PairPlan::Apart {
            a: da,
            b: db,
            seen: Some(seen),
        } => {
            let size = out.dimensions();
            let side = |source: &Source, drawing: Option<&Drawing>, seen: &Source| {
                let mut img = RgbaImage::new(size.0, size.1);
                let mut vis = RgbaImage::new(size.0, size.1);
                if let Some(drawing) = drawing {
                    let r = resolve(drawing, source, size)?;
                    draw_side(source, &r, sampling, &mut img);
                    draw_side(seen, &r, sampling, &mut vis);
                }
                Ok::<_, MapError>((img, vis))
            };
            let (ia, va) = side(a, da.as_ref(), seen[0])?;
            let (ib, vb) = side(b, db.as_ref(), seen[1])?;
            mix_seen([&ia, &ib], [&va, &vb], d, space == BlendSpace::Linear, out);
            Ok(())
        }
        PairPlan::Apart {
            a: da,
            b: db,
            seen: None,
        } => {
            let size = out.dimensions();
            let ra = da.as_ref().map(|x| resolve(x, a, size)).transpose()?;
            let rb = db.as_ref().map(|x| resolve(x, b, size)).transpose()?;
            match (ra, rb) {
                (None, None) => {}
                (Some(r), None) => draw_side(a, &r, sampling, out),
                (None, Some(r)) => draw_side(b, &r, sampling, out),
                (Some(ra), Some(rb)) if ra.field().is_some() && rb.field().is_some() => {
                    let (fa, fb) = (ra.field().expect("checked"), rb.field().expect("checked"));
                    draw_dense_blend((a, fa), (b, fb), (d, space), sampling, out)
                }
                (Some(Resolved::Plan(pa)), Some(Resolved::Plan(pb)))
                    if pa.dst == pb.dst
                        && pa.triangles == pb.triangles
                        && pa.lattice == pb.lattice =>
                {
                    let la = Layer {
                        source: a,
                        src: &pa.src,
                    };
                    let lb = Layer {
                        source: b,
                        src: &pb.src,
                    };
                    draw_blend(la, lb, DestMesh::of(&pa), (d, space), sampling, out)
                }
                (Some(ra), Some(rb)) => {
                    let (w, h) = out.dimensions();
                    let (mut ia, mut ib) = (RgbaImage::new(w, h), RgbaImage::new(w, h));
                    draw_side(a, &ra, sampling, &mut ia);
                    draw_side(b, &rb, sampling, &mut ib);
                    mix_layers(&ia, &ib, d, space == BlendSpace::Linear, out);
                }
            }
            Ok(())
        }
    }
}

/// Refuses a shared mesh whose parts do not fit together: a triangle naming a vertex beyond
/// `dst`, the positions of a side that is drawn (A while `d` < 1, B while `d` > 0) not one per
/// vertex, a lattice shape that is not the vertex count.
fn check_shared(
    dst: &[Point],
    triangles: &[[u32; 3]],
    lattice: Option<(usize, usize)>,
    src: [&[Point]; 2],
    d: f32,
) -> Result<(), MapError> {
    let n = dst.len();
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(MapError::BadPlan(format!(
            "triangle {t:?} names a vertex beyond the {n}"
        )));
    }
    for (side, drawn, s) in [("A", d < 1.0, src[0]), ("B", d > 0.0, src[1])] {
        if drawn && s.len() != n {
            return Err(MapError::BadPlan(format!(
                "{n} vertices and {} positions in {side}",
                s.len()
            )));
        }
    }
    if lattice.is_some_and(|(c, r)| c.checked_mul(r) != Some(n)) {
        return Err(MapError::BadPlan(format!(
            "a lattice shape {lattice:?} over {n} vertices"
        )));
    }
    Ok(())
}

/// `fa`·pa + `fb`·pb mixed premultiplied (in linear light when `linear`), straight alpha out.
fn mix(pa: [u8; 4], pb: [u8; 4], fa: f32, fb: f32, linear: bool) -> [u8; 4] {
    let to_lin = |c: u8| {
        let v = c as f32 / 255.0;
        if linear {
            super::srgb_to_linear(v)
        } else {
            v
        }
    };
    let from_lin = |v: f32| {
        let v = if linear { super::linear_to_srgb(v) } else { v };
        (v * 255.0).round().clamp(0.0, 255.0) as u8
    };
    let alpha = fa * pa[3] as f32 + fb * pb[3] as f32;
    let mut px = [0u8; 4];
    for c in 0..3 {
        let m = fa * to_lin(pa[c]) * pa[3] as f32 + fb * to_lin(pb[c]) * pb[3] as f32;
        px[c] = if alpha > 0.0 { from_lin(m / alpha) } else { 0 };
    }
    px[3] = alpha.round().clamp(0.0, 255.0) as u8;
    px
}

fn pixel(img: &RgbaImage, k: usize) -> [u8; 4] {
    let r = &img.as_raw()[k..k + 4];
    [r[0], r[1], r[2], r[3]]
}

/// Two drawn layers mixed as `(1 - d)·a + d·b` into `out`.
fn mix_layers(a: &RgbaImage, b: &RgbaImage, d: f32, linear: bool, out: &mut RgbaImage) {
    let row_len = 4 * out.width() as usize;
    out.par_chunks_mut(row_len)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, px) in row.chunks_exact_mut(4).enumerate() {
                let k = y * row_len + 4 * x;
                px.copy_from_slice(&mix(pixel(a, k), pixel(b, k), 1.0 - d, d, linear));
            }
        });
}

/// Two drawn layers mixed with weights `(1 - d)·(ε + seen_a)` and `d·(ε + seen_b)` where both
/// cover (coverage from the seen pictures' alpha, visibility from their grey); a pixel neither
/// reaches takes the layer nearer in time.
fn mix_seen(
    layers: [&RgbaImage; 2],
    seen: [&RgbaImage; 2],
    d: f32,
    linear: bool,
    out: &mut RgbaImage,
) {
    let row_len = 4 * out.width() as usize;
    out.par_chunks_mut(row_len)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, px) in row.chunks_exact_mut(4).enumerate() {
                let k = y * row_len + 4 * x;
                let (pa, pb) = (pixel(layers[0], k), pixel(layers[1], k));
                let (sa, sb) = (pixel(seen[0], k), pixel(seen[1], k));
                let wa = (1.0 - d) * (sa[3] as f32 / 255.0) * (0.05 + sa[0] as f32 / 255.0);
                let wb = d * (sb[3] as f32 / 255.0) * (0.05 + sb[0] as f32 / 255.0);
                let total = wa + wb;
                if total <= 0.0 {
                    px.copy_from_slice(if d < 0.5 { &pa } else { &pb });
                    continue;
                }
                px.copy_from_slice(&mix(pa, pb, wa / total, wb / total, linear));
            }
        });
}
