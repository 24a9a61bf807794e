//! Dense inverse search (Kroeger, Timofte, Dai and Van Gool, "Fast Optical Flow using Dense
//! Inverse Search", ECCV 2016), coarse to fine: at each pyramid level a grid of overlapping
//! patches of A is aligned in B by inverse-compositional Gauss–Newton (mean-normalised SSD),
//! the patches' flows are blended into a dense field weighted by their photometric fit, and the
//! field is refined variationally (brightness constancy, Charbonnier penalties, SOR). Unlike
//! OpenCV's medium preset, which stops at half resolution, the search and the refinement run
//! down to full resolution.

use super::plane::Plane;
use super::Flow;
use rayon::prelude::*;

/// The settings of the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowSettings {
    /// Side of the patches, pixels.
    pub patch: usize,
    /// Patch spacing, pixels.
    pub stride: usize,
    /// Gauss–Newton iterations per patch (at most; it stops when the step is below 0.01 px).
    pub iterations: usize,
    /// Outer iterations of the variational refinement at each level but the finest.
    pub refine: usize,
    /// Outer iterations of the refinement at full resolution (the costliest level).
    pub refine_finest: usize,
    /// Smoothness weight α of the refinement.
    pub alpha: f32,
    /// Brightness-constancy weight δ of the refinement.
    pub delta: f32,
}

impl Default for FlowSettings {
    fn default() -> Self {
        FlowSettings {
            patch: 8,
            stride: 4,
            iterations: 16,
            refine: 5,
            refine_finest: 2,
            alpha: 20.0,
            delta: 5.0,
        }
    }
}

/// An image's pyramid for the search: smoothed levels, each half the last, with gradients.
pub struct Pyramid {
    levels: Vec<Level>,
}

/// One level: the image and its gradients.
struct Level {
    img: Plane,
    gx: Plane,
    gy: Plane,
}

impl Pyramid {
    /// Levels down to about 16 px (or twice the patch) on the short side.
    pub fn new(p: &Plane, s: &FlowSettings) -> Pyramid {
        let mut imgs = vec![p.blur()];
        while imgs
            .last()
            .is_some_and(|p| p.w.min(p.h) / 2 >= (2 * s.patch).max(16))
        {
            let next = imgs.last().expect("one").halve();
            imgs.push(next);
        }
        let levels = imgs
            .into_par_iter()
            .map(|img| {
                let (gx, gy) = img.gradients();
                Level { img, gx, gy }
            })
            .collect();
        Pyramid { levels }
    }
}

/// The flow from `a` to `b` (a pixel x of A is at x + flow(x) in B).
pub fn dis_flow(a: &Plane, b: &Plane, s: &FlowSettings) -> Flow {
    dis_flow_pyramids(&Pyramid::new(a, s), &Pyramid::new(b, s), s)
}

/// The flows both ways, the pyramids built once.
pub fn dis_flow_both(a: &Plane, b: &Plane, s: &FlowSettings) -> (Flow, Flow) {
    let (pa, pb) = rayon::join(|| Pyramid::new(a, s), || Pyramid::new(b, s));
    (
        dis_flow_pyramids(&pa, &pb, s),
        dis_flow_pyramids(&pb, &pa, s),
    )
}

/// The flow from the image of `pa` to that of `pb` (of one size, one level count).
fn dis_flow_pyramids(pa: &Pyramid, pb: &Pyramid, s: &FlowSettings) -> Flow {
    let (pa, pb) = (&pa.levels, &pb.levels);
    let mut flow = Flow::zero(pa.last().unwrap().img.w, pa.last().unwrap().img.h);
    for level in (0..pa.len()).rev() {
        let (i0, i1) = (&pa[level], &pb[level]);
        if flow.w != i0.img.w || flow.h != i0.img.h {
            flow = flow.upsample(i0.img.w, i0.img.h);
        }
        // At full resolution the patches are spaced 1.5 times wider (the refinement that
        // follows fills in; measured: no loss of accuracy, a third less time).
        let stride = if level == 0 {
            s.stride * 3 / 2
        } else {
            s.stride
        };
        flow = search(i0, i1, &flow, s, stride);
        let outer = match level {
            0 => s.refine_finest,
            1 => s.refine.min(3),
            _ => s.refine,
        };
        // The finest level costs most (its arrays leave the cache): fewer sweeps there.
        let (inner, sweeps) = match level {
            0 => (1, 2),
            1 => (2, 3),
            _ => (2, 6),
        };
        refine(i0, i1, &mut flow, s, (outer, inner, sweeps));
    }
    flow
}

