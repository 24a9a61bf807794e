//! Position error of coarse TPS / MLS fields against the exact map, on the sample morph's
//! midpoint (512²): `cargo bench --bench field_error` (a measurement, not a timing).
use warpmorph::geom::Point;
use warpmorph::io::points::{border_points, PointFile};
use warpmorph::warp::mls::MlsKind;
use warpmorph::warp::scattered::{inverse_field, Scattered, ScatteredMap};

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
        for step in [2usize, 4, 8, 16] {
            let f = inverse_field(m, &a, &mid, 512, 512, step).unwrap();
            let mut e: Vec<f64> = (0..512 * 512)
                .map(|i| {
                    f.at(i % 512, i / 512)
                        .distance(exact.apply(Point::new((i % 512) as f64, (i / 512) as f64)))
                })
                .collect();
            e.sort_by(f64::total_cmp);
            println!(
                "{m} step {step:2}: max {:.3} px, 99.9% {:.3}, 99% {:.3}, mean {:.4}",
                e[e.len() - 1],
                e[e.len() * 999 / 1000],
                e[e.len() * 99 / 100],
                e.iter().sum::<f64>() / e.len() as f64
            );
        }
    }
}
