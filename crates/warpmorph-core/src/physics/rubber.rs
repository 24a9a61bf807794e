//! Rubber-sheet deformation: the mesh pose that minimises an energy of the displacement with
//! handle vertices held where they are put.
//!
//! E = E_stretch + w_bend·E_bend + w_spring·E_spring + E_gravity, where E_stretch is
//! as-rigid-as-possible (Sorkine & Alexa 2007; spokes: per vertex, its one-ring's edges with
//! cotangent weights against one fitted rotation), E_bend = ‖L(p' − p)‖²_M⁻¹ (the discrete
//! Laplacian of the displacement), E_spring = ‖p' − p‖²_M (a pull back to rest) and E_gravity =
//! −Σ mᵢ g·p'ᵢ / stiffness (M: lumped vertex areas). Local/global iterations: rotations fitted
//! per vertex (the local step, in closed form in 2D), then one sparse linear system whose
//! matrix, the same every iteration, is factored once (faer's sparse Cholesky, sequential),
//! Anderson-accelerated with an energy safeguard (see [`Rubber::solve`]).
//! Handles are eliminated from the system (their rows and columns moved to the right-hand side),
//! which keeps it positive definite. The first rotations are the rigid fit of the handles, so a
//! rigid motion of the handles gives that rigid motion at once.

use super::body::BodyMesh;
use super::cholesky::Cholesky;
use super::laplace::{lumped_mass, Spokes};
use crate::geom::{Point, Vec2};

/// Settings of a rubber-sheet solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RubberSettings {
    /// w_bend: weight of the bending term (0: none).
    pub bend: f64,
    /// w_spring: weight of the pull back to rest (0: none).
    pub spring: f64,
    /// Gravity (units per area), against `stiffness`.
    pub gravity: Vec2,
    /// What gravity works against (> 0).
    pub stiffness: f64,
    /// Most local/global iterations.
    pub iterations: usize,
    /// Stop when the energy changes by less than this fraction.
    pub tolerance: f64,
}

impl Default for RubberSettings {
    fn default() -> Self {
        RubberSettings {
            bend: 0.0,
            spring: 0.0,
            gravity: Vec2::new(0.0, 0.0),
            stiffness: 1.0,
            iterations: 50,
            tolerance: 1e-6,
        }
    }
}

/// Why a rubber sheet cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RubberError {
    /// No handle.
    #[error("no handle given: at least one handle holds the sheet")]
    NoHandles,
    /// A mesh or handles that do not fit together.
    #[error("{0}")]
    Mesh(String),
    /// A part of the body holds no handle (the pose of that part is not determined).
    #[error("a part of the body (around ({x}, {y})) holds no handle: give it one, or a spring weight above 0")]
    FreePart {
        /// A vertex of that part.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A weight that is negative or not finite.
    #[error("{what} must be a finite number of 0 or more, got {value}")]
    Weight {
        /// Which.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter outside its range.
    #[error("{what} must lie in {range}, got {value}")]
    Range {
        /// Which.
        what: &'static str,
        /// Its range.
        range: &'static str,
        /// Its value.
        value: f64,
    },
    /// The system cannot be factored.
    #[error("the rubber system cannot be factored (a degenerate mesh)")]
    Singular,
}

/// A solved pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Vertex positions.
    pub points: Vec<Point>,
    /// Iterations run.
    pub iterations: usize,
    /// The energy at the end.
    pub energy: f64,
}

/// A rubber sheet: the mesh, its handles and the factored system.
pub struct Rubber {
    rest: Vec<Point>,
    /// Per vertex: its neighbours and the cotangent weights of the edges.
    spokes: Spokes,
    /// Per spoke (indexed as `spokes`): the rest edge p_i - p_j.
    e: Vec<Vec2>,
    /// Per vertex: Σ_j w_ij |e_ij|² / 2.
    rest_term: Vec<f64>,
    /// Per free row: the handles it is coupled to, (handle vertex, A entry), flat by
    /// `couple_start`.
    couple_start: Vec<u32>,
    couple: Vec<(u32, f64)>,
    mass: Vec<f64>,
    handles: Vec<u32>,
    free: Vec<u32>,
    /// A·p at rest (the bending and spring terms' right-hand side).
    a_rest: Vec<Vec2>,
    llt: Cholesky,
    settings: RubberSettings,
}