/// One patch's result: its left edge and flow (its row is its place in the list).
struct Patch {
    x: usize,
    u: f32,
    v: f32,
}

/// Patch corners along an axis of `n` pixels: every `stride`, the last flush with the end.
fn corners(n: usize, patch: usize, stride: usize) -> Vec<usize> {
    if n <= patch {
        return vec![0];
    }
    let mut v: Vec<usize> = (0..=n - patch).step_by(stride.max(1)).collect();
    if *v.last().expect("one") != n - patch {
        v.push(n - patch);
    }
    v
}

/// Inverse search of every patch, then densification.
fn search(l0: &Level, l1: &Level, init: &Flow, s: &FlowSettings, stride: usize) -> Flow {
    let (i0, i1) = (&l0.img, &l1.img);
    let p = s.patch.min(i0.w).min(i0.h);
    let (gx, gy) = (&l0.gx, &l0.gy);
    let xs = corners(i0.w, p, stride);
    let ys = corners(i0.h, p, stride);
    let n = (p * p) as f32;
    let patches: Vec<Patch> = ys
        .par_iter()
        .flat_map_iter(|&y| {
            let xs = &xs;
            xs.iter().map(move |&x| {
                // Template, its mean and its centred gradients.
                let mut t = Vec::with_capacity(p * p);
                let mut g = Vec::with_capacity(p * p);
                let (mut mt, mut mgx, mut mgy) = (0.0f32, 0.0f32, 0.0f32);
                for yy in y..y + p {
                    for xx in x..x + p {
                        let i = yy * i0.w + xx;
                        t.push(i0.data[i]);
                        g.push((gx.data[i], gy.data[i]));
                        mt += i0.data[i];
                        mgx += gx.data[i];
                        mgy += gy.data[i];
                    }
                }
                let (mt, mgx, mgy) = (mt / n, mgx / n, mgy / n);
                let (mut h11, mut h12, mut h22) = (0.0f32, 0.0f32, 0.0f32);
                for gg in g.iter_mut() {
                    *gg = (gg.0 - mgx, gg.1 - mgy);
                    h11 += gg.0 * gg.0;
                    h12 += gg.0 * gg.1;
                    h22 += gg.1 * gg.1;
                }
                let det = h11 * h22 - h12 * h12;
                let c = (x + p / 2, y + p / 2);
                let (u0, v0) = init.at(c.0, c.1);
                let (mut u, mut v) = (u0, v0);
                if det > 1e-6 * (h11 + h22).powi(2).max(1e-12) && det > 1e-3 {
                    let mut warped = vec![0.0f32; p * p];
                    // The best flow seen by its (mean-normalised) SSD: a patch never ends worse
                    // than it started (flat patches wander otherwise).
                    let mut best = (f32::INFINITY, u, v);
                    for _ in 0..=s.iterations {
                        for (r, row) in warped.chunks_exact_mut(p).enumerate() {
                            i1.sample_row(x as f32 + u, (y + r) as f32 + v, row);
                        }
                        let m1 = warped.iter().sum::<f32>() / n;
                        let (mut b1, mut b2, mut ssd) = (0.0f32, 0.0f32, 0.0f32);
                        for k in 0..p * p {
                            let e = (warped[k] - m1) - (t[k] - mt);
                            b1 += g[k].0 * e;
                            b2 += g[k].1 * e;
                            ssd += e * e;
                        }
                        if ssd < best.0 {
                            best = (ssd, u, v);
                        }
                        let du = (h22 * b1 - h12 * b2) / det;
                        let dv = (h11 * b2 - h12 * b1) / det;
                        if du * du + dv * dv < 1e-4 {
                            break;
                        }
                        u -= du;
                        v -= dv;
                    }
                    (u, v) = (best.1, best.2);
                    let moved = ((u - u0).powi(2) + (v - v0).powi(2)).sqrt();
                    if moved.is_nan() || moved > p as f32 {
                        (u, v) = (u0, v0);
                    }
                }
                Patch { x, u, v }
            })
        })
        .collect();
    // Densification: each pixel's flow is the mean of the flows of the patches covering it,
    // weighted by 1 / max(1, |photometric error|). Rows in parallel, patches in their order.
    let cols = xs.len();
    let mut out = Flow::zero(i0.w, i0.h);
    let rows: Vec<(Vec<f32>, Vec<f32>)> = (0..i0.h)
        .into_par_iter()
        .map(|yy| {
            let mut su = vec![0.0f32; i0.w];
            let mut sv = vec![0.0f32; i0.w];
            let mut sw = vec![0.0f32; i0.w];
            let mut warped = vec![0.0f32; p];
            for (r, &py) in ys.iter().enumerate() {
                if yy < py || yy >= py + p {
                    continue;
                }
                for pt in &patches[r * cols..(r + 1) * cols] {
                    i1.sample_row(pt.x as f32 + pt.u, yy as f32 + pt.v, &mut warped);
                    for (k, xx) in (pt.x..pt.x + p).enumerate() {
                        let e = warped[k] - i0.data[yy * i0.w + xx];
                        let w = 1.0 / e.abs().max(1.0);
                        su[xx] += w * pt.u;
                        sv[xx] += w * pt.v;
                        sw[xx] += w;
                    }
                }
            }
            for x in 0..i0.w {
                if sw[x] > 0.0 {
                    su[x] /= sw[x];
                    sv[x] /= sw[x];
                }
            }
            (su, sv)
        })
        .collect();
    for (y, (ru, rv)) in rows.into_iter().enumerate() {
        out.u[y * i0.w..(y + 1) * i0.w].copy_from_slice(&ru);
        out.v[y * i0.w..(y + 1) * i0.w].copy_from_slice(&rv);
    }
    out
}

