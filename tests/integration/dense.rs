//! Dense warps: spline control grids, thin-plate splines, moving least squares.

use crate::common::{on_threads, pattern, random_points, sample, Rng};
use warpmorph_core::geom::{Grid, Point};
use warpmorph_core::map::{interpolation_error, Map, PlanRequest};
use warpmorph_core::mesh::border_points;
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::records::points::PointFile;
use warpmorph_core::warp::mls::MlsKind;
use warpmorph_core::warp::scattered::{field_plan, Scattered, ScatteredMap, ScatteredWarp};
use warpmorph_core::warp::spline::sampled_mesh;
use warpmorph_core::warp::ScatteredMorph;
use warpmorph_core::warp::{PiecewiseAffine, SplineWarp};
use warpmorph_core::{warp_image, Morph, MorphGeometry, MorphSettings, WarpSettings};
use warpmorph_io::image::load;
use warpmorph_io::ReadRecord;

fn grid(name: &str) -> Grid {
    GridFile::read(&sample(name)).unwrap().grid
}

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
    let g = Grid::regular(90, 70, 5, 4).unwrap();
    let mesh = sampled_mesh(&g, &g, 6).unwrap();
    let s = WarpSettings::default();
    assert!(warp_image(&img, &PiecewiseAffine::new(mesh), &s).unwrap() == img);
    assert!(warp_image(&img, &SplineWarp::new(g.clone(), g).unwrap(), &s).unwrap() == img);
    let mut rng = Rng::new(4);
    let mut pts = random_points(&mut rng, 12, 90, 70, 3.0);
    pts.extend(border_points(90, 70));
    for m in METHODS {
        let w = ScatteredWarp::new(pts.clone(), pts.clone(), m).unwrap();
        assert!(warp_image(&img, &w, &s).unwrap() == img, "{m}");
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
        let plan = field_plan(&exact, (512, 512), step);
        // Measured on the drawn mesh itself: its triangles' edge midpoints and centroids.
        let worst = interpolation_error(plan.dst(), plan.src(), plan.triangles(), |p| {
            Some(exact.eval(p))
        });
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
        let w = ScatteredWarp::new(src.clone(), dst.clone(), *m).unwrap();
        let settings = WarpSettings {
            step: Some(1),
            ..WarpSettings::default()
        };
        let out = warp_image(&img, &w, &settings).unwrap();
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
    let mut maps: Vec<Box<dyn MorphGeometry>> = METHODS
        .iter()
        .map(|&method| {
            let m = ScatteredMorph::new(pa.clone(), pb.clone(), method, Some(8)).unwrap();
            Box::new(m) as Box<dyn MorphGeometry>
        })
        .collect();
    let (ga, gb) = (grid("astronaut-grid.txt"), grid("cat-grid.txt"));
    maps.push(Box::new(sampled_mesh(&ga, &gb, 8).unwrap()));
    for map in maps {
        let m = Morph::new(a.clone(), b.clone(), map, MorphSettings::default()).unwrap();
        assert!(m.at(0.0).unwrap() == a);
        assert!(m.at(1.0).unwrap() == b);
        let one = on_threads(1, || m.at(0.4).unwrap());
        let two = on_threads(2, || m.at(0.4).unwrap());
        assert!(one == two);
    }
}

#[test]
fn the_rendered_mesh_warp_follows_the_spline_within_a_tenth_of_a_pixel() {
    // The fine triangle mesh that draws a spline grid warp against the exact spline surface,
    // measured on the triangles drawn (edge midpoints, diagonals included, and centroids), for
    // the sample grids and both surfaces.
    use warpmorph_core::warp::spline::GRID_MESH_TOLERANCE;
    use warpmorph_core::warp::SplineSurface;
    let (ga, gb) = (grid("astronaut-grid.txt"), grid("cat-grid.txt"));
    let warp = SplineWarp::new(ga.clone(), gb.clone()).unwrap();
    let plan = warp.plan(&PlanRequest::same_size(512, 512)).unwrap();
    let sub = warpmorph_core::warp::spline::subdivisions(&ga, &gb, GRID_MESH_TOLERANCE);
    let nu = (ga.cols() - 1) * sub + 1;
    let params: Vec<Point> = (0..plan.dst().len())
        .map(|k| Point::new((k % nu) as f64 / sub as f64, (k / nu) as f64 / sub as f64))
        .collect();
    for (surface, values) in [
        (SplineSurface::new(ga), &plan.src()),
        (SplineSurface::new(gb), &plan.dst()),
    ] {
        let e = interpolation_error(&params, values, plan.triangles(), |p| {
            Some(surface.eval(p.x, p.y))
        });
        assert!(e <= GRID_MESH_TOLERANCE, "{e}");
    }
}

