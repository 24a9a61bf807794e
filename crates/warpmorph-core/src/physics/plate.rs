//! The lecture's plate functional: the displacement V = S̄ − T_s∘S from the rigid motion T_s
//! fitted to the handles minimises
//!
//! E(V) = E_bending + E_stretching + E_spring + E_gravity + E_moment + E_edgeforce,
//!
//! E_bending = ∬ κ [½(V_uu + V_vv)² − (1 − σ)(V_uu V_vv − V_uv²)],
//! E_stretching = ½ ∬ [(2G + λ)(V_u² + V_v²) + 2λ V_u V_v],
//! E_spring = ½ Σ K |V(τᵢ, σᵢ) − Dᵢ|² at the handles (Dᵢ: where T_s leaves handle i short),
//! E_gravity = −∬ ρ g·V, and the boundary's load: a force per unit length (edge force) and a
//! moment about the body's centroid, −∮ f·V.
//!
//! Discretised on the body mesh with linear finite elements, each component of V a scalar field:
//! the stretching term per triangle from its constant gradient; the bending term, its Gaussian
//! part and σ included, from a Hessian recovered per face (see [`super::bending`]: exact on
//! quadratic fields, and a strip bent one way curves the other way by σ, as a plate does). One
//! sparse linear system, factored by faer's sparse Cholesky.

use super::bending::add_bending;
use super::body::boundary_edges;
use super::body::BodyMesh;
use super::cholesky::Cholesky;
use super::laplace::{hat_gradients, lumped_mass};
use super::rubber::{rigid_fit, RubberError};
use crate::geom::{Point, Vec2};
use faer::sparse::Triplet;

/// The lecture's plate parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSettings {
    /// κ: bending rigidity.
    pub kappa: f64,
    /// σ: Poisson ratio of the bending term.
    pub sigma: f64,
    /// G: shear modulus (Lamé μ).
    pub shear: f64,
    /// λ: Lamé's first parameter.
    pub lambda: f64,
    /// K: the handles' springs.
    pub spring: f64,
    /// ρ g: gravity per unit area.
    pub gravity: Vec2,
    /// Force per unit length on the boundary.
    pub edge_force: Vec2,
    /// Moment about the centroid, carried by the boundary (force per unit length × length).
    pub moment: f64,
}

impl Default for PlateSettings {
    fn default() -> Self {
        PlateSettings {
            kappa: 1.0,
            sigma: 0.3,
            shear: 1.0,
            lambda: 1.0,
            spring: 100.0,
            gravity: Vec2::new(0.0, 0.0),
            edge_force: Vec2::new(0.0, 0.0),
            moment: 0.0,
        }
    }
}

/// Refuses the plate's weights out of range, a malformed mesh, and handles that are not there
/// or are not one per moved position.
fn check(
    s: &PlateSettings,
    mesh: &BodyMesh,
    handles: &[u32],
    moved: &[Point],
) -> Result<(), RubberError> {
    mesh.check().map_err(|e| RubberError::Mesh(e.to_string()))?;
    if let Some(h) = handles.iter().find(|&&h| h as usize >= mesh.points.len()) {
        return Err(RubberError::Mesh(format!(
            "handle {h} among {} vertices",
            mesh.points.len()
        )));
    }
    if handles.len() != moved.len() {
        return Err(RubberError::Mesh(format!(
            "{} handles and {} positions",
            handles.len(),
            moved.len()
        )));
    }
    for (what, v, positive) in [
        ("kappa", s.kappa, false),
        ("the shear modulus", s.shear, false),
        ("lambda", s.lambda, false),
        ("the spring K", s.spring, true),
    ] {
        if !(v.is_finite() && v >= 0.0 && (!positive || v > 0.0)) {
            return Err(RubberError::Weight { what, value: v });
        }
    }
    if !(s.sigma.is_finite() && (-1.0..=0.5).contains(&s.sigma)) {
        return Err(RubberError::Range {
            what: "sigma (a Poisson ratio)",
            range: "-1..0.5",
            value: s.sigma,
        });
    }
    if handles.is_empty() {
        return Err(RubberError::NoHandles);
    }
    Ok(())
}