/// Variational refinement of `flow` in place: minimises
/// δ·Ψ((I1(x + w) - I0(x))²) + α·Ψ(|∇w|²), Ψ(s²) = sqrt(s² + ε²), linearised about the
/// current flow, by lagged-weight SOR (red-black, so the same bytes on any thread count).
fn refine(
    l0: &Level,
    l1: &Level,
    flow: &mut Flow,
    s: &FlowSettings,
    (outer, inner, sweeps): (usize, usize, usize),
) {
    let (i0, i1) = (&l0.img, &l1.img);
    let (w, h) = (i0.w, i0.h);
    if w < 3 || h < 3 || outer == 0 {
        return;
    }
    let (g1x, g1y) = (&l1.gx, &l1.gy);
    let (g0x, g0y) = (&l0.gx, &l0.gy);
    let n = w * h;
    let (mut ix, mut iy, mut iz) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    // Per pixel: the data term's normal equations (a11, a12, a22, b1, b2) and the smoothness
    // weights of the edges to the right and below.
    let mut terms = vec![[0.0f32; 5]; n];
    let mut smooth = vec![0.0f32; n];
    let (mut right, mut down) = (vec![0.0f32; n], vec![0.0f32; n]);
    let (alpha, delta) = (s.alpha, s.delta);
    for _ in 0..outer {
        // Linearisation about the current flow (u0, v0).
        let (u0, v0) = (flow.u.clone(), flow.v.clone());
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let (px, py) = (x as f32 + u0[i], y as f32 + v0[i]);
                let [sx, sy, sz] = Plane::sample3([g1x, g1y, i1], px, py);
                ix[i] = 0.5 * (sx + g0x.data[i]);
                iy[i] = 0.5 * (sy + g0y.data[i]);
                iz[i] = sz - i0.data[i];
            }
        }
        for _inner in 0..inner {
            // Lagged weights from the current estimate.
            for y in 0..h {
                for x in 0..w {
                    let i = y * w + x;
                    let (du, dv) = (flow.u[i] - u0[i], flow.v[i] - v0[i]);
                    let r = iz[i] + ix[i] * du + iy[i] * dv;
                    let d = delta / (r * r + 1.0).sqrt();
                    let (gx, gy) = (ix[i], iy[i]);
                    // Residual at the linearisation point: iz - gx u0 - gy v0.
                    let c = iz[i] - gx * u0[i] - gy * v0[i];
                    terms[i] = [
                        d * gx * gx,
                        d * gx * gy,
                        d * gy * gy,
                        -d * gx * c,
                        -d * gy * c,
                    ];
                    let xr = if x + 1 < w { i + 1 } else { i };
                    let yd = if y + 1 < h { i + w } else { i };
                    let (ux, uy) = (flow.u[xr] - flow.u[i], flow.u[yd] - flow.u[i]);
                    let (vx, vy) = (flow.v[xr] - flow.v[i], flow.v[yd] - flow.v[i]);
                    smooth[i] = alpha
                        / (ux * ux + uy * uy + vx * vx + vy * vy + 1e-6)
                            .sqrt()
                            .max(0.05);
                }
            }
            for i in 0..n {
                let (x, y) = (i % w, i / w);
                right[i] = if x + 1 < w {
                    0.5 * (smooth[i] + smooth[i + 1])
                } else {
                    0.0
                };
                down[i] = if y + 1 < h {
                    0.5 * (smooth[i] + smooth[i + w])
                } else {
                    0.0
                };
            }
            for _sweep in 0..sweeps {
                // Red on row y, then black on row y - 1, whose neighbours are all red and
                // already updated: the same updates as a red pass then a black pass, in one
                // pass over memory.
                for y in 0..=h {
                    if y < h {
                        sor_row(flow, &terms, (&right, &down), (w, h), (y, 0));
                    }
                    if y > 0 {
                        sor_row(flow, &terms, (&right, &down), (w, h), (y - 1, 1));
                    }
                }
            }
        }
    }
}

