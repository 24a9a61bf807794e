//! Dense warps: spline control grids, thin-plate splines, moving least squares.

use crate::common::{on_threads, pattern, random_points, sample, Rng};
use warpmorph::geom::Point;
use warpmorph::io::grid::Grid;
use warpmorph::io::image::load;
use warpmorph::io::points::{border_points, PointFile};
use warpmorph::mesh::Mesh;
use warpmorph::morph::{Morph, MorphMap, MorphSettings};
use warpmorph::raster::field::DenseField;
use warpmorph::raster::Sampling;
use warpmorph::warp::mls::MlsKind;
use warpmorph::warp::scattered::{inverse_field, warp_scattered, Scattered, ScatteredMap};
use warpmorph::warp::spline::sampled_mesh;
use warpmorph::warp::PiecewiseAffine;

const METHODS: [Scattered; 4] = [
    Scattered::Tps { smooth: 0.0 },
    Scattered::Mls {
        kind: MlsKind::Affine,
        alpha: 1.0,
    },
    Scattered::Mls {
        kind: MlsKind::Similarity,
        alpha: 1.0,
    },
    Scattered::Mls {
        kind: MlsKind::Rigid,
        alpha: 1.0,
    },
];

fn sample_points() -> (Vec<Point>, Vec<Point>) {
    let read = |n: &str| {
        let mut p = PointFile::read(&sample(n)).unwrap().points;
        p.extend(border_points(512, 512));
        p
    };
    (read("astronaut.txt"), read("cat.txt"))
}

#[test]
fn identity_grids_and_equal_point_sets_return_the_input_bit_for_bit() {
    let img = pattern(90, 70, true);
    let g = Grid::regular(90, 70, 5, 4);
    let mesh = sampled_mesh(&g, &g, 6);
    assert!(PiecewiseAffine::new(mesh).apply(&img, true, Sampling::default()) == img);
    let mut rng = Rng::new(4);
    let mut pts = random_points(&mut rng, 12, 90, 70, 3.0);
    pts.extend(border_points(90, 70));
    for m in METHODS {
        let out = warp_scattered(&img, true, m, &pts, &pts, 8, Sampling::default()).unwrap();
        assert!(out == img, "{m}");
    }
}

#[test]
fn coarse_fields_stay_close_to_the_exact_map() {
    // The documented --grid-step error at the default spacings (tps 4, mls 2): the sample
    // correspondence's midpoint at 512², positions compared with the exact map at every pixel.
    let (a, b) = sample_points();
    let mid: Vec<Point> = a.iter().zip(&b).map(|(p, q)| p.midpoint(*q)).collect();
    for (m, step, bound) in [(METHODS[0], 4, 0.4), (METHODS[3], 2, 0.5)] {
        let exact = ScatteredMap::fit(m, &mid, &a).unwrap();
        let coarse = inverse_field(m, &a, &mid, 512, 512, step).unwrap();
        let mut worst = 0.0f64;
        for y in 0..512 {
            for x in 0..512 {
                let p = Point::new(x as f64, y as f64);
                worst = worst.max(coarse.at(x, y).distance(exact.apply(p)));
            }
        }
        println!("{m}: largest position error at step {step}: {worst:.4} px");
        assert!(worst < bound, "{m}: {worst}");
    }
}

#[test]
fn mls_at_a_control_pixel_reads_its_source_exactly_and_no_pixel_is_nan_black() {
    let img = pattern(60, 40, false);
    let src = vec![
        Point::new(10.0, 10.0),
        Point::new(45.0, 12.0),
        Point::new(30.0, 33.0),
        Point::new(5.0, 30.0),
    ];
    let dst = vec![
        Point::new(12.0, 9.0),
        Point::new(44.0, 15.0),
        Point::new(28.0, 30.0),
        Point::new(7.0, 31.0),
    ];
    for m in &METHODS[1..] {
        let out = warp_scattered(&img, false, *m, &src, &dst, 1, Sampling::default()).unwrap();
        for (s, d) in src.iter().zip(&dst) {
            assert_eq!(
                out.get_pixel(d.x as u32, d.y as u32),
                img.get_pixel(s.x as u32, s.y as u32),
                "{m}"
            );
        }
        assert!(out.pixels().all(|p| p[3] == 255));
    }
}

