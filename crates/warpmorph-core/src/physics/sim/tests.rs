//! The simulation against beam theory, 1D elasticity and conservation laws.

use super::*;
use crate::physics::BodyMesh;

fn rect(x0: f64, y0: f64, w: f64, h: f64) -> Vec<Point> {
    vec![
        Point::new(x0, y0),
        Point::new(x0 + w, y0),
        Point::new(x0 + w, y0 + h),
        Point::new(x0, y0 + h),
    ]
}

fn far() -> (Point, Point) {
    (Point::new(-1e6, -1e6), Point::new(1e6, 1e6))
}

fn one_body(polys: &[Vec<Point>], size: f64, pins: &[Pin], settings: SimSettings) -> Sim {
    let mesh = BodyMesh::from_polygons(polys, size, &[]).unwrap();
    let body = vec![0; mesh.points.len()];
    Sim::from_mesh(&mesh, body, pins, settings, far()).unwrap()
}

/// The cantilever of the theory tests: 200 x 20 px at 1000 px/m (0.2 m x 2 cm), its whole left
/// end clamped.
fn cantilever(size: f64, poisson: f64, settings: SimSettings) -> Sim {
    let settings = SimSettings {
        material: Material {
            young: 2e7,
            poisson,
            density: 1100.0,
            thickness: 0.01,
        },
        px_per_metre: 1000.0,
        gravity: Vec2::new(0.0, 9810.0),
        ..settings
    };
    let clamp = Pin::Rect {
        min: Point::new(-1.0, -1.0),
        max: Point::new(1e-9, 21.0),
    };
    one_body(&[rect(0.0, 0.0, 200.0, 20.0)], size, &[clamp], settings)
}

/// Timoshenko's tip deflection of that cantilever under its weight, pixels.
fn timoshenko(poisson: f64) -> f64 {
    let (e, rho, t, h, l, g) = (2e7, 1100.0, 0.01, 0.02, 0.2f64, 9.81);
    let (a, i) = (t * h, t * h * h * h / 12.0);
    let q = rho * g * a;
    let shear = e / (2.0 * (1.0 + poisson));
    let kappa = 10.0 * (1.0 + poisson) / (12.0 + 11.0 * poisson);
    1000.0 * (q * l.powi(4) / (8.0 * e * i) + q * l * l / (2.0 * kappa * shear * a))
}

