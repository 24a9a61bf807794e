//! Elastic bodies in physical units: plane-stress hyperelasticity (stable neo-Hookean, see
//! [`super::material`]) on quadratic triangles over each body's mesh ([`super::fem`]), moved
//! by the average vector field rule (Quispel and McLaren 2008; on a linear problem it is the
//! trapezoidal rule: second order, no numerical damping, unconditionally stable; on the
//! nonlinear elastic energy it keeps the energy exactly, where the trapezoidal rule can blow
//! up), every step solved to a residual tolerance by L-BFGS on one prefactored Hessian.
//! Gravity, Rayleigh damping (mass- and stiffness-proportional), pins (a point: the nearest
//! vertex; a rectangle: every node inside), the ground and walls, contacts between bodies
//! (penalty energies in the step, Coulomb friction after it, see [`super::contact`]) and
//! plasticity (a stretch beyond the yield becomes rest shape).
//!
//! Lengths are metres inside and pixels outside, at `px_per_metre`; forces are newtons, times
//! seconds. Each step u = xₙ₊₁ − xₙ is the minimum of
//!
//!   Φ(u) = (1/h²)‖u − h vₙ‖²_M + Q(u) − Mg·u + (damping at u/h) + (contacts at xₙ₊₁),
//!   Q(u) = ∫₀¹ (E(xₙ + σu) − E(xₙ))/σ dσ,
//!
//! whose stationarity is M(vₙ₊₁ − vₙ)/h = −∫₀¹ ∇E(xₙ + σu) dσ + Mg with u = h(vₙ + vₙ₊₁)/2;
//! then vₙ₊₁ = 2u/h − vₙ. With no damping and no contact the energy of the step's end equals
//! that of its start to the solve's tolerance. Reductions run in a fixed order: the same bytes
//! whatever the thread count.

use super::body::BodyMesh;
use super::contact::Contact;
use super::fem::Fem;
use super::lbfgs::{self, Goal, Outcome};
use super::material::{Material, MaterialError, M2};
use super::newton;
use super::precond::Precond;
use crate::fmt::Num;
use crate::geom::{Point, Vec2};

/// Settings of a simulation. Lengths in pixels, times in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimSettings {
    /// The material of every body.
    pub material: Material,
    /// The scale: pixels per metre.
    pub px_per_metre: f64,
    /// Gravity, pixels/s² (y down).
    pub gravity: Vec2,
    /// Mass-proportional Rayleigh damping α (1/s): a drag on every velocity.
    pub damping: f64,
    /// Stiffness-proportional Rayleigh damping β (s): a viscosity of the strain rate, damping a
    /// mode of frequency ω by the ratio βω/2.
    pub damping_stiffness: f64,
    /// Coulomb friction at the ground, the walls and between bodies.
    pub friction: f64,
    /// Substeps per frame; None: enough that the slowest mode is resolved (ω₁h ≤ 0.4), at
    /// least 2.
    pub substeps: Option<usize>,
    /// Frames per second (a frame lasts 1/fps).
    pub fps: f64,
    /// The ground line y (pixels), if any.
    pub ground: Option<f64>,
    /// Walls at x = left and x = right (pixels), if any.
    pub walls: Option<(f64, f64)>,
    /// Plastic yield: a principal stretch beyond 1 + yield becomes rest shape (None: elastic).
    pub plastic: Option<f64>,
    /// The solve stops when no free node's unbalanced force over its mass exceeds this
    /// fraction of g (of 9.81 m/s² without gravity).
    pub tolerance: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            material: Material::default(),
            px_per_metre: 100.0,
            gravity: Vec2::new(0.0, 9.81 * 100.0),
            damping: 0.5,
            damping_stiffness: 1e-3,
            friction: 0.5,
            substeps: None,
            fps: 30.0,
            ground: None,
            walls: None,
            plastic: None,
            tolerance: 1e-4,
        }
    }
}