#[test]
fn morph_ends_are_the_inputs_for_every_method() {
    let a = load(&sample("astronaut.png")).unwrap().image;
    let b = load(&sample("cat.png")).unwrap().image;
    let (pa, pb) = sample_points();
    let mut maps: Vec<MorphMap> = METHODS
        .iter()
        .map(|&method| MorphMap::Scattered {
            a: pa.clone(),
            b: pb.clone(),
            method,
            grid_step: 8,
        })
        .collect();
    let ga = Grid::read(&sample("astronaut-grid.txt")).unwrap();
    let gb = Grid::read(&sample("cat-grid.txt")).unwrap();
    maps.push(MorphMap::Mesh(sampled_mesh(&ga, &gb, 8)));
    for map in maps {
        let m = Morph::with_map(&a, &b, false, map, MorphSettings::default()).unwrap();
        assert!(m.frame_at(0.0) == a);
        assert!(m.frame_at(1.0) == b);
        let one = on_threads(1, || m.frame_at(0.4));
        let two = on_threads(2, || m.frame_at(0.4));
        assert!(one == two);
    }
}

#[test]
fn the_rendered_mesh_warp_follows_the_spline_within_a_tenth_of_a_pixel() {
    // The fine triangle mesh that draws a spline grid warp against the exact spline surface, at
    // the centres of its sub-cells, for the sample grids.
    use warpmorph::warp::spline::SplineSurface;
    let ga = Grid::read(&sample("astronaut-grid.txt")).unwrap();
    let gb = Grid::read(&sample("cat-grid.txt")).unwrap();
    let sub = warpmorph::warp::spline::subdivisions(&ga, &gb, warpmorph::job::GRID_MESH_TOLERANCE);
    assert!(
        warpmorph::warp::spline::mesh_error(&ga, &gb, sub) <= warpmorph::job::GRID_MESH_TOLERANCE
    );
    let mesh: Mesh = sampled_mesh(&ga, &gb, sub);
    let sb = SplineSurface::new(gb.clone());
    let nu = (ga.cols - 1) * sub + 1;
    let mut worst = 0.0f64;
    for jv in 0..(ga.rows - 1) * sub {
        for iu in 0..(ga.cols - 1) * sub {
            let k = jv * nu + iu;
            // Centre of a sub-cell: mean of its 4 corners (what the two triangles give there, to
            // first order) against the surface at the centre parameter.
            let c = [k, k + 1, k + nu, k + nu + 1].map(|i| mesh.points_b[i]);
            let mean = Point::new(
                c.iter().map(|p| p.x).sum::<f64>() / 4.0,
                c.iter().map(|p| p.y).sum::<f64>() / 4.0,
            );
            let exact = sb.eval(
                (iu as f64 + 0.5) / sub as f64,
                (jv as f64 + 0.5) / sub as f64,
            );
            worst = worst.max(mean.distance(exact));
        }
    }
    assert!(worst < 0.1, "{worst}");
}

#[test]
fn dense_fields_do_not_depend_on_thread_count() {
    let (a, b) = sample_points();
    let f1 = on_threads(1, || {
        DenseField::evaluate(512, 512, 4, |p| {
            ScatteredMap::fit(METHODS[0], &b, &a).unwrap().apply(p)
        })
    });
    let f2 = on_threads(2, || {
        DenseField::evaluate(512, 512, 4, |p| {
            ScatteredMap::fit(METHODS[0], &b, &a).unwrap().apply(p)
        })
    });
    assert!(f1.nodes().zip(f2.nodes()).all(|(x, y)| x == y));
}

mod cli {
    use crate::cli::{assert_bad, run, s, tmp};
    use crate::common::{pattern, sample};

    fn image(d: &std::path::Path) -> std::path::PathBuf {
        let p = d.join("i.png");
        pattern(64, 48, false).save(&p).unwrap();
        p
    }