#[test]
fn dense_fields_do_not_depend_on_thread_count() {
    let (a, b) = sample_points();
    let w = ScatteredWarp::new(a, b, METHODS[0]).unwrap();
    let req = PlanRequest::same_size(512, 512);
    let f1 = on_threads(1, || w.plan(&req).unwrap());
    let f2 = on_threads(2, || w.plan(&req).unwrap());
    assert!(f1 == f2);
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
        assert_bad(&r, &["the mesh method reads control grids"], &out);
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
                warpmorph_core::diff::compare(&i, &o, 0).unwrap().differing > 100_000,
                "{method}"
            );
        }
    }
}

/// The default sampling of TPS and MLS fields is adaptive and keeps the drawn map within 0.1 px
/// of the exact one at every pixel: on the sample morph's midpoint and on 70 random points moved
/// up to ±15 px (the bench's field), each drawn position (linear in its triangle) compared with
/// the exact field.
#[test]
fn adaptive_fields_stay_within_a_tenth_of_a_pixel_everywhere() {
    use warpmorph_core::warp::adaptive::{adaptive_plans, FIELD_TOLERANCE};
    let (a, b) = sample_points();
    let mid: Vec<Point> = a.iter().zip(&b).map(|(p, q)| p.midpoint(*q)).collect();
    let mut rng = Rng::new(99);
    let mut from = random_points(&mut rng, 62, 512, 512, 8.0);
    let mut to: Vec<Point> = from
        .iter()
        .map(|p| Point::new(p.x + rng.range(-15.0, 15.0), p.y + rng.range(-15.0, 15.0)))
        .collect();
    from.extend(border_points(512, 512));
    to.extend(border_points(512, 512));
    for (name, src, dst) in [("sample", &a, &mid), ("random", &from, &to)] {
        for m in [METHODS[0], METHODS[3]] {
            let exact = ScatteredMap::fit(m, dst, src).unwrap();
            let plan = adaptive_plans(&[&exact], dst, (512, 512), FIELD_TOLERANCE).remove(0);
            let errors = warpmorph_core::map::pixel_errors(
                (512, 512),
                plan.dst(),
                plan.src(),
                plan.triangles(),
                |p| exact.eval(p),
            );
            let seen: Vec<bool> = errors.iter().map(Option::is_some).collect();
            let worst = errors.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
            assert!(
                seen.iter().all(|&s| s),
                "{name} {m}: the mesh covers every pixel"
            );
            println!(
                "{name} {m}: {} nodes, largest error {worst:.4} px",
                plan.dst().len()
            );
            assert!(worst <= FIELD_TOLERANCE, "{name} {m}: {worst} px");
        }
    }
}

/// `img` moved by whole pixels: pixel (x, y) of the result is pixel (x - dx, y - dy) of `img`.
fn shifted_ok(out: &image::RgbaImage, img: &image::RgbaImage, (dx, dy): (i64, i64)) -> usize {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            let (sx, sy) = (x - dx, y - dy);
            if sx < 0 || sy < 0 || sx >= w || sy >= h {
                continue;
            }
            let (a, b) = (
                out.get_pixel(x as u32, y as u32),
                img.get_pixel(sx as u32, sy as u32),
            );
            assert_eq!(a, b, "({x}, {y}) should be ({sx}, {sy}) of the input");
            checked += 1;
        }
    }
    checked
}