/// The edge force and moment as loads on the boundary vertices of `mesh`, each by its share
/// of the boundary's length, added to `rhs`.
fn add_boundary_loads(mesh: &BodyMesh, mass: &[f64], s: &PlateSettings, rhs: &mut faer::Mat<f64>) {
    let (n, p) = (mesh.points.len(), &mesh.points);
    // Boundary edges (used by one triangle), each sharing its length between its ends.
    let mut share = vec![0.0; n];
    for [a, b] in boundary_edges(&mesh.triangles) {
        let l = p[a as usize].distance(p[b as usize]);
        share[a as usize] += l / 2.0;
        share[b as usize] += l / 2.0;
    }
    let c = mass
        .iter()
        .zip(p)
        .fold(Point::new(0.0, 0.0), |acc, (m, q)| {
            Point::new(acc.x + m * q.x, acc.y + m * q.y)
        });
    let mt: f64 = mass.iter().sum::<f64>().max(1e-300);
    let c = Point::new(c.x / mt, c.y / mt);
    // A moment M as tangential forces f_i = M·perp(r_i)·share_i / Σ share_j |r_j|².
    let inertia: f64 = share
        .iter()
        .zip(p)
        .map(|(w, q)| w * (*q - c).dot(*q - c))
        .sum::<f64>()
        .max(1e-300);
    for i in 0..n {
        if share[i] == 0.0 {
            continue;
        }
        let r = p[i] - c;
        let f = s.edge_force * share[i] + Vec2::new(-r.y, r.x) * (s.moment * share[i] / inertia);
        rhs[(i, 0)] += f.x;
        rhs[(i, 1)] += f.y;
    }
}

/// The lower triangle (row >= column) of the matrix with rows `rows` (entries of one column
/// summed), as triplets.
fn lower_triplets(rows: Vec<Vec<(u32, f64)>>) -> Vec<Triplet<usize, usize, f64>> {
    let mut trips = Vec::new();
    for (i, r) in rows.into_iter().enumerate() {
        let mut r = r;
        r.sort_by_key(|e| e.0);
        let mut last: Option<(u32, f64)> = None;
        for (j, v) in r.into_iter().chain([(u32::MAX, 0.0)]) {
            match last {
                Some((lj, lv)) if lj == j => last = Some((lj, lv + v)),
                Some((lj, lv)) => {
                    if lj as usize >= i {
                        trips.push(Triplet::new(lj as usize, i, lv));
                    }
                    last = Some((j, v));
                }
                None => last = Some((j, v)),
            }
        }
    }
    trips
}

