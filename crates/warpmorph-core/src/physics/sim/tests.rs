//! Tests of [`super`].

use super::*;

fn far() -> (Point, Point) {
    (Point::new(-1e6, -1e6), Point::new(1e6, 1e6))
}

/// A vertical chain of `n` springs, pinned at the top.
fn chain(n: usize, m: f64, k: f64, settings: SimSettings) -> Sim {
    chain_of(n, m, k, settings, false)
}

fn chain_of(n: usize, m: f64, k: f64, settings: SimSettings, plastic: bool) -> Sim {
    let x = (0..=n).map(|i| Point::new(0.0, 10.0 * i as f64)).collect();
    let mut mass = vec![m; n + 1];
    mass[0] = 0.0;
    let links = (0..n)
        .map(|i| Link {
            i: i as u32,
            j: i as u32 + 1,
            rest: 10.0,
            compliance: 1.0 / k,
            plastic,
        })
        .collect();
    Sim::new(x, mass, vec![0; n + 1], links, settings, far()).unwrap()
}

#[test]
fn a_hanging_chain_settles_at_the_static_extension() {
    // Spring i (from the top) carries the n - i masses below it: extension (n - i)·m·g / k.
    let (n, m, k, g) = (8, 2.0, 500.0, 98.0);
    let settings = SimSettings {
        gravity: Vec2::new(0.0, g),
        damping: 4.0,
        substeps: 20,
        ..SimSettings::default()
    };
    let mut sim = chain(n, m, k, settings);
    for _ in 0..600 {
        sim.step().unwrap();
    }
    let want: f64 = (0..n).map(|i| (n - i) as f64 * m * g / k).sum();
    let got = sim.x[n].y - 10.0 * n as f64;
    assert!(
        (got - want).abs() < 0.01 * want,
        "extension {got}, analytic {want}"
    );
    assert_eq!(sim.x[0], Point::new(0.0, 0.0), "the pin never moves");
}

#[test]
fn without_damping_or_contact_energy_is_kept() {
    // A chain swinging from its pin, started sideways.
    let settings = SimSettings {
        gravity: Vec2::new(0.0, 98.0),
        damping: 0.0,
        substeps: 100,
        fps: 100.0,
        ..SimSettings::default()
    };
    let mut sim = chain(4, 1.0, 2e3, settings);
    for (i, p) in sim.x.iter_mut().enumerate() {
        *p = Point::new(10.0 * i as f64, 0.0);
    }
    let e0 = sim.energy();
    let scale = sim.mass.iter().sum::<f64>() * 98.0 * 40.0;
    // 100 frames of 100 substeps: 10 000 steps of 0.1 ms (XPBD loses energy in O(h)).
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let drift = (sim.energy() - e0).abs() / scale;
    assert!(
        drift < 0.01,
        "energy drift {drift} of m·g·length over 10 000 steps"
    );
}

#[test]
fn a_point_falling_between_far_apart_vertices_rests_on_the_edge() {
    // A platform (pinned) with a long top edge, and a small triangle falling tip first onto
    // the middle of it: the tip is 20 from the edge's ends, far more than the vertex-vertex
    // contact distance 2r = 4, so only the vertex-edge contact holds it.
    let platform = BodyMesh::from_polygons(
        &[vec![
            Point::new(0.0, 100.0),
            Point::new(40.0, 100.0),
            Point::new(40.0, 120.0),
            Point::new(0.0, 120.0),
        ]],
        200.0,
        &[],
    )
    .unwrap();
    assert!(platform.points.len() == 4, "{:?}", platform.points);
    let drop = [
        Point::new(20.0, 90.0),
        Point::new(26.0, 80.0),
        Point::new(14.0, 80.0),
    ];
    let tri = BodyMesh::from_polygons(&[drop.to_vec()], 200.0, &[]).unwrap();
    let mut mesh = platform.clone();
    let base = mesh.points.len() as u32;
    mesh.points.extend(&tri.points);
    mesh.triangles
        .extend(tri.triangles.iter().map(|t| t.map(|v| v + base)));
    let body: Vec<u32> = (0..mesh.points.len())
        .map(|v| (v as u32 >= base) as u32)
        .collect();
    let pins: Vec<u32> = (0..base).collect();
    let tip = base as usize + tri.points.iter().position(|p| *p == drop[0]).unwrap();
    let settings = SimSettings {
        radius: 2.0,
        damping: 2.0,
        ..SimSettings::default()
    };
    let mut sim = Sim::from_mesh(&mesh, body, &pins, settings, far()).unwrap();
    let mut lowest = f64::NEG_INFINITY;
    for _ in 0..45 {
        sim.step().unwrap();
        for v in base as usize..mesh.points.len() {
            lowest = lowest.max(sim.x[v].y);
        }
    }
    // It has landed on the edge (y = 100), at the contact radius (balanced on its tip, it
    // tips over), and no vertex of it ever went through.
    assert!(sim.x[tip].y > 97.0, "{:?}", sim.x[tip]);
    assert!(
        lowest <= 98.0 + 1e-9,
        "a vertex went through the edge: {lowest}"
    );
}