impl std::fmt::Debug for Rubber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Rubber")
            .field("vertices", &self.rest.len())
            .field("handles", &self.handles.len())
            .finish()
    }
}

/// The global matrix over every vertex, A = L + w_spring·M + w_bend·L M⁻¹ L, as rows in the
/// form of [`Spokes`] (`nbr`: columns, increasing, the diagonal included; `w`: values).
fn system(spokes: &Spokes, mass: &[f64], settings: RubberSettings) -> Spokes {
    let n = spokes.len();
    let mut a = Spokes {
        start: vec![0],
        nbr: Vec::with_capacity(spokes.nbr.len() + n),
        w: Vec::with_capacity(spokes.nbr.len() + n),
    };
    let mut l_row = Vec::new();
    if settings.bend == 0.0 {
        for (i, mass_i) in mass.iter().enumerate() {
            spokes.laplacian_row(i, &mut l_row);
            for &(j, v) in &l_row {
                let spring = if j as usize == i {
                    settings.spring * mass_i
                } else {
                    0.0
                };
                a.nbr.push(j);
                a.w.push(v + spring);
            }
            a.start.push(a.nbr.len() as u32);
        }
        return a;
    }
    // (L M⁻¹ L)_ij = Σ_k L_ik L_kj / m_k over k in i's closed one-ring: a row is gathered in a
    // dense accumulator over the columns it touches (its two-ring).
    let mut acc = vec![0.0f64; n];
    let mut listed = vec![false; n];
    let mut touched: Vec<u32> = Vec::new();
    let mut k_row = Vec::new();
    let add = |j: u32, v: f64, acc: &mut [f64], listed: &mut [bool], touched: &mut Vec<u32>| {
        if !listed[j as usize] {
            listed[j as usize] = true;
            touched.push(j);
        }
        acc[j as usize] += v;
    };
    for i in 0..n {
        spokes.laplacian_row(i, &mut l_row);
        touched.clear();
        for &(k, lik) in &l_row {
            spokes.laplacian_row(k as usize, &mut k_row);
            let f = settings.bend * lik / mass[k as usize].max(1e-12);
            for &(j, lkj) in &k_row {
                add(j, f * lkj, &mut acc, &mut listed, &mut touched);
            }
        }
        for &(j, v) in &l_row {
            add(j, v, &mut acc, &mut listed, &mut touched);
        }
        acc[i] += settings.spring * mass[i];
        touched.sort_unstable();
        for &j in &touched {
            a.nbr.push(j);
            a.w.push(acc[j as usize]);
            acc[j as usize] = 0.0;
            listed[j as usize] = false;
        }
        a.start.push(a.nbr.len() as u32);
    }
    a
}

/// w_spring·M·p + w_bend·L M⁻¹ L·p at the rest positions `p`: what the spring and bending
/// terms add to the global step's right-hand side.
fn pull_to_rest(spokes: &Spokes, mass: &[f64], p: &[Point], s: RubberSettings) -> Vec<Vec2> {
    let n = p.len();
    let mut out: Vec<Vec2> = (0..n)
        .map(|i| Vec2::new(p[i].x, p[i].y) * (s.spring * mass[i]))
        .collect();
    if s.bend > 0.0 {
        // M⁻¹ L p, then L of it.
        let lp: Vec<Vec2> = (0..n)
            .map(|k| {
                let mut v = Vec2::new(0.0, 0.0);
                for (j, w) in spokes.of(k) {
                    v = v + (p[k] - p[j as usize]) * w;
                }
                v * (1.0 / mass[k].max(1e-12))
            })
            .collect();
        for (i, o) in out.iter_mut().enumerate() {
            let mut v = Vec2::new(0.0, 0.0);
            for (j, w) in spokes.of(i) {
                v = v + (lp[i] - lp[j as usize]) * w;
            }
            *o = *o + v * s.bend;
        }
    }
    out
}