/// Most substeps a frame may take.
pub const MAX_SUBSTEPS: usize = 2000;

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
    /// A material value out of range.
    #[error(transparent)]
    Material(#[from] MaterialError),
    /// A point pin with no vertex near it.
    #[error("--pin {},{}: no vertex of the body within {} (two mesh sizes); pins must lie on the body", Num(*x), Num(*y), Num(*within))]
    Pin {
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// The search radius.
        within: f64,
    },
    /// A rectangle pin with no node inside.
    #[error("--pin {},{},{},{}: no node of the body inside this rectangle", Num(*x0), Num(*y0), Num(*x1), Num(*y1))]
    PinRect {
        /// Left.
        x0: f64,
        /// Top.
        y0: f64,
        /// Right.
        x1: f64,
        /// Bottom.
        y1: f64,
    },
    /// Meshes, bodies or pins that do not fit together.
    #[error("a simulation of {0}")]
    Inputs(String),
    /// An equilibrium asked of a body nothing holds.
    #[error("body {body} is held by no pin: a free body has no equilibrium (pin it, or simulate it falling)")]
    Unheld {
        /// The body (0-based, in drawing order).
        body: usize,
    },
    /// The equilibrium solve did not converge.
    #[error("no equilibrium found: after {iterations} iterations a force of {residual} m/s² per kg is left (the loads may exceed what the pins can hold)")]
    NoEquilibrium {
        /// Iterations made.
        iterations: usize,
        /// The residual left.
        residual: f64,
    },
    /// The simulation blew up.
    #[error("the simulation blows up at frame {frame} (a node {how}): give more --substeps, or a stiffer material")]
    BlowUp {
        /// The frame.
        frame: usize,
        /// What happened.
        how: &'static str,
    },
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
    ///
    /// ```
    /// use warpmorph_core::physics::SimSettings;
    /// assert!(SimSettings::default().check().is_ok());
    /// let bad = SimSettings { px_per_metre: 0.0, ..SimSettings::default() };
    /// assert!(bad.check().unwrap_err().to_string().contains("--px-per-metre"));
    /// ```
    pub fn check(&self) -> Result<(), SimError> {
        self.material.check()?;
        check("--px-per-metre", self.px_per_metre, true)?;
        check("--damping", self.damping, false)?;
        check("--damping-stiffness", self.damping_stiffness, false)?;
        check("--friction", self.friction, false)?;
        check("--fps", self.fps, true)?;
        check("the tolerance", self.tolerance, true)?;
        check(
            "--gravity",
            self.gravity.x.abs() + self.gravity.y.abs(),
            false,
        )?;
        if let Some(n) = self.substeps {
            if !(1..=MAX_SUBSTEPS).contains(&n) {
                return Err(SimError::Setting {
                    what: "--substeps",
                    want: "a whole number from 1 to 2000",
                    value: n as f64,
                });
            }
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

/// What holds a body still.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pin {
    /// The vertex nearest the point (within two mesh sizes).
    Point(Point),
    /// Every node inside the rectangle (corners included): a clamped edge.
    Rect {
        /// Its top-left corner.
        min: Point,
        /// Its bottom-right corner.
        max: Point,
    },
}

/// How the solves of the last frame went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Substeps taken.
    pub substeps: usize,
    /// L-BFGS iterations, over all substeps.
    pub iterations: usize,
    /// Energy and gradient evaluations, over all substeps.
    pub evaluations: usize,
    /// The largest residual left (m/s²).
    pub residual: f64,
    /// Whether every substep reached the tolerance.
    pub converged: bool,
}

/// A running simulation of elastic bodies.
#[derive(Clone, Debug)]
pub struct Sim {
    fem: Fem,
    settings: SimSettings,
    /// Substeps per frame and their length (s).
    substeps: usize,
    h: f64,
    /// Node positions (m), velocities (m/s), accelerations (m/s²).
    x: Vec<Point>,
    v: Vec<Vec2>,
    a: Vec<Vec2>,
    /// The positions in pixels (what frames draw).
    pub(crate) px: Vec<Point>,
    /// The rest positions in pixels and the triangles that draw the nodes.
    rest_px: Vec<Point>,
    triangles: Vec<[u32; 3]>,
    fixed: Vec<bool>,
    inv_mass: Vec<f64>,
    body: Vec<u32>,
    bodies: usize,
    contact: Contact,
    precond: std::sync::Arc<Precond>,
    /// The step matrices of the halved steps, by level − 1 (made when first needed).
    finer: Vec<std::sync::Arc<Precond>>,
    /// Gravity, m/s².
    gravity: Vec2,
    /// The residual to reach, m/s².
    tolerance: f64,
    /// The largest move of a node in one iteration (m).
    max_move: f64,
    /// Frames stepped so far.
    pub(crate) frame: usize,
    /// Where a node may go (pixels) before the run counts as blown up.
    bounds: (Point, Point),
    stats: SolveStats,
}

/// The two-point Gauss rule on [0, 1] (each of weight 1/2).
const GAUSS: [f64; 2] = [0.5 - 0.288_675_134_594_812_9, 0.5 + 0.288_675_134_594_812_9];

/// How many times a substep may be halved when its solve does not converge.
const HALVINGS: usize = 5;

/// Contact stiffness as a multiple of E·t.
const CONTACT_STIFFNESS: f64 = 4.0;

impl Sim {
    /// The bodies of `mesh` (vertex v in body `body[v]`), held by `pins`, as elastic sheets of
    /// `settings.material`, at rest. `bounds` (pixels): where a node may go before the run
    /// counts as blown up.
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::physics::{BodyMesh, Pin, Sim, SimSettings};
    /// let square = vec![vec![Point::new(0.0, 0.0), Point::new(40.0, 0.0), Point::new(40.0, 40.0), Point::new(0.0, 40.0)]];
    /// let mesh = BodyMesh::from_polygons(&square, 10.0, &[]).unwrap();
    /// let body = vec![0; mesh.points.len()];
    /// let pins = [Pin::Rect { min: Point::new(-1.0, -1.0), max: Point::new(41.0, 1.0) }];
    /// let bounds = (Point::new(-1e4, -1e4), Point::new(1e4, 1e4));
    /// let mut sim = Sim::from_mesh(&mesh, body, &pins, SimSettings::default(), bounds).unwrap();
    /// sim.step().unwrap();
    /// // Hung by its top edge, the rubber square sags a little under its own weight.
    /// let low = sim.positions().iter().map(|p| p.y).fold(0.0, f64::max);
    /// assert!(low > 40.0 && low < 41.0, "{low}");
    /// ```
    pub fn from_mesh(
        mesh: &BodyMesh,
        body: Vec<u32>,
        pins: &[Pin],
        settings: SimSettings,
        bounds: (Point, Point),
    ) -> Result<Sim, SimError> {
        settings.check()?;
        mesh.check().map_err(|e| SimError::Inputs(e.to_string()))?;
        if body.len() != mesh.points.len() {
            return Err(SimError::Inputs(format!(
                "{} vertices and {} body numbers",
                mesh.points.len(),
                body.len()
            )));
        }
        let s = settings.px_per_metre;
        let m = settings.material;
        let metres: Vec<Point> = mesh
            .points
            .iter()
            .map(|p| Point::new(p.x / s, p.y / s))
            .collect();
        let fem = Fem::new(
            &metres,
            &mesh.triangles,
            m.energy_constants(),
            m.density * m.thickness,
        );
        let n = fem.rest.len();
        // Edge nodes belong to the body of their edge's ends.
        let mut node_body = body.clone();
        node_body.resize(n, 0);
        for e in &fem.elements {
            for k in 0..3 {
                node_body[e[3 + k] as usize] = body[e[k] as usize];
            }
        }
        let bodies = node_body.iter().map(|&b| b as usize + 1).max().unwrap_or(0);
        let rest_px: Vec<Point> = fem
            .rest
            .iter()
            .map(|p| Point::new(p.x * s, p.y * s))
            .collect();
        let fixed = pinned(mesh, &rest_px, pins)?;
        let inv_mass: Vec<f64> = (0..n)
            .map(|k| if fixed[k] { 0.0 } else { 1.0 / fem.mass[k] })
            .collect();
        let size = mean_edge(mesh) / s;
        let mut contact = Contact::new(
            fem.boundary_segments(),
            node_body.clone(),
            CONTACT_STIFFNESS * m.young * m.thickness,
            settings.friction,
            2.0 * size,
        );
        contact.ground = settings.ground.map(|g| g / s);
        contact.walls = settings.walls.map(|(l, r)| (l / s, r / s));
        let substeps = match settings.substeps {
            Some(k) => k,
            None => auto_substeps(
                super::modes::lowest_frequency(&fem, &fixed, &node_body, bodies),
                settings.fps,
            ),
        };
        let h = 1.0 / (settings.fps * substeps as f64);
        let gravity = settings.gravity * (1.0 / s);
        let precond = dynamic_precond(&fem, &fixed, &settings, h)?;
        let triangles = fem.drawing_triangles();
        let x = fem.rest.clone();
        let g_ref = if gravity.length() > 0.0 {
            gravity.length()
        } else {
            9.81
        };
        Ok(Sim {
            v: vec![Vec2::new(0.0, 0.0); n],
            a: (0..n)
                .map(|k| {
                    if fixed[k] {
                        Vec2::new(0.0, 0.0)
                    } else {
                        gravity
                    }
                })
                .collect(),
            px: rest_px.clone(),
            x,
            rest_px,
            triangles,
            fixed,
            inv_mass,
            body: node_body,
            bodies,
            contact,
            precond: std::sync::Arc::new(precond),
            finer: Vec::new(),
            gravity,
            tolerance: settings.tolerance * g_ref,
            max_move: 0.5 * size,
            frame: 0,
            bounds,
            stats: SolveStats::default(),
            fem,
            settings,
            substeps,
            h,
        })
    }

    /// Every node's position (pixels): the mesh's vertices in order, then one node per edge.
    pub fn positions(&self) -> &[Point] {
        &self.px
    }

    /// Every node's rest position (pixels), in the order of [`Sim::positions`].
    pub fn rest(&self) -> &[Point] {
        &self.rest_px
    }

    /// The triangles over the nodes that draw the bodies (each quadratic element as four).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Every node's velocity (pixels/s).
    pub fn velocities(&self) -> Vec<Vec2> {
        let s = self.settings.px_per_metre;
        self.v.iter().map(|v| *v * s).collect()
    }

    /// Which nodes are pinned.
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }

    /// Frames stepped so far.
    pub fn frame(&self) -> usize {
        self.frame
    }

    /// Substeps per frame (chosen, or as set).
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// How the last frame's solves went.
    pub fn stats(&self) -> SolveStats {
        self.stats
    }

    /// Kinetic + gravitational + elastic energy (joules; pinned nodes do not move).
    pub fn energy(&self) -> f64 {
        let mut e = self.fem.energy(&self.x);
        for k in 0..self.x.len() {
            let m = self.fem.mass[k];
            e += 0.5 * m * self.v[k].dot(self.v[k]) - m * self.gravity.dot(self.x[k].to_vec2());
        }
        e
    }

    /// Changes gravity (pixels/s²) from now on: the accelerations become those of the forces
    /// at the present state (a body held in equilibrium by gravity, released, swings back).
    pub fn set_gravity(&mut self, gravity: Vec2) {
        self.gravity = gravity * (1.0 / self.settings.px_per_metre);
        self.settings.gravity = gravity;
        let n = self.x.len();
        let mut g = vec![Vec2::new(0.0, 0.0); n];
        self.fem.energy_gradient(&self.x, &mut g);
        self.contact.energy_gradient(&self.x, &mut g);
        for (k, gk) in g.iter().enumerate() {
            self.a[k] = if self.fixed[k] {
                Vec2::new(0.0, 0.0)
            } else {
                self.gravity - *gk * self.inv_mass[k]
            };
        }
    }

    /// One frame: the substeps of 1/(fps·substeps) s.
    pub fn step(&mut self) -> Result<(), SimError> {
        let mut stats = SolveStats {
            converged: true,
            ..SolveStats::default()
        };
        for _ in 0..self.substeps {
            self.advance(0, &mut stats);
        }
        self.stats = stats;
        self.frame += 1;
        self.update_pixels()
    }

    /// The positions in pixels; an error when a node is not a number or far away.
    fn update_pixels(&mut self) -> Result<(), SimError> {
        let s = self.settings.px_per_metre;
        let (lo, hi) = self.bounds;
        for (k, (q, p)) in self.px.iter_mut().zip(&self.x).enumerate() {
            // Pinned nodes stay exactly where they were drawn.
            *q = if self.fixed[k] {
                self.rest_px[k]
            } else {
                Point::new(p.x * s, p.y * s)
            };
            if !q.is_finite() {
                return Err(SimError::BlowUp {
                    frame: self.frame,
                    how: "is not a number",
                });
            }
            if q.x < lo.x || q.y < lo.y || q.x > hi.x || q.y > hi.y {
                return Err(SimError::BlowUp {
                    frame: self.frame,
                    how: "leaves a box 100 times the canvas",
                });
            }
        }
        Ok(())
    }

    /// One substep of h/2^level: solved, and when the solve does not reach the tolerance
    /// (an impact the step cannot resolve), taken again as two steps of half the length, down
    /// to h/2^HALVINGS.
    fn advance(&mut self, level: usize, stats: &mut SolveStats) {
        let last = level == HALVINGS;
        let (x, o) = self.solve(level, if last { 200 } else { 60 });
        stats.iterations += o.iterations;
        stats.evaluations += o.evaluations;
        if o.converged || last {
            stats.substeps += 1;
            stats.residual = stats.residual.max(o.residual);
            stats.converged &= o.converged;
            self.commit(x, self.h / (1 << level) as f64);
        } else {
            self.advance(level + 1, stats);
            self.advance(level + 1, stats);
        }
    }

    /// The factored step matrix for steps of h/2^level (made when first needed).
    fn precond_at(&mut self, level: usize) -> std::sync::Arc<Precond> {
        while self.finer.len() < level {
            let h = self.h / (1 << (self.finer.len() + 1)) as f64;
            let p = dynamic_precond(&self.fem, &self.fixed, &self.settings, h)
                .expect("a step matrix that was definite at h stays so at h/2");
            self.finer.push(std::sync::Arc::new(p));
        }
        match level {
            0 => self.precond.clone(),
            l => self.finer[l - 1].clone(),
        }
    }

    /// The end positions of one step of h/2^level by the average vector field rule (see the
    /// module's notes), and how its solve went.
    fn solve(&mut self, level: usize, max_iterations: usize) -> (Vec<Point>, Outcome) {
        let precond = self.precond_at(level);
        let h = self.h / (1 << level) as f64;
        let n = self.x.len();
        let s = self.settings;
        let start = self.x.clone();
        let (v0, a0) = (self.v.clone(), self.a.clone());
        let at: Vec<[M2; 3]> = if s.damping_stiffness > 0.0 {
            self.fem.deformations(&start)
        } else {
            Vec::new()
        };
        let turn = super::precond::node_rotations(&self.fem, &start);
        let fem = &self.fem;
        let contact = &self.contact;
        let mass = &fem.mass;
        let gravity = self.gravity;
        let (alpha, beta) = (s.damping, s.damping_stiffness);
        let base = fem.energy(&start);
        let mut velocity = vec![Vec2::new(0.0, 0.0); n];
        let mut inner = start.clone();
        let mut part = vec![Vec2::new(0.0, 0.0); n];
        let mut objective = |x: &[Point], g: &mut [Vec2]| -> f64 {
            g.fill(Vec2::new(0.0, 0.0));
            // Q(u) = ∫₀¹ (E(xₙ + σu) − E(xₙ))/σ dσ and ∇Q = ∫₀¹ ∇E(xₙ + σu) dσ, exact by the
            // two-point Gauss rule (E is of degree 4 in the positions).
            let mut phi = 0.0;
            for sigma in GAUSS {
                for k in 0..n {
                    inner[k] = start[k] + (x[k] - start[k]) * sigma;
                }
                part.fill(Vec2::new(0.0, 0.0));
                phi += 0.5 * (fem.energy_gradient(&inner, &mut part) - base) / sigma;
                for (gk, pk) in g.iter_mut().zip(&part) {
                    *gk = *gk + *pk * 0.5;
                }
            }
            phi += contact.energy_gradient(x, g);
            let c = 1.0 / (h * h);
            for k in 0..n {
                let m = mass[k];
                let u = x[k] - start[k];
                let d = u - v0[k] * h;
                velocity[k] = u * (1.0 / h);
                phi += c * m * d.dot(d) - m * gravity.dot(u);
                g[k] = g[k] + d * (2.0 * c * m) - gravity * m;
                if alpha > 0.0 {
                    phi += 0.5 * h * alpha * m * velocity[k].dot(velocity[k]);
                    g[k] = g[k] + velocity[k] * (alpha * m);
                }
            }
            if beta > 0.0 {
                part.fill(Vec2::new(0.0, 0.0));
                phi += h * fem.viscous(&at, &velocity, beta, &mut part);
                for (gk, vk) in g.iter_mut().zip(&part) {
                    *gk = *gk + *vk;
                }
            }
            phi
        };
        let apply = |g: &[Vec2], out: &mut [Vec2]| precond.apply(g, out, &turn);
        // Start from the step that keeps the acceleration, kept above the ground and between
        // the walls.
        let mut x: Vec<Point> = (0..n)
            .map(|k| {
                if self.fixed[k] {
                    start[k]
                } else {
                    self.contact
                        .clamp(start[k] + v0[k] * h + a0[k] * (0.5 * h * h))
                }
            })
            .collect();
        let outcome = lbfgs::minimize(
            &mut x,
            &mut objective,
            &apply,
            &self.inv_mass,
            Goal {
                tolerance: self.tolerance,
                max_iterations,
                history: 8,
                max_move: self.max_move,
                noise: self.fem.energy_noise(),
            },
        );
        (x, outcome)
    }

    /// Takes a step of `h` to the end positions `x`: the velocities, friction, plastic flow.
    fn commit(&mut self, x: Vec<Point>, h: f64) {
        let start = std::mem::replace(&mut self.x, x);
        for (k, s0) in start.iter().enumerate() {
            if self.fixed[k] {
                continue;
            }
            let v0 = self.v[k];
            let v1 = (self.x[k] - *s0) * (2.0 / h) - v0;
            self.a[k] = (v1 - v0) * (1.0 / h);
            self.v[k] = v1;
        }
        self.contact
            .friction(&mut self.x, &mut self.v, &mut self.a, &self.inv_mass, h);
        if let Some(y) = self.settings.plastic {
            self.fem.flow(&self.x, y);
        }
    }

    /// The equilibrium under gravity, the pins, the ground and the walls (a static solve:
    /// L-BFGS on the elastic energy on the factored rest stiffness, to the tolerance); every
    /// body must be held by a pin. The state becomes the equilibrium, at rest.
    pub fn settle(&mut self) -> Result<SolveStats, SimError> {
        let n = self.x.len();
        let mut held = vec![false; self.bodies];
        for k in 0..n {
            held[self.body[k] as usize] |= self.fixed[k];
        }
        if let Some(b) = held.iter().position(|h| !h) {
            return Err(SimError::Unheld { body: b });
        }
        let pre = Precond::new(&self.fem, &self.fixed, 0.0, 1.0)
            .ok_or_else(|| SimError::Inputs("a rest stiffness that is not definite".into()))?;
        let fem = &self.fem;
        let contact = &self.contact;
        let gravity = self.gravity;
        let rest = fem.rest.clone();
        let mut objective = |x: &[Point], g: &mut [Vec2]| -> f64 {
            g.fill(Vec2::new(0.0, 0.0));
            let mut phi = fem.energy_gradient(x, g) + contact.energy_gradient(x, g);
            for k in 0..n {
                let m = fem.mass[k];
                phi -= m * gravity.dot(x[k] - rest[k]);
                g[k] = g[k] - gravity * m;
            }
            phi
        };
        let mut x = self.x.clone();
        let hessian_times = |x: &[Point], _g: &[Vec2], v: &[Vec2], out: &mut [Vec2]| {
            out.fill(Vec2::new(0.0, 0.0));
            fem.hessian_times(x, v, out);
            if contact.active() {
                // The contacts' part by a difference of their gradients.
                let longest = v.iter().map(|w| w.length()).fold(0.0, f64::max);
                if longest > 0.0 {
                    let scale = x
                        .iter()
                        .map(|p| p.x.abs().max(p.y.abs()))
                        .fold(1.0, f64::max);
                    let eps = 1e-7 * scale / longest;
                    let moved: Vec<Point> = x.iter().zip(v).map(|(p, w)| *p + *w * eps).collect();
                    let mut here = vec![Vec2::new(0.0, 0.0); n];
                    let mut there = vec![Vec2::new(0.0, 0.0); n];
                    contact.energy_gradient(x, &mut here);
                    contact.energy_gradient(&moved, &mut there);
                    for ((o, a), b) in out.iter_mut().zip(&there).zip(&here) {
                        *o = *o + (*a - *b) * (1.0 / eps);
                    }
                }
            }
        };
        let precondition = |x: &[Point], g: &[Vec2], out: &mut [Vec2]| {
            pre.apply(g, out, &super::precond::node_rotations(fem, x))
        };
        let o = newton::minimize(
            &mut x,
            newton::Problem {
                objective: &mut objective,
                hessian_times: &hessian_times,
                precondition: &precondition,
            },
            &self.inv_mass,
            Goal {
                tolerance: self.tolerance,
                max_iterations: 200,
                history: 0,
                max_move: f64::INFINITY,
                noise: self.fem.energy_noise(),
            },
        );
        if !o.converged {
            return Err(SimError::NoEquilibrium {
                iterations: o.iterations,
                residual: o.residual,
            });
        }
        self.x = x;
        self.v.fill(Vec2::new(0.0, 0.0));
        self.a.fill(Vec2::new(0.0, 0.0));
        self.stats = SolveStats {
            substeps: 0,
            iterations: o.iterations,
            evaluations: o.evaluations,
            residual: o.residual,
            converged: true,
        };
        self.update_pixels()?;
        Ok(self.stats)
    }

    /// A fingerprint (FNV-1a) of everything that decides how this simulation runs: the
    /// program's version, every setting, the substeps, the nodes and elements, the pins, the
    /// bodies and the present state.
    pub fn fingerprint(&self) -> u64 {
        use std::hash::Hasher;
        let mut h = fnv::FnvHasher::default();
        h.write(b"warpmorph-core ");
        h.write(env!("CARGO_PKG_VERSION").as_bytes());
        h.write(SNAPSHOT);
        let st = &self.settings;
        let m = &st.material;
        let mut num = |v: f64| h.write(&v.to_bits().to_le_bytes());
        for v in [
            m.young,
            m.poisson,
            m.density,
            m.thickness,
            st.px_per_metre,
            st.gravity.x,
            st.gravity.y,
            st.damping,
            st.damping_stiffness,
            st.friction,
            st.fps,
            st.tolerance,
            self.substeps as f64,
        ] {
            num(v);
        }
        for v in [st.ground, st.plastic] {
            num(v.map_or(f64::NAN, |v| v));
        }
        let (l, r) = st.walls.unwrap_or((f64::NAN, f64::NAN));
        num(l);
        num(r);
        for p in &self.rest_px {
            num(p.x);
            num(p.y);
        }
        for e in &self.fem.elements {
            for n in e {
                h.write_u32(*n);
            }
        }
        for (k, f) in self.fixed.iter().enumerate() {
            h.write_u32(self.body[k] * 2 + u32::from(*f));
        }
        h.write(&self.snapshot());
        h.finish()
    }

    /// The state that changes as it runs (positions, velocities, accelerations, plastic
    /// deformation, frame), as bytes: a checkpoint.
    pub fn snapshot(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(16 + 48 * self.x.len() + 96 * self.fem.plastic.len());
        b.extend_from_slice(SNAPSHOT);
        b.extend_from_slice(&(self.frame as u64).to_le_bytes());
        let mut put = |v: f64| b.extend_from_slice(&v.to_le_bytes());
        for p in &self.x {
            put(p.x);
            put(p.y);
        }
        for v in self.v.iter().chain(&self.a) {
            put(v.x);
            put(v.y);
        }
        for q in self.fem.plastic.iter().flatten() {
            q.iter().for_each(|&v| put(v));
        }
        b
    }

    /// Restores a [`Sim::snapshot`] of this simulation; false (and nothing changed) when the
    /// bytes are not one.
    pub fn restore(&mut self, b: &[u8]) -> bool {
        let n = self.x.len();
        let want = 16 + 48 * n + 96 * self.fem.plastic.len();
        if b.len() != want || &b[..8] != SNAPSHOT {
            return false;
        }
        let mut at = 16;
        let mut get = || {
            let v = f64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"));
            at += 8;
            v
        };
        let x: Vec<Point> = (0..n).map(|_| Point::new(get(), get())).collect();
        let v: Vec<Vec2> = (0..n).map(|_| Vec2::new(get(), get())).collect();
        let a: Vec<Vec2> = (0..n).map(|_| Vec2::new(get(), get())).collect();
        let plastic: Vec<[M2; 3]> = (0..self.fem.plastic.len())
            .map(|_| std::array::from_fn(|_| std::array::from_fn(|_| get())))
            .collect();
        let finite = x.iter().all(|p| p.is_finite())
            && v.iter()
                .chain(&a)
                .all(|q| q.x.is_finite() && q.y.is_finite());
        if !finite {
            return false;
        }
        (self.x, self.v, self.a, self.fem.plastic) = (x, v, a, plastic);
        self.frame = u64::from_le_bytes(b[8..16].try_into().expect("8 bytes")) as usize;
        self.update_pixels().is_ok()
    }
}