#[test]
fn a_cantilever_sags_more_under_more_gravity_and_less_when_stiffer() {
    let bar = vec![
        Point::new(0.0, 0.0),
        Point::new(200.0, 0.0),
        Point::new(200.0, 20.0),
        Point::new(0.0, 20.0),
    ];
    let mesh = BodyMesh::from_polygons(&[bar], 5.0, &[]).unwrap();
    let pins: Vec<u32> = (0..mesh.points.len() as u32)
        .filter(|&i| mesh.points[i as usize].x == 0.0)
        .collect();
    let tip = mesh
        .points
        .iter()
        .position(|p| p.x == 200.0 && p.y == 20.0)
        .unwrap();
    let sag = |g: f64, k: f64| {
        let settings = SimSettings {
            gravity: Vec2::new(0.0, g),
            stiffness: k,
            bend_stiffness: k,
            damping: 5.0,
            ..SimSettings::default()
        };
        let mut sim =
            Sim::from_mesh(&mesh, vec![0; mesh.points.len()], &pins, settings, far()).unwrap();
        for _ in 0..60 {
            sim.step().unwrap();
        }
        for &p in &pins {
            assert_eq!(sim.x[p as usize], mesh.points[p as usize]);
        }
        sim.x[tip].y - 20.0
    };
    let by_gravity: Vec<f64> = [50.0, 100.0, 200.0].iter().map(|&g| sag(g, 1e6)).collect();
    eprintln!("sag by gravity {by_gravity:?}");
    assert!(by_gravity.windows(2).all(|w| w[0] < w[1]), "{by_gravity:?}");
    let by_stiffness: Vec<f64> = [2.5e5, 1e6, 4e6].iter().map(|&k| sag(100.0, k)).collect();
    eprintln!("sag by stiffness {by_stiffness:?}");
    assert!(
        by_stiffness.windows(2).all(|w| w[0] > w[1]),
        "{by_stiffness:?}"
    );
    assert!(by_gravity[0] > 0.0);
}

#[test]
fn plasticity_keeps_a_stretch_and_bad_settings_are_refused() {
    let settings = SimSettings {
        gravity: Vec2::new(0.0, 98.0),
        plastic: Some(0.05),
        damping: 2.0,
        ..SimSettings::default()
    };
    let mut sim = chain_of(3, 5.0, 50.0, settings, true);
    for _ in 0..60 {
        sim.step().unwrap();
    }
    assert!(
        sim.links.iter().any(|l| l.rest > 10.5),
        "no plastic stretch"
    );
    for bad in [
        SimSettings {
            density: 0.0,
            ..SimSettings::default()
        },
        SimSettings {
            stiffness: -1.0,
            ..SimSettings::default()
        },
        SimSettings {
            substeps: 0,
            ..SimSettings::default()
        },
        SimSettings {
            gravity: Vec2::new(f64::NAN, 0.0),
            ..SimSettings::default()
        },
    ] {
        assert!(bad.check().is_err(), "{bad:?}");
    }
}

#[test]
fn a_run_that_blows_up_stops_with_its_frame() {
    let settings = SimSettings {
        gravity: Vec2::new(0.0, 1e9),
        ..SimSettings::default()
    };
    let x = vec![Point::new(0.0, 0.0)];
    let mut sim = Sim::new(
        x,
        vec![1.0],
        vec![0],
        vec![],
        settings,
        (Point::new(-100.0, -100.0), Point::new(100.0, 100.0)),
    )
    .unwrap();
    assert!(matches!(sim.step(), Err(SimError::BlowUp { frame: 1, .. })));
}
