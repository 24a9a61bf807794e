//! Elastic dynamics at the default settings (the theory tests' settings): one frame of a body
//! of 10 000 triangles at 30 fps on one thread and on two, a stack of 20 bodies of 500
//! triangles, the static equilibrium of 10 000 triangles, and rapier2d stepping the same stack
//! as rigid boxes in the same run.
//!
//! `cargo bench --bench physics`; each figure is printed with the solver's work per frame.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use warpmorph_core::geom::Point;
use warpmorph_core::physics::{BodyMesh, Material, Pin, Sim, SimSettings};

fn far() -> (Point, Point) {
    (Point::new(-1e7, -1e7), Point::new(1e7, 1e7))
}

/// A rectangle meshed into about `triangles` triangles.
fn block(x: f64, y: f64, w: f64, h: f64, triangles: usize) -> BodyMesh {
    let poly = vec![vec![
        Point::new(x, y),
        Point::new(x + w, y),
        Point::new(x + w, y + h),
        Point::new(x, y + h),
    ]];
    // A triangle of the refinement covers about 0.5 size² on average.
    let mut size = (w * h / (0.5 * triangles as f64)).sqrt();
    loop {
        let m = BodyMesh::from_polygons(&poly, size, &[]).unwrap();
        let n = m.triangles.len() as f64;
        if (n / triangles as f64 - 1.0).abs() < 0.03 {
            return m;
        }
        size *= (n / triangles as f64).sqrt();
    }
}

/// A cloth of 10 000 triangles, 2 m x 2 m at 500 px/m, hung by its top corners.
fn cloth() -> Sim {
    let mesh = block(0.0, 0.0, 1000.0, 1000.0, 10_000);
    let settings = SimSettings {
        material: Material::preset("cloth").unwrap(),
        px_per_metre: 500.0,
        gravity: warpmorph_core::geom::Vec2::new(0.0, 9.81 * 500.0),
        ..SimSettings::default()
    };
    let pins = [
        Pin::Point(Point::new(0.0, 0.0)),
        Pin::Point(Point::new(1000.0, 0.0)),
    ];
    Sim::from_mesh(&mesh, vec![0; mesh.points.len()], &pins, settings, far()).unwrap()
}

/// Twenty rubber boxes of 500 triangles, 40 px (0.4 m) wide, in four columns of five on the
/// ground, each 2 px above the one below.
fn stack() -> Sim {
    let mut all = BodyMesh {
        points: Vec::new(),
        triangles: Vec::new(),
        chosen: Vec::new(),
    };
    let mut body = Vec::new();
    for b in 0..20u32 {
        let (col, row) = (b % 4, b / 4);
        let m = block(
            col as f64 * 60.0,
            400.0 - 42.0 * (row as f64 + 1.0),
            40.0,
            40.0,
            500,
        );
        let base = all.points.len() as u32;
        all.points.extend(&m.points);
        all.triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
        body.extend(std::iter::repeat_n(b, m.points.len()));
    }
    let settings = SimSettings {
        ground: Some(400.0),
        ..SimSettings::default()
    };
    Sim::from_mesh(&all, body, &[], settings, far()).unwrap()
}

/// A strip of 10 000 triangles, 1000 x 100 px at 1000 px/m, clamped over its left end.
fn cantilever() -> Sim {
    let mesh = block(0.0, 0.0, 1000.0, 100.0, 10_000);
    let settings = SimSettings {
        material: Material {
            young: 2e8,
            ..Material::preset("rubber").unwrap()
        },
        px_per_metre: 1000.0,
        gravity: warpmorph_core::geom::Vec2::new(0.0, 9810.0),
        ..SimSettings::default()
    };
    let clamp = Pin::Rect {
        min: Point::new(-1.0, -1.0),
        max: Point::new(1e-9, 101.0),
    };
    Sim::from_mesh(&mesh, vec![0; mesh.points.len()], &[clamp], settings, far()).unwrap()
}

fn report(name: &str, sim: &Sim) {
    let s = sim.stats();
    eprintln!(
        "{name}: {} nodes, {} substeps, last frame {} iterations / {} evaluations, residual {:.2e} m/s² ({})",
        sim.positions().len(),
        s.substeps,
        s.iterations,
        s.evaluations,
        s.residual,
        if s.converged { "converged" } else { "NOT converged" }
    );
}

fn physics(c: &mut Criterion) {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    let mut g = c.benchmark_group("elastic");
    g.sample_size(10).measurement_time(Duration::from_secs(6));
    for (label, threads) in [("1t", &one), ("2t", &two)] {
        let mut sim = threads.install(cloth);
        for _ in 0..5 {
            threads.install(|| sim.step().unwrap());
        }
        g.bench_function(format!("cloth_10k_frame_{label}"), |b| {
            b.iter(|| threads.install(|| sim.step().unwrap()))
        });
        report(&format!("cloth {label}"), &sim);
    }
    let mut sim = one.install(stack);
    for _ in 0..30 {
        one.install(|| sim.step().unwrap());
    }
    g.bench_function("stack_20x500_frame_1t", |b| {
        b.iter(|| one.install(|| sim.step().unwrap()))
    });
    report("stack", &sim);
    let sim = one.install(cantilever);
    g.bench_function("static_10k_1t", |b| {
        b.iter(|| one.install(|| sim.clone().settle().unwrap()))
    });
    rapier(&mut g);
    g.finish();
}

/// The same stack as rigid boxes in rapier2d: one 30 fps frame is two of its 1/60 s steps.
fn rapier(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    use rapier2d::prelude::*;
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let ground = ColliderBuilder::cuboid(10.0, 0.1)
        .translation(vector![1.0, -0.1])
        .build();
    colliders.insert(ground);
    for b in 0..20 {
        let (col, row) = (b % 4, b / 4);
        let body = RigidBodyBuilder::dynamic()
            .translation(vector![col as f32 * 0.6 + 0.2, 0.42 * row as f32 + 0.22])
            .build();
        let h = bodies.insert(body);
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.2, 0.2).friction(0.5).build(),
            h,
            &mut bodies,
        );
    }
    let mut pipeline = PhysicsPipeline::new();
    let params = IntegrationParameters::default();
    let mut islands = IslandManager::new();
    let mut broad = DefaultBroadPhase::new();
    let mut narrow = NarrowPhase::new();
    let mut impulses = ImpulseJointSet::new();
    let mut multibody = MultibodyJointSet::new();
    let mut ccd = CCDSolver::new();
    let gravity = vector![0.0, -9.81];
    let mut step = || {
        pipeline.step(
            &gravity,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut impulses,
            &mut multibody,
            &mut ccd,
            None,
            &(),
            &(),
        )
    };
    for _ in 0..60 {
        step();
    }
    g.bench_function("rapier2d_stack_20_frame", |b| {
        b.iter(|| {
            step();
            step();
        })
    });
}

criterion_group!(benches, physics);
criterion_main!(benches);