/// The rigid motion taking `from` onto `to` in the least-squares sense: its rotation angle and
/// the two centroids (0 when fewer than two points fix it).
pub(crate) fn rigid_fit(from: &[Point], to: &[Point]) -> (f64, Point, Point) {
    let n = from.len().max(1) as f64;
    let c = |v: &[Point]| {
        let (x, y) = v.iter().fold((0.0, 0.0), |(x, y), p| (x + p.x, y + p.y));
        Point::new(x / n, y / n)
    };
    let (ca, cb) = (c(from), c(to));
    let (mut s, mut k) = (0.0, 0.0);
    for (p, q) in from.iter().zip(to) {
        let (e, f) = (*p - ca, *q - cb);
        k += e.dot(f);
        s += e.cross(f);
    }
    let theta = if from.len() < 2 || (s == 0.0 && k == 0.0) {
        0.0
    } else {
        s.atan2(k)
    };
    (theta, ca, cb)
}

fn rotate(v: Vec2, (s, c): (f64, f64)) -> Vec2 {
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Refuses weights out of range, a malformed mesh, handles beyond it, and no handle without
/// springs.
fn check(mesh: &BodyMesh, handles: &[u32], settings: RubberSettings) -> Result<(), RubberError> {
    for (what, value) in [
        ("the bending weight", settings.bend),
        ("the spring weight", settings.spring),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(RubberError::Weight { what, value });
        }
    }
    if !(settings.stiffness.is_finite() && settings.stiffness > 0.0) {
        return Err(RubberError::Weight {
            what: "the stiffness",
            value: settings.stiffness,
        });
    }
    mesh.check().map_err(|e| RubberError::Mesh(e.to_string()))?;
    if let Some(h) = handles.iter().find(|&&h| h as usize >= mesh.points.len()) {
        return Err(RubberError::Mesh(format!(
            "handle {h} among {} vertices",
            mesh.points.len()
        )));
    }
    if handles.is_empty() && settings.spring == 0.0 {
        return Err(RubberError::NoHandles);
    }
    Ok(())
}

/// Refuses a connected part of the mesh that no handle holds (its pose is not determined).
fn every_part_held(spokes: &Spokes, handles: &[u32], rest: &[Point]) -> Result<(), RubberError> {
    let mut seen = vec![false; rest.len()];
    for &h in handles {
        seen[h as usize] = true;
    }
    let mut stack: Vec<u32> = handles.to_vec();
    while let Some(v) = stack.pop() {
        for &u in &spokes.nbr[spokes.range(v as usize)] {
            if !seen[u as usize] {
                seen[u as usize] = true;
                stack.push(u);
            }
        }
    }
    match seen.iter().position(|s| !s) {
        Some(v) => Err(RubberError::FreePart {
            x: rest[v].x,
            y: rest[v].y,
        }),
        None => Ok(()),
    }
}

/// The free vertices (not handles, in vertex order) of `a`'s `n` vertices, each free row's
/// coupling to the handles (by start), and the Cholesky factor of the free vertices' block.
#[allow(clippy::type_complexity)]
fn free_block(
    a: &Spokes,
    handles: &[u32],
    n: usize,
) -> Result<(Vec<u32>, Vec<u32>, Vec<(u32, f64)>, Cholesky), RubberError> {
    let mut row = vec![0u32; n];
    for &h in handles {
        row[h as usize] = u32::MAX;
    }
    let mut free = Vec::with_capacity(n);
    for (v, r) in row.iter_mut().enumerate() {
        if *r != u32::MAX {
            *r = free.len() as u32;
            free.push(v as u32);
        }
    }
    let m = free.len();
    // The free vertices' block of A: its lower triangle by columns (rows in vertex order,
    // so sorted: the free numbering keeps the vertex order), and each free row's coupling
    // to the handles.
    let (mut col_ptr, mut row_idx, mut values) = (vec![0usize], Vec::new(), Vec::new());
    let (mut couple_start, mut couple) = (vec![0u32], Vec::new());
    for &v in &free {
        let i = row[v as usize];
        for k in a.range(v as usize) {
            let (u, val) = (a.nbr[k], a.w[k]);
            let j = row[u as usize];
            if j == u32::MAX {
                couple.push((u, val));
                continue;
            }
            if j >= i {
                row_idx.push(j as usize);
                values.push(val);
            }
        }
        col_ptr.push(row_idx.len());
        couple_start.push(couple.len() as u32);
    }
    let llt = if m == 0 {
        Cholesky::from_lower(1, &[0, 1], &[0], &[1.0])
    } else {
        Cholesky::from_lower(m, &col_ptr, &row_idx, &values)
    }
    .ok_or(RubberError::Singular)?;
    Ok((free, couple_start, couple, llt))
}

