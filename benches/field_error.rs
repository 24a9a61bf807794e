//! Position error of the drawn TPS / MLS fields against the exact map at every pixel: the
//! default dense drawing (bicubic lattice, exact where it errs) on the sample morph's midpoint
//! at 512² and 1024² and on 70 random points at 1024²; and, at 512², the meshes (the quadtree
//! `Map::plan` gives and regular steps), also measured on their triangles (edge midpoints and
//! centroids):
//! `cargo bench --bench field_error` (a measurement, not a timing). Then the same for the
//! feature-line field (the sample lines' midpoint, and 20 random lines at 1024²), and the table
//! that chose the line weights' defaults.
#[path = "support/fields.rs"]
mod fields;

use warpmorph_core::geom::Point;
use warpmorph_core::map::DenseMap;
use warpmorph_core::map::{interpolation_error, pixel_errors};
use warpmorph_core::mesh::border_points;
use warpmorph_core::records::lines::{LineFile, Segment};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::warp::adaptive::{adaptive_plans, Field, FIELD_TOLERANCE};
use warpmorph_core::warp::cubic::CubicField;
use warpmorph_core::warp::lines::{line_plans, lines_at, LineField, LineParams};
use warpmorph_core::warp::mls::MlsKind;
use warpmorph_core::warp::scattered::{field_plan, Scattered, ScatteredMap};
use warpmorph_io::ReadRecord;

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let read = |n: &str| {
        let mut p = PointFile::read(&root.join(n)).unwrap().points;
        p.extend(border_points(512, 512));
        p
    };
    let (a, b) = (read("astronaut.txt"), read("cat.txt"));
    let mid: Vec<Point> = a.iter().zip(&b).map(|(p, q)| p.midpoint(*q)).collect();
    let methods = [
        Scattered::Tps { smooth: 0.0 },
        Scattered::Mls {
            kind: MlsKind::Rigid,
            alpha: 1.0,
        },
    ];
    for m in methods {
        let exact = ScatteredMap::fit(m, &mid, &a).unwrap();
        println!("{m} {}", dense_error(m, &exact, (512, 512)));
        for step in [0usize, 1, 2, 4, 8, 16] {
            // Step 0: the quadtree mesh within FIELD_TOLERANCE (what `Map::plan` gives).
            let plan = if step == 0 {
                adaptive_plans(&[&exact], &mid, (512, 512), FIELD_TOLERANCE).remove(0)
            } else {
                field_plan(&exact, (512, 512), step)
            };
            let mesh_max = interpolation_error(plan.dst(), plan.src(), plan.triangles(), |p| {
                Some(exact.eval(p))
            });
            // Every pixel: the drawn position (linear in its triangle) against the exact one.
            let mut e: Vec<f64> =
                pixel_errors((512, 512), plan.dst(), plan.src(), plan.triangles(), |p| {
                    exact.eval(p)
                })
                .into_iter()
                .flatten()
                .collect();
            e.sort_by(f64::total_cmp);
            println!(
                "{m} {}: {} nodes, mesh bound {mesh_max:.3} px; pixels max {:.3}, 99.9% {:.3}, 99% {:.3}, mean {:.4}",
                if step == 0 { "quadtree".to_string() } else { format!("step {step:2}") },
                plan.dst().len(),
                e[e.len() - 1],
                e[e.len() * 999 / 1000],
                e[e.len() * 99 / 100],
                e.iter().sum::<f64>() / e.len() as f64
            );
        }
    }
    // At 1024²: the sample midpoint and 70 random points moved up to ±15 px (the benches'
    // fields), drawn dense (the default).
    let read1k = |n: &str| {
        let mut f = PointFile::read(&root.join(n)).unwrap();
        f.rescale((512, 512), (1024, 1024));
        let mut p = f.points;
        p.extend(border_points(1024, 1024));
        p
    };
    let (a1, b1) = (read1k("astronaut.txt"), read1k("cat.txt"));
    let mid1: Vec<Point> = a1.iter().zip(&b1).map(|(p, q)| p.midpoint(*q)).collect();
    let (from, to) = fields::random_70(1024, &mut fields::Lcg::new(99));
    for m in methods {
        let sample = ScatteredMap::fit(m, &mid1, &a1).unwrap();
        println!(
            "{m} sample midpoint 1024² {}",
            dense_error(m, &sample, (1024, 1024))
        );
        let random = ScatteredMap::fit(m, &to, &from).unwrap();
        println!(
            "{m} 70 random points 1024² {}",
            dense_error(m, &random, (1024, 1024))
        );
    }
    lines(&root);
}