/// The mean downward displacement of the nodes of the free end (pixels).
fn tip(sim: &Sim) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    for (p, r) in sim.positions().iter().zip(sim.rest()) {
        if r.x > 200.0 - 1e-9 {
            sum += p.y - r.y;
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn a_clamped_cantilever_sags_as_timoshenko_says_at_any_mesh_size() {
    for poisson in [0.0, 0.3] {
        let want = timoshenko(poisson);
        let mut got = Vec::new();
        for size in [4.0, 2.0] {
            let mut sim = cantilever(size, poisson, SimSettings::default());
            sim.settle().unwrap();
            let d = tip(&sim);
            eprintln!("static tip ν {poisson}, mesh {size}: {d:.4} px, Timoshenko {want:.4} px");
            assert!(
                (d - want).abs() < 0.03 * want,
                "ν {poisson}, mesh {size}: {d} px, theory {want}"
            );
            got.push(d);
        }
        let change = (got[1] - got[0]).abs() / got[1];
        assert!(change < 0.02, "ν {poisson}: {got:?} changes by {change}");
    }
}

#[test]
fn the_settled_dynamic_sag_is_the_static_one_and_does_not_depend_on_the_step() {
    // Damped so that it settles within the run (ζ ≈ 0.5 at its 11 Hz), no stiffness damping.
    let settings = SimSettings {
        damping: 70.0,
        damping_stiffness: 0.0,
        ..SimSettings::default()
    };
    let mut fixed = cantilever(4.0, 0.3, settings);
    fixed.settle().unwrap();
    let want = tip(&fixed);
    let mut got = Vec::new();
    for doubled in [false, true] {
        let mut sim = cantilever(4.0, 0.3, settings);
        if doubled {
            let twice = sim.substeps() * 2;
            sim = cantilever(
                4.0,
                0.3,
                SimSettings {
                    substeps: Some(twice),
                    ..settings
                },
            );
        }
        for _ in 0..45 {
            sim.step().unwrap();
            assert!(sim.stats().converged, "{:?}", sim.stats());
        }
        got.push(tip(&sim));
    }
    eprintln!("settled tip {got:?} px (default and doubled substeps), static {want:.4} px");
    for d in &got {
        assert!(
            (d - want).abs() < 0.01 * want,
            "settled {d} px, static {want}"
        );
    }
    assert!((got[0] - got[1]).abs() < 0.01 * want, "{got:?}");
}

#[test]
fn the_cantilever_swings_at_its_euler_bernoulli_frequency_without_losing_amplitude() {
    let settings = SimSettings {
        damping: 0.0,
        damping_stiffness: 0.0,
        ..SimSettings::default()
    };
    let mut sim = cantilever(4.0, 0.3, settings);
    sim.settle().unwrap();
    sim.set_gravity(Vec2::new(0.0, 0.0));
    let h = sim.h;
    let mut samples = vec![tip(&sim)];
    for _ in 0..(1.2 * sim.settings.fps) as usize * sim.substeps() {
        sim.advance(0, &mut SolveStats::default());
        sim.update_pixels().unwrap();
        samples.push(tip(&sim));
    }
    // Upward zero crossings, interpolated.
    let crossings: Vec<f64> = (1..samples.len())
        .filter(|&k| samples[k - 1] > 0.0 && samples[k] <= 0.0)
        .map(|k| (k as f64 - 1.0 + samples[k - 1] / (samples[k - 1] - samples[k])) * h)
        .collect();
    assert!(crossings.len() >= 11, "{} crossings", crossings.len());
    let period = (crossings[10] - crossings[0]) / 10.0;
    let (e, rho, hh, l) = (2e7f64, 1100.0, 0.02f64, 0.2f64);
    let f1 = 1.875f64.powi(2) / (2.0 * std::f64::consts::PI * l * l)
        * (e * hh * hh / (12.0 * rho)).sqrt();
    let f = 1.0 / period;
    eprintln!("frequency {f:.4} Hz, Euler-Bernoulli {f1:.4} Hz");
    assert!(
        (f - f1).abs() < 0.03 * f1,
        "{f} Hz, Euler-Bernoulli {f1} Hz"
    );
    // The amplitude of the first period against the tenth.
    let per = (period / h).round() as usize;
    let peak = |k: usize| {
        samples[k * per..(k + 1) * per]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()))
    };
    let (first, tenth) = (peak(0), peak(9));
    eprintln!("amplitude {first:.4} px in the first period, {tenth:.4} px in the tenth");
    assert!(tenth > 0.95 * first, "amplitude {first} then {tenth}");
}