/// Red-black SOR on row `y`'s pixels with (x + y) % 2 == `colour`.
fn sor_row(
    flow: &mut Flow,
    terms: &[[f32; 5]],
    (right, down): (&[f32], &[f32]),
    (w, h): (usize, usize),
    (y, colour): (usize, usize),
) {
    const OMEGA: f32 = 1.6;
    let (fu, fv) = (&mut flow.u, &mut flow.v);
    {
        let start = (y + colour) % 2;
        for x in (start..w).step_by(2) {
            let i = y * w + x;
            // Edge weights are 0 past the border, so every neighbour index is in range or
            // weighs nothing.
            let el = if x > 0 { right[i - 1] } else { 0.0 };
            let eu = if y > 0 { down[i - w] } else { 0.0 };
            let (er, ed) = (right[i], down[i]);
            let il = i.saturating_sub(1);
            let ir = (i + 1).min(w * h - 1);
            let iu = i.saturating_sub(w);
            let id = (i + w).min(w * h - 1);
            let sw = el + er + eu + ed;
            let su = el * fu[il] + er * fu[ir] + eu * fu[iu] + ed * fu[id];
            let sv = el * fv[il] + er * fv[ir] + eu * fv[iu] + ed * fv[id];
            let [a11, a12, a22, b1, b2] = terms[i];
            let nu = (su + b1 - a12 * fv[i]) / (sw + a11);
            fu[i] += OMEGA * (nu - fu[i]);
            let nv = (sv + b2 - a12 * fu[i]) / (sw + a22);
            fv[i] += OMEGA * (nv - fv[i]);
        }
    }
}