const SNAPSHOT: &[u8; 8] = b"WMSIM2\0\0";

/// The default substeps for a slowest vibration of ω₁ (rad/s) at `fps`: enough that ω₁h ≤ 0.4
/// when the frames can show it (ω₁ up to the frames' Nyquist rate π·fps: at most 8), else 2
/// (a vibration faster than the frames alias away; the step stays stable, it only does not
/// follow each swing).
pub fn auto_substeps(omega: Option<f64>, fps: f64) -> usize {
    match omega {
        Some(w) if w <= std::f64::consts::PI * fps => {
            ((w / (0.4 * fps)).ceil() as usize).clamp(2, 8)
        }
        _ => 2,
    }
}

/// The factored Hessian of a step's potential at rest: (2/h² + α/h) M + (1/2 + β/h) K₀.
fn dynamic_precond(
    fem: &Fem,
    fixed: &[bool],
    s: &SimSettings,
    h: f64,
) -> Result<Precond, SimError> {
    let a = 2.0 / (h * h) + s.damping / h;
    let b = 0.5 + s.damping_stiffness / h;
    Precond::new(fem, fixed, a, b)
        .ok_or_else(|| SimError::Inputs("a step matrix that is not definite".into()))
}

/// The mean edge length of a mesh.
fn mean_edge(mesh: &BodyMesh) -> f64 {
    let edges = mesh.edges();
    let total: f64 = edges
        .iter()
        .map(|[a, b]| mesh.points[*a as usize].distance(mesh.points[*b as usize]))
        .sum();
    total / edges.len().max(1) as f64
}