/// The per-pixel error of the dense drawing (the default for TPS and MLS) against the exact
/// field: max, 99.9 %, mean, and the share of pixels evaluated exactly.
fn dense_error(m: Scattered, exact: &ScatteredMap, (w, h): (usize, usize)) -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    struct Counted<'a>(&'a ScatteredMap, AtomicUsize);
    impl Field for Counted<'_> {
        fn eval(&self, p: Point) -> Point {
            self.1.fetch_add(1, Ordering::Relaxed);
            self.0.eval(p)
        }
    }
    let counted = Counted(exact, AtomicUsize::new(0));
    let f = CubicField::new(&counted, (w as u32, h as u32), m.dense_step());
    let lattice = counted.1.load(Ordering::Relaxed);
    let (mut xs, mut ys) = (vec![0.0f32; w * h], vec![0.0f32; w * h]);
    f.fill_rows(w, 0, h, &mut xs, &mut ys);
    let exact_px = counted.1.load(Ordering::Relaxed) - lattice;
    let mut e: Vec<f64> = (0..w * h)
        .map(|i| {
            let p = exact.eval(Point::new((i % w) as f64, (i / w) as f64));
            p.distance(Point::new(xs[i] as f64, ys[i] as f64))
        })
        .collect();
    e.sort_by(f64::total_cmp);
    format!(
        "dense: {lattice} lattice nodes, {:.1} % of pixels exact; pixels max {:.3}, 99.9% {:.3}, mean {:.4}",
        100.0 * exact_px as f64 / (w * h) as f64,
        e[e.len() - 1],
        e[e.len() * 999 / 1000],
        e.iter().sum::<f64>() / e.len() as f64
    )
}

/// Max and 99.9 % per-pixel error of the adaptive plan of a line field.
fn line_error(field: &LineField, size: (u32, u32)) -> (usize, f64, f64) {
    let plan = line_plans(&[field], size).remove(0);
    let mut e: Vec<f64> = pixel_errors(
        (size.0 as usize, size.1 as usize),
        plan.dst(),
        plan.src(),
        plan.triangles(),
        |p| field.eval(p),
    )
    .into_iter()
    .flatten()
    .collect();
    e.sort_by(f64::total_cmp);
    (plan.dst().len(), e[e.len() - 1], e[e.len() * 999 / 1000])
}

fn lines(root: &std::path::Path) {
    let read = |n: &str| LineFile::read(&root.join(n)).unwrap().segments;
    let (a, b) = (read("astronaut.lines"), read("cat.lines"));
    let mid = lines_at(&a, &b, 0.5);
    let f = LineField::new(&mid, &a, LineParams::default());
    let (n, max, p999) = line_error(&f, (512, 512));
    println!("lines sample midpoint 512²: {n} nodes; pixels max {max:.3}, 99.9% {p999:.3}");
    // 20 random lines at 1024², each end moved up to ±15 px (a fixed LCG: the same lines each run).
    let mut seed = 0x2545F4914F6CDD1Du64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut from = Vec::new();
    let mut to = Vec::new();
    for _ in 0..20 {
        let p = Point::new(rnd() * 1023.0, rnd() * 1023.0);
        let (ang, len) = (rnd() * std::f64::consts::TAU, 40.0 + rnd() * 160.0);
        let q = Point::new(p.x + ang.cos() * len, p.y + ang.sin() * len);
        let mut j = || Point::new((rnd() - 0.5) * 30.0, (rnd() - 0.5) * 30.0);
        let (dp, dq) = (j(), j());
        from.push(Segment::new(p, q));
        to.push(Segment::new(
            Point::new(p.x + dp.x, p.y + dp.y),
            Point::new(q.x + dq.x, q.y + dq.y),
        ));
    }
    let f = LineField::new(&to, &from, LineParams::default());
    let (n, max, p999) = line_error(&f, (1024, 1024));
    println!("lines 20 random 1024²: {n} nodes; pixels max {max:.3}, 99.9% {p999:.3}");
    // The defaults: held-out features (the sample points no line passes through) carried by
    // the field from the cat to the astronaut, and the share of pixels where the field folds.
    let pts = |n: &str| PointFile::read(&root.join(n)).unwrap().points;
    let (pa, pb) = (pts("astronaut.txt"), pts("cat.txt"));
    let ends: Vec<Point> = a.iter().flat_map(|s| [s.p, s.q]).collect();
    let held: Vec<usize> = (0..pa.len()).filter(|&i| !ends.contains(&pa[i])).collect();
    println!(
        "line weights on the sample (cat -> astronaut, {} held-out features):",
        held.len()
    );
    for a_ in [0.1, 1.0, 3.0, 10.0, 30.0] {
        for b_ in [1.0, 1.25, 1.5, 2.0] {
            for p_ in [0.0, 0.5, 1.0] {
                let f = LineField::new(
                    &b,
                    &a,
                    LineParams {
                        a: a_,
                        b: b_,
                        p: p_,
                        paper_v: false,
                    },
                );
                let err = held
                    .iter()
                    .map(|&i| f.eval(pb[i]).distance(pa[i]))
                    .sum::<f64>()
                    / held.len() as f64;
                let mut folds = 0usize;
                for y in (0..512).step_by(2) {
                    for x in (0..512).step_by(2) {
                        let c = Point::new(x as f64, y as f64);
                        let (o, dx, dy) = (
                            f.eval(c),
                            f.eval(Point::new(c.x + 0.5, c.y)),
                            f.eval(Point::new(c.x, c.y + 0.5)),
                        );
                        let det = (dx.x - o.x) * (dy.y - o.y) - (dx.y - o.y) * (dy.x - o.x);
                        folds += (det <= 0.0) as usize;
                    }
                }
                println!(
                    "  a {a_:>4} b {b_:.1} p {p_:.1}: held-out error {err:6.2} px, folded {:.2} %",
                    folds as f64 / (256.0 * 256.0) * 100.0
                );
            }
        }
    }
}