/// The extension of a bar hanging under its weight in 1D, the energy's own uniaxial stress:
/// ∫₀ᴸ (λ(X) − 1) dX with P(λ) = ρ t g (L − X), the lateral stretch free of stress.
fn hanging_1d(m: &Material, g: f64, l: f64) -> f64 {
    let e = m.energy_constants();
    let stress = |s: f64| {
        let lat = e.lam * e.alpha * s / (e.mu + e.lam * s * s);
        e.mu * s + e.lam * (s * lat - e.alpha) * lat
    };
    let stretch = |p: f64| {
        let (mut lo, mut hi) = (1.0, 10.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if stress(mid) < p {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let n = 2000;
    (0..n)
        .map(|k| {
            let x = (k as f64 + 0.5) / n as f64 * l;
            (stretch(m.density * m.thickness * g * (l - x)) - 1.0) * l / n as f64
        })
        .sum()
}

#[test]
fn a_hanging_strip_stretches_as_one_dimensional_elasticity_says() {
    for (material, small) in [("rubber", true), ("gel", false)] {
        let m = Material::preset(material).unwrap();
        let settings = SimSettings {
            material: m,
            px_per_metre: 1000.0,
            gravity: Vec2::new(0.0, 9810.0),
            ..SimSettings::default()
        };
        let clamp = Pin::Rect {
            min: Point::new(-1.0, -1.0),
            max: Point::new(21.0, 1e-9),
        };
        let mut sim = one_body(&[rect(0.0, 0.0, 20.0, 400.0)], 4.0, &[clamp], settings);
        sim.settle().unwrap();
        let bottom: Vec<f64> = sim
            .positions()
            .iter()
            .zip(sim.rest())
            .filter(|(_, r)| r.y > 400.0 - 1e-9)
            .map(|(p, r)| p.y - r.y)
            .collect();
        let got = bottom.iter().sum::<f64>() / bottom.len() as f64;
        let (l, g) = (0.4, 9.81);
        let want = if small {
            let strain = m.density * g * l / m.young;
            assert!(strain < 0.01, "{strain}");
            1000.0 * m.density * g * l * l / (2.0 * m.young)
        } else {
            1000.0 * hanging_1d(&m, g, l)
        };
        eprintln!("hanging {material}: {got:.4} px, theory {want:.4} px");
        assert!(
            (got - want).abs() < 0.02 * want,
            "{material}: {got} px, theory {want}"
        );
    }
}

fn polygon_area(p: &[Point], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| p[i as usize]);
            (b - a).cross(c - a) / 2.0
        })
        .sum()
}