impl Rubber {
    /// The sheet of `mesh` held by the vertices `handles` (at least one), its system factored.
    pub fn new(
        mesh: &BodyMesh,
        handles: &[u32],
        settings: RubberSettings,
    ) -> Result<Rubber, RubberError> {
        check(mesh, handles, settings)?;
        let n = mesh.points.len();
        let rest = mesh.points.clone();
        let spokes = Spokes::cotangent(&rest, &mesh.triangles);
        let mass = lumped_mass(&rest, &mesh.triangles);
        let mut handles: Vec<u32> = handles.to_vec();
        handles.dedup();
        // Every connected part needs a handle (or springs).
        if settings.spring == 0.0 {
            every_part_held(&spokes, &handles, &rest)?;
        }
        let a = system(&spokes, &mass, settings);
        // The spring and bending terms pull towards rest: their part of A·p_rest,
        // w_spring·M·p + w_bend·L M⁻¹ L·p.
        let a_rest = pull_to_rest(&spokes, &mass, &rest, settings);
        let (free, couple_start, couple, llt) = free_block(&a, &handles, n)?;
        let mut e = Vec::with_capacity(spokes.nbr.len());
        let mut rest_term = Vec::with_capacity(n);
        for i in 0..n {
            let mut t = 0.0;
            for (j, wij) in spokes.of(i) {
                let eij = rest[i] - rest[j as usize];
                e.push(eij);
                t += wij * eij.dot(eij) / 2.0;
            }
            rest_term.push(t);
        }
        Ok(Rubber {
            rest,
            spokes,
            e,
            rest_term,
            couple_start,
            couple,
            mass,
            handles,
            free,
            a_rest,
            llt,
            settings,
        })
    }

    /// The handles' vertices.
    pub fn handles(&self) -> &[u32] {
        &self.handles
    }

    /// The pose with the handles at `at` (one position per handle, in order): a pure function
    /// of `at`.
    pub fn solve(&self, at: &[Point]) -> Pose {
        let n = self.rest.len();
        let mut p: Vec<Point> = self.rest.clone();
        for (&h, &q) in self.handles.iter().zip(at) {
            p[h as usize] = q;
        }
        let rest_h: Vec<Point> = self
            .handles
            .iter()
            .map(|&h| self.rest[h as usize])
            .collect();
        let (theta, _, _) = rigid_fit(&rest_h, at);
        let mut rot = vec![theta.sin_cos(); n];
        // Local/global iterations, Anderson-accelerated (Peng et al. 2018, "Anderson
        // acceleration for geometry optimization and physics simulation"): the global step is a
        // fixed-point map G of the free vertices; a step mixes the last few G values so that
        // their residuals G(x) − x cancel, and is kept only when it lowers the energy (else the
        // plain step, which never raises it, and the history starts again).
        let tolerance = self.settings.tolerance;
        let done = |old: f64, new: f64| {
            (old - new).abs() <= tolerance * new.abs().max(1e-300) || new <= 1e-24
        };
        self.global(&rot, &mut p);
        let mut energy = self.local(&p, &mut rot) + self.extra_energy(&p);
        let mut iterations = 1;
        let mut history = Anderson::new(ANDERSON_DEPTH);
        let (mut g, mut trial, mut trial_rot) = (p.clone(), p.clone(), rot.clone());
        while iterations < self.settings.iterations && energy > 1e-24 {
            g.copy_from_slice(&p);
            self.global(&rot, &mut g);
            let (mut accepted, mut rejected) = (None, false);
            if let Some(mixed) = history.step(&self.free_coords(&p), &self.free_coords(&g)) {
                trial.copy_from_slice(&g);
                self.set_free(&mut trial, &mixed);
                trial_rot.copy_from_slice(&rot);
                let e = self.local(&trial, &mut trial_rot) + self.extra_energy(&trial);
                if e < energy {
                    std::mem::swap(&mut p, &mut trial);
                    std::mem::swap(&mut rot, &mut trial_rot);
                    accepted = Some(e);
                } else {
                    rejected = true;
                }
            }
            let e = accepted.unwrap_or_else(|| {
                if rejected {
                    history.reset();
                }
                p.copy_from_slice(&g);
                self.local(&p, &mut rot) + self.extra_energy(&p)
            });
            iterations += 1;
            let stop = done(energy, e);
            energy = e;
            if stop {
                break;
            }
        }
        Pose {
            points: p,
            iterations,
            energy,
        }
    }