/// Which nodes `pins` hold: a point pin the vertex nearest it (within two mesh sizes), a
/// rectangle every node inside.
fn pinned(mesh: &BodyMesh, nodes: &[Point], pins: &[Pin]) -> Result<Vec<bool>, SimError> {
    let size = mean_edge(mesh);
    let mut fixed = vec![false; nodes.len()];
    for pin in pins {
        match *pin {
            Pin::Point(p) => {
                let (k, d) = mesh.nearest(p).unwrap_or((0, f64::INFINITY));
                if d.is_nan() || d > 2.0 * size {
                    return Err(SimError::Pin {
                        x: p.x,
                        y: p.y,
                        within: 2.0 * size,
                    });
                }
                fixed[k as usize] = true;
            }
            Pin::Rect { min, max } => {
                let (x0, x1) = (min.x.min(max.x), min.x.max(max.x));
                let (y0, y1) = (min.y.min(max.y), min.y.max(max.y));
                let mut any = false;
                for (f, q) in fixed.iter_mut().zip(nodes) {
                    if (x0..=x1).contains(&q.x) && (y0..=y1).contains(&q.y) {
                        *f = true;
                        any = true;
                    }
                }
                if !any {
                    return Err(SimError::PinRect { x0, y0, x1, y1 });
                }
            }
        }
    }
    Ok(fixed)
}

#[cfg(test)]
mod tests;