    #[test]
    fn grid_writes_the_regular_grid_and_warp_reads_it_back() {
        let d = tmp();
        let img = image(d.path());
        let g = d.path().join("g.txt");
        assert!(
            run(&["grid", s(&img), "--cols", "4", "--rows", "3", "-o", s(&g)])
                .status
                .success()
        );
        let text = std::fs::read_to_string(&g).unwrap();
        assert!(text.starts_with("grid 4 3\n"));
        assert!(text.contains("\n63 47\n"), "{text}");
        let out = d.path().join("o.png");
        let r = run(&[
            "warp",
            s(&img),
            "--from-grid",
            s(&g),
            "--to-grid",
            s(&g),
            "-o",
            s(&out),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert!(image::open(&out).unwrap().to_rgba8() == pattern(64, 48, false));
    }

    #[test]
    fn mismatched_or_miscounted_grids_are_refused() {
        let d = tmp();
        let img = image(d.path());
        let (g1, g2, g3) = (
            d.path().join("g1.txt"),
            d.path().join("g2.txt"),
            d.path().join("g3.txt"),
        );
        std::fs::write(&g1, "grid 2 2\n0 0\n63 0\n0 47\n63 47\n").unwrap();
        std::fs::write(&g2, "grid 3 2\n0 0\n30 0\n63 0\n0 47\n30 47\n63 47\n").unwrap();
        std::fs::write(&g3, "grid 3 2\n0 0\n30 0\n63 0\n0 47\n63 47\n").unwrap();
        let out = d.path().join("o.png");
        let r = run(&[
            "warp",
            s(&img),
            "--from-grid",
            s(&g1),
            "--to-grid",
            s(&g2),
            "-o",
            s(&out),
        ]);
        assert_bad(&r, &["g1.txt is a 2x2 grid", "g2.txt is 3x2"], &out);
        let r = run(&[
            "warp",
            s(&img),
            "--from-grid",
            s(&g3),
            "--to-grid",
            s(&g3),
            "-o",
            s(&out),
        ]);
        assert_bad(&r, &["g3.txt", "3x2 = 6 points but the file has 5"], &out);
        let frames = d.path().join("f");
        let r = run(&[
            "morph",
            s(&img),
            s(&img),
            "--grid-a",
            s(&g1),
            "--grid-b",
            s(&g2),
            "--out",
            s(&frames),
        ]);
        assert_bad(&r, &["same size"], &frames);
    }

    #[test]
    fn tps_needs_three_points_off_one_line() {
        let d = tmp();
        let img = image(d.path());
        let (two, line) = (d.path().join("two.txt"), d.path().join("line.txt"));
        std::fs::write(&two, "10 10\n20 20\n").unwrap();
        std::fs::write(&line, "10 10\n20 20\n30 30\n40 40\n").unwrap();
        let out = d.path().join("o.png");
        for (pts, needle) in [(&two, "at least 3"), (&line, "one line")] {
            for method in ["tps", "mls-affine"] {
                let r = run(&[
                    "warp",
                    s(&img),
                    "--method",
                    method,
                    "--no-border",
                    "--from",
                    s(pts),
                    "--to",
                    s(pts),
                    "-o",
                    s(&out),
                ]);
                assert_bad(&r, &[needle], &out);
            }
        }
    }

    #[test]
    fn method_and_inputs_must_agree() {
        let d = tmp();
        let img = image(d.path());
        let p = d.path().join("p.txt");
        std::fs::write(&p, "10 10\n50 10\n30 40\n").unwrap();
        let out = d.path().join("o.png");
        let r = run(&[
            "warp",
            s(&img),
            "--method",
            "mesh",
            "--from",
            s(&p),
            "--to",
            s(&p),
            "-o",
            s(&out),
        ]);
        assert_bad(&r, &["--method mesh reads control grids"], &out);
        let r = run(&[
            "warp",
            s(&img),
            "--method",
            "tps",
            "--smooth",
            "-1",
            "--from",
            s(&p),
            "--to",
            s(&p),
            "-o",
            s(&out),
        ]);
        assert_bad(&r, &["--smooth -1"], &out);
    }

    #[test]
    fn every_method_warps_the_sample() {
        let d = tmp();
        let out = d.path().join("o.png");
        for method in [
            "triangles",
            "tps",
            "mls-affine",
            "mls-similarity",
            "mls-rigid",
        ] {
            let r = run(&[
                "warp",
                s(&sample("astronaut.png")),
                "--method",
                method,
                "--from",
                s(&sample("astronaut.txt")),
                "--to",
                s(&sample("cat.txt")),
                "-o",
                s(&out),
                "--quiet",
            ]);
            assert!(
                r.status.success(),
                "{method}: {}",
                String::from_utf8_lossy(&r.stderr)
            );
            let o = image::open(&out).unwrap().to_rgba8();
            let i = image::open(sample("astronaut.png")).unwrap().to_rgba8();
            assert!(
                warpmorph::diff::compare(&i, &o, 0).unwrap().differing > 100_000,
                "{method}"
            );
        }
    }
}