    /// The free vertices' coordinates, x and y in turn.
    fn free_coords(&self, p: &[Point]) -> Vec<f64> {
        self.free
            .iter()
            .flat_map(|&v| [p[v as usize].x, p[v as usize].y])
            .collect()
    }

    /// Sets the free vertices from coordinates as [`Rubber::free_coords`] gives them.
    fn set_free(&self, p: &mut [Point], coords: &[f64]) {
        for (&v, c) in self.free.iter().zip(coords.chunks_exact(2)) {
            p[v as usize] = Point::new(c[0], c[1]);
        }
    }

    /// The global step: the free vertices from the rotations (handles where they are).
    fn global(&self, rot: &[(f64, f64)], p: &mut [Point]) {
        let m = self.free.len();
        if m == 0 {
            return;
        }
        let g = self.settings.gravity * (0.5 / self.settings.stiffness);
        let mut rhs = faer::Mat::<f64>::zeros(m, 2);
        for (i, &v) in self.free.iter().enumerate() {
            let vi = v as usize;
            let mut b = self.a_rest[vi] + g * self.mass[vi];
            let ri = rot[vi];
            for k in self.spokes.range(vi) {
                let rj = rot[self.spokes.nbr[k] as usize];
                // (R_i + R_j)·e / 2 with R = [c -s; s c].
                let (c, sn) = ((ri.1 + rj.1) * 0.5, (ri.0 + rj.0) * 0.5);
                let e = self.e[k];
                b = b + Vec2::new(c * e.x - sn * e.y, sn * e.x + c * e.y) * self.spokes.w[k];
            }
            for &(u, val) in
                &self.couple[self.couple_start[i] as usize..self.couple_start[i + 1] as usize]
            {
                let q = p[u as usize];
                b = b - Vec2::new(q.x, q.y) * val;
            }
            rhs[(i, 0)] = b.x;
            rhs[(i, 1)] = b.y;
        }
        self.llt.solve_in_place(rhs.as_mut());
        for (i, &v) in self.free.iter().enumerate() {
            p[v as usize] = Point::new(rhs[(i, 0)], rhs[(i, 1)]);
        }
    }

    /// The local step: each vertex's rotation fitted to its spokes; returns the stretching
    /// energy with the fitted rotations, Σ_i Σ_j w_ij |f_ij - R_i e_ij|² / 2 = Σ_i (Σ_j w_ij
    /// (|f|² + |e|²) / 2 - |(Σ w e·f, Σ w e×f)|).
    fn local(&self, p: &[Point], rot: &mut [(f64, f64)]) -> f64 {
        let mut energy = 0.0;
        for (i, r) in rot.iter_mut().enumerate() {
            let (mut k, mut s, mut ff) = (0.0, 0.0, 0.0);
            let pi = p[i];
            for q in self.spokes.range(i) {
                let (e, w) = (self.e[q], self.spokes.w[q]);
                let f = pi - p[self.spokes.nbr[q] as usize];
                k += w * e.dot(f);
                s += w * e.cross(f);
                ff += w * f.dot(f);
            }
            // The best rotation: (cos, sin) ∝ (k, s), without a trigonometric call.
            let len = (k * k + s * s).sqrt();
            if len > 0.0 {
                *r = (s / len, k / len);
            }
            energy += ff / 2.0 + self.rest_term[i] - (k * r.1 + s * r.0);
        }
        energy
    }

    /// The spring, gravity and bending energies of a pose.
    fn extra_energy(&self, p: &[Point]) -> f64 {
        let s = self.settings;
        let mut e = 0.0;
        if s.spring > 0.0 || s.gravity.x != 0.0 || s.gravity.y != 0.0 {
            for ((q, r), m) in p.iter().zip(&self.rest).zip(&self.mass) {
                let d = *q - *r;
                e += s.spring * m * d.dot(d) - m * s.gravity.dot(d) / s.stiffness;
            }
        }
        if s.bend > 0.0 {
            for i in 0..p.len() {
                let mut l = Vec2::new(0.0, 0.0);
                let di = p[i] - self.rest[i];
                for (j, w) in self.spokes.of(i) {
                    let dj = p[j as usize] - self.rest[j as usize];
                    l = l + (di - dj) * w;
                }
                e += s.bend * l.dot(l) / self.mass[i].max(1e-12);
            }
        }
        e
    }

