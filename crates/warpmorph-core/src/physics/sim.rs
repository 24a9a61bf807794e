//! Mass-spring dynamics by XPBD (extended position-based dynamics, Macklin et al. 2016): masses
//! at a body's vertices, distance constraints along its edges (structural, `stiffness`) and
//! between the far vertices of every two triangles that share an edge (shear and bending in the
//! plane, `bend_stiffness`), gravity,
//! damping, pins, a ground line and walls with friction, contacts between bodies (vertex against
//! vertex and against boundary edge), and
//! plasticity (a constraint stretched beyond its yield keeps part of its stretch: dripping).
//!
//! A constraint's compliance is α = 1 / (K·m̄), with K the stiffness (1/s², a stiffness per unit
//! of mass, so bodies of any size and mesh behave alike) and m̄ the mean mass of its ends; XPBD
//! divides it by the substep's h², so the result does not change with the substep count or the
//! frame rate beyond the integration error. Steps are sequential and in a fixed order: the same
//! input gives the same states whatever the thread count.

use super::body::BodyMesh;
use super::contact::{self, Particles};
use crate::geom::{Point, Vec2};

/// The contact radius for a body meshed at `size`: a tenth of it. Vertices of different bodies
/// stay twice that apart, and a vertex stays that far from another body's boundary edges (so
/// bodies rest visibly on each other: with vertex-vertex contacts alone the radius had to be
/// 0.4 mesh sizes to stop vertices slipping between others, which left a gap of 0.8 sizes).
pub fn contact_radius(size: f64) -> f64 {
    0.1 * size
}

/// Settings of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimSettings {
    /// Gravity (units/s²; y down).
    pub gravity: Vec2,
    /// Mass per unit area.
    pub density: f64,
    /// Structural and shear stiffness K (1/s²).
    pub stiffness: f64,
    /// Bending stiffness (1/s²).
    pub bend_stiffness: f64,
    /// Velocity damping (1/s).
    pub damping: f64,
    /// Coulomb friction at the ground and walls (0..).
    pub friction: f64,
    /// Substeps per frame.
    pub substeps: usize,
    /// Frames per second (the time step is 1/fps).
    pub fps: f64,
    /// The ground line y, if any.
    pub ground: Option<f64>,
    /// Walls at x = left and x = right, if any.
    pub walls: Option<(f64, f64)>,
    /// Plastic yield: a stretch (strain) beyond it is kept (None: elastic).
    pub plastic: Option<f64>,
    /// Contact radius of vertices of different bodies.
    pub radius: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            gravity: Vec2::new(0.0, 980.0),
            density: 1.0,
            stiffness: 1e6,
            bend_stiffness: 1e4,
            damping: 0.5,
            friction: 0.5,
            substeps: 10,
            fps: 30.0,
            ground: None,
            walls: None,
            plastic: None,
            radius: 2.0,
        }
    }
}

/// Why a simulation cannot be set up or goes on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting out of range.
    #[error("{what} must be {want}, got {value}")]
    Setting {
        /// Which (its flag).
        what: &'static str,
        /// What it must be.
        want: &'static str,
        /// The value.
        value: f64,
    },
    /// A pin with no vertex near it.
    #[error("the pin at ({x}, {y}) has no vertex of the body within {within} (two mesh sizes)")]
    Pin {
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// The search radius.
        within: f64,
    },
    /// Particles, masses, bodies or constraints that do not fit together.
    #[error("a simulation of {0}")]
    Inputs(String),
    /// The simulation blew up.
    #[error("the simulation blows up at frame {frame} (a vertex {how}): lower --gravity or raise --stiffness' stability with more --substeps")]
    BlowUp {
        /// The frame.
        frame: usize,
        /// What happened.
        how: &'static str,
    },
}

