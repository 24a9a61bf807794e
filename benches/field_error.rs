//! Position error of the drawn TPS / MLS fields against the exact map, on the sample morph's
//! midpoint (512²), measured on the drawn mesh's triangles (edge midpoints and centroids) and at
//! every pixel, for the default adaptive sampling and for regular steps:
//! `cargo bench --bench field_error` (a measurement, not a timing).
use warpmorph::geom::Point;
use warpmorph::io::points::PointFile;
use warpmorph::map::{interpolation_error, pixel_errors};
use warpmorph::mesh::border_points;
use warpmorph::warp::adaptive::{adaptive_plans, FIELD_TOLERANCE};
use warpmorph::warp::mls::MlsKind;
use warpmorph::warp::scattered::{field_plan, Scattered, ScatteredMap};

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let read = |n: &str| {
        let mut p = PointFile::read(&root.join(n)).unwrap().points;
        p.extend(border_points(512, 512));
        p
    };
    let (a, b) = (read("astronaut.txt"), read("cat.txt"));
    let mid: Vec<Point> = a.iter().zip(&b).map(|(p, q)| p.midpoint(*q)).collect();
    for m in [
        Scattered::Tps { smooth: 0.0 },
        Scattered::Mls {
            kind: MlsKind::Rigid,
            alpha: 1.0,
        },
    ] {
        let exact = ScatteredMap::fit(m, &mid, &a).unwrap();
        for step in [0usize, 1, 2, 4, 8, 16] {
            // Step 0: the default, adaptive sampling within FIELD_TOLERANCE.
            let plan = if step == 0 {
                adaptive_plans(&[&exact], &mid, (512, 512), FIELD_TOLERANCE).remove(0)
            } else {
                field_plan(&exact, (512, 512), step)
            };
            let mesh_max = interpolation_error(&plan.dst, &plan.src, &plan.triangles, |p| {
                Some(exact.eval(p))
            });
            // Every pixel: the drawn position (linear in its triangle) against the exact one.
            let mut e: Vec<f64> =
                pixel_errors((512, 512), &plan.dst, &plan.src, &plan.triangles, |p| {
                    exact.eval(p)
                })
                .into_iter()
                .flatten()
                .collect();
            e.sort_by(f64::total_cmp);
            println!(
                "{m} {}: {} nodes, mesh bound {mesh_max:.3} px; pixels max {:.3}, 99.9% {:.3}, 99% {:.3}, mean {:.4}",
                if step == 0 { "adaptive".to_string() } else { format!("step {step:2}") },
                plan.dst.len(),
                e[e.len() - 1],
                e[e.len() * 999 / 1000],
                e[e.len() * 99 / 100],
                e.iter().sum::<f64>() / e.len() as f64
            );
        }
    }
}