    /// The energy of a pose with rotations (each vertex's angle as (sin, cos)).
    pub fn energy(&self, p: &[Point], rot: &[(f64, f64)]) -> f64 {
        let mut e = 0.0;
        for (i, r) in rot.iter().enumerate() {
            for q in self.spokes.range(i) {
                let d = (p[i] - p[self.spokes.nbr[q] as usize]) - rotate(self.e[q], *r);
                e += self.spokes.w[q] * d.dot(d) / 2.0;
            }
        }
        e + self.extra_energy(p)
    }
}

/// How many past steps Anderson acceleration mixes.
const ANDERSON_DEPTH: usize = 5;

/// Anderson acceleration (type II) of a fixed-point iteration x ← G(x): from the last few
/// steps' differences of G values (ΔG) and of residuals f = G(x) − x (ΔF), the step
/// x ← G(x) − ΔG γ with γ = argmin |f − ΔF γ|.
struct Anderson {
    depth: usize,
    dg: std::collections::VecDeque<Vec<f64>>,
    df: std::collections::VecDeque<Vec<f64>>,
    /// ΔFᵀΔF, kept as the history changes (a new difference costs one row of dot products).
    gram: std::collections::VecDeque<std::collections::VecDeque<f64>>,
    last: Option<(Vec<f64>, Vec<f64>)>,
}

/// a·b, summed in four lanes (a fixed order: the same bits on any machine and thread count).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(p, q)| p * q)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            lanes[k] += x[k] * y[k];
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

impl Anderson {
    fn new(depth: usize) -> Anderson {
        Anderson {
            depth,
            dg: Default::default(),
            df: Default::default(),
            gram: Default::default(),
            last: None,
        }
    }

    /// Forgets the history.
    fn reset(&mut self) {
        self.dg.clear();
        self.df.clear();
        self.gram.clear();
        self.last = None;
    }

    /// The accelerated next iterate from x and G(x), or `None` without history (or when the
    /// small least-squares system is singular): then take G(x).
    fn step(&mut self, x: &[f64], g: &[f64]) -> Option<Vec<f64>> {
        let f: Vec<f64> = g.iter().zip(x).map(|(a, b)| a - b).collect();
        if let Some((g0, f0)) = self.last.take() {
            if self.df.len() == self.depth {
                self.dg.pop_front();
                self.df.pop_front();
                self.gram.pop_front();
                for row in &mut self.gram {
                    row.pop_front();
                }
            }
            let df: Vec<f64> = f.iter().zip(&f0).map(|(a, b)| a - b).collect();
            let mut row: std::collections::VecDeque<f64> =
                self.df.iter().map(|d| dot(d, &df)).collect();
            for (r, &v) in self.gram.iter_mut().zip(&row) {
                r.push_back(v);
            }
            row.push_back(dot(&df, &df));
            self.gram.push_back(row);
            self.dg
                .push_back(g.iter().zip(&g0).map(|(a, b)| a - b).collect());
            self.df.push_back(df);
        }
        self.last = Some((g.to_vec(), f.clone()));
        let m = self.df.len();
        if m == 0 {
            return None;
        }
        // Normal equations (ΔFᵀΔF + εI) γ = ΔFᵀ f (symmetric positive definite with the
        // regularisation), solved by Cholesky (m ≤ depth).
        let trace: f64 = (0..m).map(|i| self.gram[i][i]).sum();
        if !(trace > 0.0 && trace.is_finite()) {
            return None;
        }
        let eps = 1e-10 * trace / m as f64;
        let a = faer::Mat::<f64>::from_fn(m, m, |i, j| {
            self.gram[i][j] + if i == j { eps } else { 0.0 }
        });
        let mut rhs = faer::Mat::<f64>::from_fn(m, 1, |i, _| dot(&self.df[i], &f));
        super::cholesky::dense_spd_solve(a, &mut rhs, 0.0)?;
        let gamma: Vec<f64> = (0..m).map(|i| rhs[(i, 0)]).collect();
        let mut out = g.to_vec();
        for (gj, dg) in gamma.iter().zip(&self.dg) {
            for (o, d) in out.iter_mut().zip(dg) {
                *o -= gj * d;
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests;