/// The pose of `mesh` under the plate functional with the handle vertices `handles` (at rest at
/// their mesh positions) pulled towards `moved` by springs.
pub fn plate_pose(
    mesh: &BodyMesh,
    handles: &[u32],
    moved: &[Point],
    s: PlateSettings,
) -> Result<Vec<Point>, RubberError> {
    check(&s, mesh, handles, moved)?;
    let n = mesh.points.len();
    let p = &mesh.points;
    let rest_h: Vec<Point> = handles.iter().map(|&h| p[h as usize]).collect();
    let (theta, ca, cb) = rigid_fit(&rest_h, moved);
    let (sn, cs) = theta.sin_cos();
    let ts = |q: Point| {
        let d = q - ca;
        Point::new(cb.x + cs * d.x - sn * d.y, cb.y + sn * d.x + cs * d.y)
    };
    let mut rows: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
    let mass = lumped_mass(p, &mesh.triangles);
    for t in &mesh.triangles {
        let Some((area, g)) = hat_gradients(t.map(|i| p[i as usize])) else {
            continue;
        };
        for (ia, ga) in t.iter().zip(&g) {
            for (ib, gb) in t.iter().zip(&g) {
                let k = area
                    * ((2.0 * s.shear + s.lambda) * (ga.x * gb.x + ga.y * gb.y)
                        + s.lambda * (ga.x * gb.y + ga.y * gb.x));
                rows[*ia as usize].push((*ib, k));
            }
        }
    }
    if s.kappa > 0.0 {
        add_bending(p, &mesh.triangles, s.kappa, s.sigma, &mut rows);
    }
    // Right-hand side: springs, gravity, boundary loads.
    let mut rhs = faer::Mat::<f64>::zeros(n, 2);
    for (&h, &q) in handles.iter().zip(moved) {
        let want = q - ts(p[h as usize]);
        rows[h as usize].push((h, s.spring));
        rhs[(h as usize, 0)] += s.spring * want.x;
        rhs[(h as usize, 1)] += s.spring * want.y;
    }
    for (i, m) in mass.iter().enumerate() {
        rhs[(i, 0)] += m * s.gravity.x;
        rhs[(i, 1)] += m * s.gravity.y;
    }
    if s.edge_force != Vec2::new(0.0, 0.0) || s.moment != 0.0 {
        add_boundary_loads(mesh, &mass, &s, &mut rhs);
    }
    let trips = lower_triplets(rows);
    let llt = Cholesky::new(n, &trips).ok_or(RubberError::Singular)?;
    llt.solve_in_place(rhs.as_mut());
    Ok((0..n)
        .map(|i| {
            let q = ts(p[i]);
            Point::new(q.x + rhs[(i, 0)], q.y + rhs[(i, 1)])
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sheet(handles: &[Point]) -> BodyMesh {
        let sq = vec![
            Point::new(0.0, 0.0),
            Point::new(100.0, 0.0),
            Point::new(100.0, 60.0),
            Point::new(0.0, 60.0),
        ];
        BodyMesh::from_polygons(&[sq], 6.0, handles).unwrap()
    }

    #[test]
    fn a_rigid_motion_of_the_handles_is_that_rigid_motion() {
        let hs = [
            Point::new(10.0, 10.0),
            Point::new(90.0, 20.0),
            Point::new(50.0, 50.0),
        ];
        let m = sheet(&hs);
        let (sn, c) = 0.5f64.sin_cos();
        let motion = |p: Point| Point::new(c * p.x - sn * p.y + 20.0, sn * p.x + c * p.y + 5.0);
        let pose = plate_pose(&m, &m.chosen, &hs.map(motion), PlateSettings::default()).unwrap();
        for (p, q) in m.points.iter().zip(&pose) {
            assert!(motion(*p).distance(*q) < 1e-9, "{p:?} -> {q:?}");
        }
    }

    #[test]
    fn a_strip_bent_one_way_curves_the_other_way_by_sigma() {
        // Anticlastic bending: a long strip whose centre line is held to V = (½ k u², 0), with
        // bending dominant, takes V_vv = −σ V_uu away from its ends (the free long edges carry
        // no moment: V_vv + σ V_uu = 0 there, and the constant Hessian satisfies Δ²V = 0).
        let strip = vec![
            Point::new(0.0, 0.0),
            Point::new(200.0, 0.0),
            Point::new(200.0, 40.0),
            Point::new(0.0, 40.0),
        ];
        let hs: Vec<Point> = (1..40).map(|i| Point::new(5.0 * i as f64, 20.0)).collect();
        let m = BodyMesh::from_polygons(&[strip], 2.5, &hs).unwrap();
        let k = 1e-3;
        let moved: Vec<Point> = hs
            .iter()
            .map(|p| Point::new(p.x + 0.5 * k * (p.x - 100.0).powi(2), p.y))
            .collect();
        let curvature = |sigma: f64| {
            let s = PlateSettings {
                sigma,
                shear: 1e-6,
                lambda: 1e-6,
                spring: 1e4,
                ..Default::default()
            };
            let pose = plate_pose(&m, &m.chosen, &moved, s).unwrap();
            // V_x near u = 100 fitted by a + b v + c v²: V_vv = 2c.
            let mut ata = [[0.0f64; 3]; 3];
            let mut atb = [0.0f64; 3];
            for (p, q) in m.points.iter().zip(&pose) {
                if (p.x - 100.0).abs() < 4.0 {
                    let v = p.y - 20.0;
                    let r = [1.0, v, v * v];
                    for i in 0..3 {
                        for j in 0..3 {
                            ata[i][j] += r[i] * r[j];
                        }
                        atb[i] += r[i] * (q.x - p.x);
                    }
                }
            }
            // Cramer's rule for c.
            let det = |m: [[f64; 3]; 3]| {
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            };
            let mut with_b = ata;
            for i in 0..3 {
                with_b[i][2] = atb[i];
            }
            2.0 * det(with_b) / det(ata)
        };
        for sigma in [-0.5, 0.0, 0.3, 0.45] {
            let got = curvature(sigma);
            assert!(
                (got + sigma * k).abs() <= 0.05 * k * sigma.abs().max(0.1),
                "sigma {sigma}: V_vv {got}, want {}",
                -sigma * k
            );
        }
    }

    #[test]
    fn stiffer_springs_bring_the_handles_closer_and_gravity_sags() {
        let hs = [
            Point::new(5.0, 30.0),
            Point::new(95.0, 30.0),
            Point::new(50.0, 5.0),
        ];
        let m = sheet(&hs);
        let moved = [hs[0], hs[1], Point::new(50.0, -15.0)];
        let miss = |k: f64| {
            let s = PlateSettings {
                spring: k,
                ..Default::default()
            };
            let pose = plate_pose(&m, &m.chosen, &moved, s).unwrap();
            pose[m.chosen[2] as usize].distance(moved[2])
        };
        let (soft, hard) = (miss(1.0), miss(1000.0));
        assert!(hard < soft && hard < 1.0, "{soft} {hard}");
        let corner = m
            .points
            .iter()
            .position(|p| p.x == 0.0 && p.y == 60.0)
            .unwrap();
        let sag = |g: f64| {
            let s = PlateSettings {
                gravity: Vec2::new(0.0, g),
                ..Default::default()
            };
            plate_pose(&m, &m.chosen, &hs, s).unwrap()[corner].y - 60.0
        };
        assert!(sag(0.0).abs() < 1e-9 && sag(0.01) > 0.0 && sag(0.02) > sag(0.01));
        assert!(plate_pose(
            &m,
            &m.chosen,
            &hs,
            PlateSettings {
                spring: 0.0,
                ..Default::default()
            }
        )
        .is_err());
    }
}