/// A distance constraint between two particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// One end.
    pub i: u32,
    /// The other.
    pub j: u32,
    /// Rest length.
    pub rest: f64,
    /// Compliance α (1 / stiffness·mass).
    pub compliance: f64,
    /// Whether plasticity applies.
    pub plastic: bool,
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Sim {
    /// Positions.
    pub(crate) x: Vec<Point>,
    /// Velocities.
    pub(crate) v: Vec<Vec2>,
    /// Masses (0 for pinned particles, which never move).
    pub(crate) mass: Vec<f64>,
    inv_mass: Vec<f64>,
    /// The constraints, in the order they are solved.
    pub(crate) links: Vec<Link>,
    /// Body of each particle (contacts act between bodies).
    body: Vec<u32>,
    /// The bodies' boundary edges, interior on the left (for vertex-edge contacts).
    boundary: Vec<[u32; 2]>,
    settings: SimSettings,
    /// Frames stepped so far.
    pub(crate) frame: usize,
    /// Where a particle may go before the run counts as blown up.
    bounds: (Point, Point),
}

fn check(what: &'static str, value: f64, positive: bool) -> Result<(), SimError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(SimError::Setting {
            what,
            want: if positive {
                "a positive number"
            } else {
                "a number of 0 or more"
            },
            value,
        })
    }
}

impl SimSettings {
    /// Refuses settings out of range.
    pub fn check(&self) -> Result<(), SimError> {
        check("--density", self.density, true)?;
        check("--stiffness", self.stiffness, true)?;
        check("--bend-stiffness", self.bend_stiffness, true)?;
        check("--damping", self.damping, false)?;
        check("--friction", self.friction, false)?;
        check("--fps", self.fps, true)?;
        check(
            "--gravity",
            self.gravity.x.abs() + self.gravity.y.abs(),
            false,
        )?;
        if self.substeps == 0 {
            return Err(SimError::Setting {
                what: "--substeps",
                want: "a whole number of 1 or more",
                value: 0.0,
            });
        }
        if let Some(y) = self.plastic {
            check("--plastic", y, true)?;
        }
        if let Some(g) = self.ground {
            check("--ground", g.abs(), false)?;
        }
        if let Some((l, r)) = self.walls {
            check("--walls", l.abs() + r.abs(), false)?;
            if l >= r {
                return Err(SimError::Setting {
                    what: "--walls",
                    want: "XL,XR with XL < XR",
                    value: r,
                });
            }
        }
        Ok(())
    }
}