/// Every point moved by the same whole-pixel offset: the fitted TPS and MLS fields, and a
/// spline grid moved so, are that translation, and the image comes out shifted exactly (no
/// shortcut applies: the points move). A morph into the shifted image through the fitted
/// fields is, half way, the image shifted by half the offset.
#[test]
fn whole_pixel_translations_through_fitted_fields_shift_the_image_exactly() {
    let (w, h) = (90u32, 70u32);
    let img = pattern(w, h, false);
    let (dx, dy) = (4.0, -2.0);
    let mut rng = Rng::new(11);
    let mut pts = random_points(&mut rng, 14, w, h, 3.0);
    pts.extend(border_points(w, h));
    let to: Vec<Point> = pts.iter().map(|p| Point::new(p.x + dx, p.y + dy)).collect();
    let s = WarpSettings::default();
    let inside = (w as usize - 4) * (h as usize - 2);
    for m in METHODS {
        let warp = ScatteredWarp::new(pts.clone(), to.clone(), m).unwrap();
        assert!(!warp.is_identity());
        let out = warp_image(&img, &warp, &s).unwrap();
        assert_eq!(shifted_ok(&out, &img, (4, -2)), inside, "{m}");
    }
    let g = Grid::regular(w, h, 5, 4).unwrap();
    let moved = g.map_points(|p| Point::new(p.x + dx, p.y + dy)).unwrap();
    let spline = SplineWarp::new(g, moved).unwrap();
    let out = warp_image(&img, &spline, &s).unwrap();
    assert_eq!(shifted_ok(&out, &img, (4, -2)), inside, "spline grid");
    let b = image::RgbaImage::from_fn(w, h, |x, y| {
        let (sx, sy) = (x as i64 - 4, y as i64 + 2);
        let (sx, sy) = (sx.clamp(0, w as i64 - 1), sy.clamp(0, h as i64 - 1));
        *img.get_pixel(sx as u32, sy as u32)
    });
    for m in METHODS {
        let geometry = ScatteredMorph::new(pts.clone(), to.clone(), m, None).unwrap();
        let morph = Morph::new(img.clone(), b.clone(), geometry, MorphSettings::default()).unwrap();
        let mid = morph.at(0.5).unwrap();
        // Where both sides read inside their images, both read A shifted by (2, -1).
        for y in 1..h - 1 {
            for x in 2..w - 2 {
                let want = img.get_pixel(x - 2, y + 1);
                assert_eq!(mid.get_pixel(x, y), want, "{m} at ({x}, {y})");
            }
        }
    }
}

/// The identity fitted as a field (TPS and MLS through points that do not move), drawn through
/// its dense field without the copy shortcut of an unmoved warp, is the input bit for bit.
#[test]
fn fitted_identity_fields_draw_the_input_bit_for_bit() {
    use warpmorph_core::raster::{draw_pair, Drawing, PairPlan};
    use warpmorph_core::warp::cubic::CubicField;
    let (w, h) = (90u32, 70u32);
    for alpha in [false, true] {
        let img = pattern(w, h, alpha);
        let mut rng = Rng::new(6);
        let mut pts = random_points(&mut rng, 12, w, h, 3.0);
        pts.extend(border_points(w, h));
        let src = warpmorph_core::Source::new(&img);
        for m in METHODS {
            let fit = ScatteredMap::fit(m, &pts, &pts).unwrap();
            let field = CubicField::new(fit, (w, h), m.dense_step());
            let plan = PairPlan::Apart {
                a: Some(Drawing::Dense(Box::new(field))),
                b: None,
                seen: None,
            };
            let mut out = image::RgbaImage::new(w, h);
            let space = warpmorph_core::BlendSpace::Srgb;
            draw_pair(&src, &src, plan, (0.0, space), Default::default(), &mut out).unwrap();
            let want = if alpha {
                crate::identity::normalised(&img)
            } else {
                img.clone()
            };
            assert!(out == want, "{m}, alpha {alpha}");
        }
        // The same through the mesh of a fitted field (the regular-step path), on the
        // fixed-point kernel (opaque images): a fitted field is the identity within 1e-12 px,
        // which the kernel's 1/256 px positions round away (the general sampler of images
        // with alpha reads such a position as a blend of 1e-12 of a neighbour, which can move
        // a value that sits on a rounding edge: the dense path above reads positions exactly).
        if !alpha {
            for m in METHODS {
                let fit = ScatteredMap::fit(m, &pts, &pts).unwrap();
                let plan = field_plan(&fit, (w, h), 4);
                let mut out = image::RgbaImage::new(w, h);
                warpmorph_core::raster::draw(&src, &plan, Default::default(), &mut out);
                assert!(out == img, "{m} on a mesh");
            }
        }
    }
}