fn disc(cx: f64, cy: f64, r: f64) -> Vec<Point> {
    (0..96)
        .map(|k| {
            let a = k as f64 / 96.0 * std::f64::consts::TAU;
            Point::new(cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

#[test]
fn a_soft_ball_squashes_and_recovers_keeping_its_area() {
    // A 60 px disc of rubber at 1000 px/m dropped 100 px onto the ground: it lands in the
    // fifth frame (t = √(2h/g) = 0.143 s), squashes, bounces and settles.
    let settings = SimSettings {
        px_per_metre: 1000.0,
        gravity: Vec2::new(0.0, 9810.0),
        ground: Some(190.0),
        ..SimSettings::default()
    };
    // The command line's default mesh for a body of this area (1000 vertices).
    let default = (std::f64::consts::PI * 900.0 / 1000.0).sqrt();
    for size in [default, default / 2.0, default * 2.0] {
        let mut sim = one_body(&[disc(100.0, 60.0, 30.0)], size, &[], settings);
        let rest = polygon_area(sim.rest(), sim.triangles());
        let mut lowest = 0.0f64;
        let (mut least, mut most) = (f64::MAX, 0.0f64);
        for frame in 1..=20 {
            sim.step().unwrap();
            let area = polygon_area(sim.positions(), sim.triangles());
            least = least.min(area / rest);
            most = most.max(area / rest);
            assert!(
                (area - rest).abs() < 0.05 * rest,
                "mesh {size}, frame {frame}: area {area} of {rest}"
            );
            lowest = lowest.max(sim.positions().iter().map(|p| p.y).fold(0.0, f64::max));
        }
        eprintln!("ball mesh {size:.3}: area from {least:.5} to {most:.5} of rest");
        assert!(lowest > 189.0 && lowest < 191.0, "it lands: {lowest}");
        // At rest on the ground, round again: its top is a diameter above the ground.
        let top = sim.positions().iter().map(|p| p.y).fold(f64::MAX, f64::min);
        assert!((190.0 - top - 60.0).abs() < 1.0, "top {top}");
    }
}

#[test]
fn with_no_damping_and_no_contact_energy_is_kept_for_ten_seconds() {
    // A rubber strip pinned at one end swings down from the horizontal.
    let settings = SimSettings {
        damping: 0.0,
        damping_stiffness: 0.0,
        ..SimSettings::default()
    };
    let mut sim = one_body(
        &[rect(0.0, 0.0, 120.0, 12.0)],
        3.0,
        &[Pin::Point(Point::new(0.0, 6.0))],
        settings,
    );
    let e0 = sim.energy();
    let (mut low, mut high, mut kinetic) = (e0, e0, 0.0f64);
    for _ in 0..300 {
        sim.step().unwrap();
        let e = sim.energy();
        low = low.min(e);
        high = high.max(e);
        let k: f64 = sim
            .velocities()
            .iter()
            .zip(&sim.fem.mass)
            .map(|(v, m)| 0.5 * m * v.dot(*v) / 1e4)
            .sum();
        kinetic = kinetic.max(k);
    }
    assert!(kinetic > 0.0);
    eprintln!("energy from {low} to {high} J; kinetic up to {kinetic} J");
    assert!(
        high - low < 0.01 * kinetic,
        "energy from {low} to {high} J; kinetic up to {kinetic} J"
    );
}

#[test]
fn every_bad_parameter_is_refused() {
    let base = SimSettings::default();
    let with = |f: &dyn Fn(&mut SimSettings)| {
        let mut s = base;
        f(&mut s);
        s.check().unwrap_err().to_string()
    };
    assert!(with(&|s| s.material.poisson = 0.5).contains("--poisson"));
    assert!(with(&|s| s.material.young = 0.0).contains("--young"));
    assert!(with(&|s| s.material.young = f64::NAN).contains("--young"));
    assert!(with(&|s| s.material.density = -1.0).contains("--density"));
    assert!(with(&|s| s.material.thickness = 0.0).contains("--thickness"));
    assert!(with(&|s| s.px_per_metre = 0.0).contains("--px-per-metre"));
    assert!(with(&|s| s.damping = f64::NAN).contains("--damping"));
    assert!(with(&|s| s.substeps = Some(0)).contains("--substeps"));
    let mesh = BodyMesh::from_polygons(&[rect(0.0, 0.0, 40.0, 10.0)], 4.0, &[]).unwrap();
    let body = vec![0; mesh.points.len()];
    let far_pin = [Pin::Point(Point::new(500.0, 500.0))];
    let e = Sim::from_mesh(&mesh, body.clone(), &far_pin, base, far()).unwrap_err();
    assert!(
        e.to_string().contains("no vertex of the body within"),
        "{e}"
    );
    let empty = [Pin::Rect {
        min: Point::new(100.0, 100.0),
        max: Point::new(110.0, 110.0),
    }];
    let e = Sim::from_mesh(&mesh, body.clone(), &empty, base, far()).unwrap_err();
    assert!(e.to_string().contains("no node of the body inside"), "{e}");
    let mut free = Sim::from_mesh(&mesh, body, &[], base, far()).unwrap();
    assert!(matches!(free.settle(), Err(SimError::Unheld { body: 0 })));
}

#[test]
fn runs_are_the_same_bytes_on_one_thread_or_two_and_restore_exactly() {
    let settings = SimSettings {
        ground: Some(60.0),
        plastic: Some(0.05),
        ..SimSettings::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let polys = [rect(0.0, 0.0, 30.0, 30.0), rect(5.0, -40.0, 20.0, 20.0)];
            let mesh = BodyMesh::from_polygons(&polys[..1], 3.0, &[]).unwrap();
            let top = BodyMesh::from_polygons(&polys[1..], 3.0, &[]).unwrap();
            let mut all = mesh.clone();
            let base = all.points.len() as u32;
            all.points.extend(&top.points);
            all.triangles
                .extend(top.triangles.iter().map(|t| t.map(|i| i + base)));
            let mut body = vec![0; mesh.points.len()];
            body.extend(std::iter::repeat_n(1, top.points.len()));
            let mut sim = Sim::from_mesh(&all, body, &[], settings, far()).unwrap();
            let mut snaps = Vec::new();
            for _ in 0..20 {
                sim.step().unwrap();
                snaps.push(sim.snapshot());
            }
            (sim, snaps)
        })
    };
    let (one, a) = run(1);
    let (_, b) = run(2);
    assert!(a == b, "the threads change the states");
    let mut again = one.clone();
    assert!(again.restore(&a[9]));
    assert_eq!(again.frame(), 10);
    for _ in 0..10 {
        again.step().unwrap();
    }
    assert!(
        again.snapshot() == a[19],
        "a restored run goes on the same way"
    );
    assert!(
        !again.restore(&a[9][..a[9].len() - 1]),
        "a truncated checkpoint is refused"
    );
}