impl Sim {
    /// Particles at `x` with masses `mass` (0: pinned), bodies `body`, and constraints.
    pub fn new(
        x: Vec<Point>,
        mass: Vec<f64>,
        body: Vec<u32>,
        links: Vec<Link>,
        settings: SimSettings,
        bounds: (Point, Point),
    ) -> Result<Sim, SimError> {
        settings.check()?;
        let n = x.len();
        if mass.len() != n || body.len() != n {
            return Err(SimError::Inputs(format!(
                "{n} particles, {} masses and {} body numbers",
                mass.len(),
                body.len()
            )));
        }
        if let Some(k) =
            (0..n).find(|&k| !(x[k].is_finite() && mass[k].is_finite() && mass[k] >= 0.0))
        {
            return Err(SimError::Inputs(format!(
                "particle {k} at ({}, {}) of mass {}: positions finite, masses finite and at least 0",
                x[k].x, x[k].y, mass[k]
            )));
        }
        if let Some(l) = links.iter().find(|l| {
            l.i as usize >= n || l.j as usize >= n || !(l.rest.is_finite() && l.compliance >= 0.0)
        }) {
            return Err(SimError::Inputs(format!(
                "a link {} - {} (rest {}, compliance {}) among {n} particles",
                l.i, l.j, l.rest, l.compliance
            )));
        }
        let inv_mass = mass
            .iter()
            .map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 })
            .collect();
        Ok(Sim {
            v: vec![Vec2::new(0.0, 0.0); x.len()],
            x,
            mass,
            inv_mass,
            links,
            body,
            boundary: Vec::new(),
            settings,
            frame: 0,
            bounds,
        })
    }

    /// A body mesh (vertices of body `body[v]`) as particles: masses by `density` times the
    /// lumped areas, structural links along the edges, shear-and-bending links between the far
    /// vertices of every two triangles sharing an edge; `pins` fixed.
    pub fn from_mesh(
        mesh: &BodyMesh,
        body: Vec<u32>,
        pins: &[u32],
        settings: SimSettings,
        bounds: (Point, Point),
    ) -> Result<Sim, SimError> {
        settings.check()?;
        let n = mesh.points.len();
        mesh.check().map_err(|e| SimError::Inputs(e.to_string()))?;
        if let Some(p) = pins.iter().find(|&&p| p as usize >= n) {
            return Err(SimError::Inputs(format!(
                "pin {p} on a mesh of {n} vertices"
            )));
        }
        let mut mass = vec![0.0; n];
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.points[i as usize]);
            let area = (b - a).cross(c - a).abs() / 2.0;
            for &i in t {
                mass[i as usize] += settings.density * area / 3.0;
            }
        }
        let mean = |i: u32, j: u32| (mass[i as usize] + mass[j as usize]) / 2.0;
        let link = |i: u32, j: u32, k: f64, plastic: bool| Link {
            i,
            j,
            rest: mesh.points[i as usize].distance(mesh.points[j as usize]),
            compliance: 1.0 / (k * mean(i, j).max(1e-12)),
            plastic,
        };
        let mut links: Vec<Link> = mesh
            .edges()
            .into_iter()
            .map(|[i, j]| link(i, j, settings.stiffness, true))
            .collect();
        // Triangles sharing an edge: their far vertices (bending).
        let mut by_edge: std::collections::BTreeMap<(u32, u32), Vec<u32>> = Default::default();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b, o) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_default().push(o);
            }
        }
        for far in by_edge.values() {
            if let [p, q] = far[..] {
                links.push(link(p.min(q), p.max(q), settings.bend_stiffness, true));
            }
        }
        for &p in pins {
            mass[p as usize] = 0.0;
        }
        let mut sim = Sim::new(mesh.points.clone(), mass, body, links, settings, bounds)?;
        sim.boundary = contact::boundary_edges(&mesh.triangles);
        Ok(sim)
    }

    /// The particles' positions.
    pub fn positions(&self) -> &[Point] {
        &self.x
    }

    /// The particles' velocities.
    pub fn velocities(&self) -> &[Vec2] {
        &self.v
    }

    /// The constraints, in the order they are solved.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Frames stepped so far.
    pub fn frame(&self) -> usize {
        self.frame
    }

    /// One frame: `substeps` XPBD substeps of 1/(fps·substeps).
    pub fn step(&mut self) -> Result<(), SimError> {
        let s = self.settings;
        let h = 1.0 / (s.fps * s.substeps as f64);
        let n = self.x.len();
        let mut prev = self.x.clone();
        for _ in 0..s.substeps {
            prev.copy_from_slice(&self.x);
            let keep = (1.0 - s.damping * h).max(0.0);
            for k in 0..n {
                if self.inv_mass[k] == 0.0 {
                    continue;
                }
                self.v[k] = (self.v[k] + s.gravity * h) * keep;
                self.x[k] = self.x[k] + self.v[k] * h;
            }
            let h2 = h * h;
            for l in &mut self.links {
                let (i, j) = (l.i as usize, l.j as usize);
                let (wi, wj) = (self.inv_mass[i], self.inv_mass[j]);
                if wi + wj == 0.0 {
                    continue;
                }
                let d = self.x[i] - self.x[j];
                let len = d.length();
                if len <= 1e-12 {
                    continue;
                }
                let c = len - l.rest;
                let a = l.compliance / h2;
                let dl = -c / (wi + wj + a);
                let g = d * (1.0 / len);
                self.x[i] += g * (dl * wi);
                self.x[j] = self.x[j] - g * (dl * wj);
                if let (true, Some(y)) = (l.plastic, s.plastic) {
                    // A stretch beyond the yield is kept (part of it per substep): the body
                    // drips and stays drawn out; compression stays elastic.
                    let strain = c / l.rest.max(1e-12);
                    if strain > y {
                        l.rest += (strain - y) * l.rest * 0.5;
                    }
                }
            }
            self.contacts(&prev);
            for (k, &before) in prev.iter().enumerate() {
                if self.inv_mass[k] == 0.0 {
                    continue;
                }
                self.limits(k, before);
                self.v[k] = (self.x[k] - before) * (1.0 / h);
            }
        }
        self.frame += 1;
        let (lo, hi) = self.bounds;
        for p in &self.x {
            if !p.is_finite() {
                return Err(SimError::BlowUp {
                    frame: self.frame,
                    how: "is not a number",
                });
            }
            if p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y {
                return Err(SimError::BlowUp {
                    frame: self.frame,
                    how: "leaves a box 100 times the canvas",
                });
            }
        }
        Ok(())
    }

    /// The ground and the walls: a particle beyond one is put back on it, and friction takes
    /// back up to `friction` times the push of its slide along it.
    fn limits(&mut self, k: usize, prev: Point) {
        let s = self.settings;
        let mut p = self.x[k];
        if let Some(g) = s.ground {
            if p.y > g {
                let push = p.y - g;
                p.y = g;
                let slide = p.x - prev.x;
                let back = (s.friction * push).min(slide.abs());
                p.x -= back * slide.signum();
            }
        }
        if let Some((l, r)) = s.walls {
            for (wall, beyond) in [(l, p.x < l), (r, p.x > r)] {
                if beyond {
                    let push = (p.x - wall).abs();
                    p.x = wall;
                    let slide = p.y - prev.y;
                    let back = (s.friction * push).min(slide.abs());
                    p.y -= back * slide.signum();
                }
            }
        }
        self.x[k] = p;
    }

    /// Contacts between bodies: vertex against vertex, then vertex against boundary edge
    /// (see [`super::contact`]).
    fn contacts(&mut self, prev: &[Point]) {
        let r = self.settings.radius;
        if r <= 0.0 || self.body.iter().all(|&b| b == self.body[0]) {
            return;
        }
        let mut p = Particles {
            x: &mut self.x,
            inv_mass: &self.inv_mass,
            body: &self.body,
        };
        let near = contact::near_other_bodies(&p, prev, 2.0 * r);
        contact::vertex_vertex(&mut p, &near, r);
        contact::vertex_edge(&mut p, prev, &near, &self.boundary, r);
    }

    /// Kinetic + gravitational + elastic energy (pinned particles excluded).
    pub fn energy(&self) -> f64 {
        let s = self.settings;
        let mut e = 0.0;
        for k in 0..self.x.len() {
            let m = self.mass[k];
            e += 0.5 * m * self.v[k].dot(self.v[k])
                - m * s.gravity.dot(Vec2::new(self.x[k].x, self.x[k].y));
        }
        for l in &self.links {
            let c = self.x[l.i as usize].distance(self.x[l.j as usize]) - l.rest;
            e += 0.5 * c * c / l.compliance;
        }
        e
    }
}

#[cfg(test)]
mod tests;

impl Sim {
    /// The state that changes as it runs (positions, velocities, rest lengths, frame), as
    /// bytes: a checkpoint.
    pub fn snapshot(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(16 + 32 * self.x.len() + 8 * self.links.len());
        b.extend_from_slice(b"WMSIM1\0\0");
        b.extend_from_slice(&(self.frame as u64).to_le_bytes());
        for p in &self.x {
            b.extend_from_slice(&p.x.to_le_bytes());
            b.extend_from_slice(&p.y.to_le_bytes());
        }
        for v in &self.v {
            b.extend_from_slice(&v.x.to_le_bytes());
            b.extend_from_slice(&v.y.to_le_bytes());
        }
        for l in &self.links {
            b.extend_from_slice(&l.rest.to_le_bytes());
        }
        b
    }

    /// Restores a [`Sim::snapshot`] of this simulation; false (and nothing changed) when the
    /// bytes are not one.
    pub fn restore(&mut self, b: &[u8]) -> bool {
        let n = self.x.len();
        if b.len() != 16 + 32 * n + 8 * self.links.len() || &b[..8] != b"WMSIM1\0\0" {
            return false;
        }
        let f = |k: usize| f64::from_le_bytes(b[k..k + 8].try_into().expect("8 bytes"));
        self.frame = u64::from_le_bytes(b[8..16].try_into().expect("8 bytes")) as usize;
        let mut at = 16;
        for p in &mut self.x {
            *p = Point::new(f(at), f(at + 8));
            at += 16;
        }
        for v in &mut self.v {
            *v = Vec2::new(f(at), f(at + 8));
            at += 16;
        }
        for l in &mut self.links {
            l.rest = f(at);
            at += 8;
        }
        true
    }
}

/// Checkpoint spacing, in frames.
pub const CHECKPOINT_EVERY: usize = 24;

/// A simulation's states by frame, computed in order as they are asked for (each frame's
/// state depends on the one before), shared by the threads drawing frames; with a checkpoint
/// store, every [`CHECKPOINT_EVERY`]th state is kept there, and a run asked for a later
/// frame starts from the nearest checkpoint at or before it. Checkpoints hold the exact state,
/// so the states are the same bytes either way.
pub struct SimRun {
    start: Sim,
    inner: std::sync::Mutex<RunState>,
}

impl std::fmt::Debug for SimRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimRun")
            .field("start", &self.start)
            .finish_non_exhaustive()
    }
}

/// Where a [`SimRun`] keeps its checkpoints: the exact state of frame k as bytes
/// ([`Sim::snapshot`]), kept by the caller (files in a folder, memory). A checkpoint that cannot
/// be stored only costs a later run time, so storing reports nothing.
pub trait CheckpointStore: Send + Sync {
    /// The bytes stored for frame `frame`, if any.
    fn load(&self, frame: usize) -> Option<Vec<u8>>;
    /// Whether a checkpoint of `frame` is stored.
    fn has(&self, frame: usize) -> bool;
    /// Stores the bytes of frame `frame`.
    fn save(&self, frame: usize, bytes: &[u8]);
}

#[derive(Default)]
struct RunState {
    states: Vec<Option<std::sync::Arc<Vec<Point>>>>,
    current: Option<Sim>,
    checkpoints: Option<std::sync::Arc<dyn CheckpointStore>>,
}

impl SimRun {
    /// The run of `sim` from its rest state.
    pub fn new(sim: Sim) -> SimRun {
        SimRun {
            start: sim,
            inner: std::sync::Mutex::new(RunState::default()),
        }
    }

    /// Writes and reads checkpoints (every [`CHECKPOINT_EVERY`] frames) through `store`.
    pub fn use_checkpoints(&self, store: std::sync::Arc<dyn CheckpointStore>) {
        self.lock().checkpoints = Some(store);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, RunState> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The positions after `k` frames (0: at rest).
    pub fn positions(&self, k: usize) -> Result<std::sync::Arc<Vec<Point>>, SimError> {
        let mut st = self.lock();
        if let Some(Some(p)) = st.states.get(k) {
            return Ok(p.clone());
        }
        // Where to start: the run so far when it is before k, a checkpoint nearer k, or rest.
        let mut sim = match st.current.take() {
            Some(s) if s.frame <= k => s,
            _ => self.start.clone(),
        };
        if let Some(store) = st.checkpoints.clone() {
            let mut c = k / CHECKPOINT_EVERY * CHECKPOINT_EVERY;
            while c > sim.frame {
                if let Some(bytes) = store.load(c) {
                    let mut s = self.start.clone();
                    if s.restore(&bytes) && s.frame == c {
                        sim = s;
                        break;
                    }
                }
                c -= CHECKPOINT_EVERY;
            }
        }
        if st.states.len() <= k {
            st.states.resize(k + 1, None);
        }
        if st.states[sim.frame].is_none() {
            st.states[sim.frame] = Some(std::sync::Arc::new(sim.x.clone()));
        }
        while sim.frame < k {
            sim.step()?;
            let f = sim.frame;
            st.states[f] = Some(std::sync::Arc::new(sim.x.clone()));
            if f % CHECKPOINT_EVERY == 0 {
                if let Some(store) = &st.checkpoints {
                    if !store.has(f) {
                        store.save(f, &sim.snapshot());
                    }
                }
            }
        }
        let p = st.states[k].clone().expect("state k was just computed");
        st.current = Some(sim);
        Ok(p)
    }
}
