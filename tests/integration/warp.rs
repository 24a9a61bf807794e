//! Warps checked against mathematics: the identity, a global affine map, premultiplied alpha.

use crate::common::{on_threads, pattern, random_points, Rng};
use image::{Rgba, RgbaImage};
use warpmorph_core::diff::compare;
use warpmorph_core::geom::{Affine, Point};
use warpmorph_core::mesh::{border_points, Mesh};
use warpmorph_core::warp::PiecewiseAffine;
use warpmorph_core::{warp_image, EdgeMode, Filter, Sampling, WarpSettings};
use warpmorph_io::ReadRecord;

fn apply(warp: &PiecewiseAffine, img: &RgbaImage, sampling: Sampling) -> RgbaImage {
    let settings = WarpSettings {
        sampling,
        ..WarpSettings::default()
    };
    warp_image(img, warp, &settings).unwrap()
}

fn with_border(mut pts: Vec<Point>, w: u32, h: u32) -> Vec<Point> {
    pts.extend(border_points(w, h));
    pts
}

#[test]
fn identity_warp_returns_the_input_bit_for_bit() {
    let mut rng = Rng::new(3);
    for (alpha, filter) in [
        (false, Filter::Bilinear),
        (true, Filter::Bilinear),
        (true, Filter::Bicubic),
        (false, Filter::Nearest),
    ] {
        let (w, h) = (97, 61);
        let mut img = pattern(w, h, alpha);
        if alpha {
            // Fully transparent pixels keep their hidden colour too.
            img.put_pixel(10, 10, Rgba([200, 100, 50, 0]));
        }
        let pts = with_border(random_points(&mut rng, 25, w, h, 2.0), w, h);
        let warp = PiecewiseAffine::new(Mesh::for_warp(pts.clone(), pts).unwrap());
        let sampling = Sampling {
            filter,
            edge: EdgeMode::Clamp,
        };
        let out = apply(&warp, &img, sampling);
        assert!(out == img, "alpha {alpha}, {filter}");
    }
}

/// Bilinear sampling written from its definition, clamped at the edge, for an opaque image.
fn reference_bilinear(img: &RgbaImage, x: f64, y: f64) -> [f64; 4] {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let px = |i: i64, j: i64| img.get_pixel(i.clamp(0, w - 1) as u32, j.clamp(0, h - 1) as u32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (i, j) = (x0 as i64, y0 as i64);
    let mut out = [0.0; 4];
    for (c, o) in out.iter_mut().enumerate() {
        let v = |a: i64, b: i64| px(a, b)[c] as f64;
        *o = (1.0 - fy) * ((1.0 - fx) * v(i, j) + fx * v(i + 1, j))
            + fy * ((1.0 - fx) * v(i, j + 1) + fx * v(i + 1, j + 1));
    }
    out
}

#[test]
fn a_mesh_moved_by_one_affine_map_warps_like_that_map() {
    // Every point (border included) moved by one affine map: the piecewise map is that map
    // everywhere, so each pixel must equal a direct bilinear read at the inverse-mapped position.
    let (w, h) = (80u32, 60u32);
    let img = pattern(w, h, false);
    let mut rng = Rng::new(5);
    let dst = with_border(random_points(&mut rng, 30, w, h, 2.0), w, h);
    let m = Affine::new([0.9, 0.15, 3.2, -0.1, 1.05, -2.7]);
    let back = m.inverse().unwrap();
    let src: Vec<Point> = dst.iter().map(|&p| back.apply(p)).collect();
    let warp = PiecewiseAffine::new(Mesh::for_warp(src, dst).unwrap());
    let out = apply(&warp, &img, Sampling::default());
    let mut worst = 0.0f64;
    for y in 0..h {
        for x in 0..w {
            let s = back.apply(Point::new(x as f64, y as f64));
            let want = reference_bilinear(&img, s.x, s.y);
            for (c, w) in want.iter().enumerate() {
                worst = worst.max((out.get_pixel(x, y)[c] as f64 - w).abs());
            }
        }
    }
    // Rounding to 8 bits gives at most 0.5; the kernel's positions are within 1/512 px on each
    // axis (1/256-px fixed point), which moves a value by at most the steepest neighbour
    // difference of the image per axis over 512; float stepping and the fixed-point weights add
    // far less than 0.01.
    let steepest = |dx: u32, dy: u32| {
        let mut g = 0i32;
        for y in 0..h - dy {
            for x in 0..w - dx {
                let (p, q) = (img.get_pixel(x, y), img.get_pixel(x + dx, y + dy));
                for c in 0..4 {
                    g = g.max((p[c] as i32 - q[c] as i32).abs());
                }
            }
        }
        g as f64
    };
    let bound = 0.5 + (steepest(1, 0) + steepest(0, 1)) / 512.0 + 0.01;
    assert!(
        worst <= bound,
        "largest difference from the exact map: {worst} (bound {bound})"
    );
}

#[test]
fn premultiplied_sampling_leaves_no_dark_fringe() {
    // Opaque red beside fully transparent green: halfway between them must be half-transparent
    // red, not a red-green mix.
    let img = RgbaImage::from_fn(8, 4, |x, _| {
        if x < 4 {
            Rgba([255, 0, 0, 255])
        } else {
            Rgba([0, 255, 0, 0])
        }
    });
    let pts = border_points(8, 4).to_vec();
    let shifted: Vec<Point> = pts.iter().map(|p| Point::new(p.x + 0.5, p.y)).collect();
    // Destination x reads source x + 0.5.
    let warp = PiecewiseAffine::new(Mesh::for_warp(shifted, pts).unwrap());
    let out = apply(&warp, &img, Sampling::default());
    let p = out.get_pixel(3, 1).0;
    assert_eq!((p[0], p[1], p[2]), (255, 0, 0), "{p:?}");
    assert!((127..=128).contains(&p[3]), "{p:?}");
}

#[test]
fn output_bytes_do_not_depend_on_the_thread_count() {
    let (w, h) = (150u32, 130u32);
    let img = pattern(w, h, true);
    let mut rng = Rng::new(9);
    let src = with_border(random_points(&mut rng, 40, w, h, 3.0), w, h);
    let dst: Vec<Point> = src
        .iter()
        .map(|p| {
            let on_edge =
                p.x == 0.0 || p.y == 0.0 || p.x == (w - 1) as f64 || p.y == (h - 1) as f64;
            if on_edge {
                *p
            } else {
                Point::new(p.x + rng.range(-2.0, 2.0), p.y + rng.range(-2.0, 2.0))
            }
        })
        .collect();
    let warp = PiecewiseAffine::new(Mesh::for_warp(src, dst).unwrap());
    for filter in [Filter::Nearest, Filter::Bilinear, Filter::Bicubic] {
        let s = Sampling {
            filter,
            edge: EdgeMode::Reflect,
        };
        let one = on_threads(1, || apply(&warp, &img, s));
        let two = on_threads(2, || apply(&warp, &img, s));
        let three = on_threads(3, || apply(&warp, &img, s));
        assert!(one == two && two == three, "{filter}");
    }
}

#[test]
fn uncovered_pixels_are_transparent_without_the_border() {
    let img = pattern(40, 40, false);
    let tri = vec![
        Point::new(5.0, 5.0),
        Point::new(30.0, 5.0),
        Point::new(5.0, 30.0),
    ];
    let warp = PiecewiseAffine::new(Mesh::for_warp(tri.clone(), tri).unwrap());
    let out = apply(&warp, &img, Sampling::default());
    assert_eq!(out.get_pixel(35, 35).0, [0, 0, 0, 0]);
    assert_eq!(out.get_pixel(10, 10), img.get_pixel(10, 10));
    let r = compare(&img, &out, 0).unwrap();
    assert!(r.differing > 0);
}

/// Control points anywhere: four points far outside the image and the centre, all turned 30°
/// about the centre, rotate the image (without border points, which would pin its frame). TPS
/// and MLS-rigid reproduce a rotation exactly, and the triangle mesh of these points is one
/// rotation, so each result is the image resampled by the exact rotation (bilinear, edge
/// clamped): within 2 levels on all but a few pixels along the clamped edges.
#[test]
fn points_outside_the_image_rotate_it_exactly() {
    let d = crate::cli::tmp();
    let img = crate::common::pattern(96, 80, false);
    let input = d.path().join("in.png");
    img.save(&input).unwrap();
    let (cx, cy, a) = (47.5f64, 39.5f64, 30f64.to_radians());
    let turn = |x: f64, y: f64| {
        let (dx, dy) = (x - cx, y - cy);
        (
            cx + dx * a.cos() - dy * a.sin(),
            cy + dx * a.sin() + dy * a.cos(),
        )
    };
    let src = [
        (-150.0, -150.0),
        (250.0, -150.0),
        (250.0, 230.0),
        (-150.0, 230.0),
        (cx, cy),
    ];
    let text = |f: &dyn Fn(f64, f64) -> (f64, f64)| -> String {
        src.iter()
            .map(|&(x, y)| {
                let (u, v) = f(x, y);
                format!("{u} {v}\n")
            })
            .collect()
    };
    std::fs::write(d.path().join("a.txt"), text(&|x, y| (x, y))).unwrap();
    std::fs::write(d.path().join("b.txt"), text(&turn)).unwrap();
    // The exact result: each pixel samples the input at the inverse rotation, bilinear, clamped.
    let exact = image::RgbaImage::from_fn(96, 80, |x, y| {
        let (dx, dy) = (x as f64 - cx, y as f64 - cy);
        let (sx, sy) = (
            cx + dx * a.cos() + dy * a.sin(),
            cy - dx * a.sin() + dy * a.cos(),
        );
        let (sx, sy) = (sx.clamp(0.0, 95.0), sy.clamp(0.0, 79.0));
        let (x0, y0) = (sx.floor().min(94.0), sy.floor().min(78.0));
        let (fx, fy) = (sx - x0, sy - y0);
        let p = |i: f64, j: f64| img.get_pixel(i as u32, j as u32).0.map(|v| v as f64);
        let (p00, p10, p01, p11) = (
            p(x0, y0),
            p(x0 + 1.0, y0),
            p(x0, y0 + 1.0),
            p(x0 + 1.0, y0 + 1.0),
        );
        image::Rgba([0, 1, 2, 3].map(|c| {
            let top = p00[c] + (p10[c] - p00[c]) * fx;
            let bottom = p01[c] + (p11[c] - p01[c]) * fx;
            (top + (bottom - top) * fy).round() as u8
        }))
    });
    for method in ["tps", "mls-rigid", "triangles"] {
        let out = d.path().join(format!("{method}.png"));
        let r = crate::cli::run(&[
            "warp",
            crate::cli::s(&input),
            "--method",
            method,
            "--from",
            crate::cli::s(&d.path().join("a.txt")),
            "--to",
            crate::cli::s(&d.path().join("b.txt")),
            "--no-border",
            "-o",
            crate::cli::s(&out),
        ]);
        assert!(
            r.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let got = image::open(&out).unwrap().to_rgba8();
        let off = got
            .pixels()
            .zip(exact.pixels())
            .filter(|(p, q)| (0..4).any(|c| p[c].abs_diff(q[c]) > 2))
            .count();
        assert!(
            off <= 96 * 80 / 200,
            "{method}: {off} pixels off the exact rotation by more than 2"
        );
    }
}

/// TPS and MLS images drawn by default (the dense field, within 0.1 px of the exact map at
/// every pixel) against the same warp with the field evaluated exactly at every pixel
/// (`--grid-step 1`): a few levels at most on the sample photo; and the same bytes on any thread
/// count, through the general sampler (alpha, bicubic) too.
#[test]
fn dense_fields_draw_what_the_exact_per_pixel_map_draws() {
    use warpmorph_core::records::points::PointFile;
    use warpmorph_core::warp::mls::MlsKind;
    use warpmorph_core::warp::{Scattered, ScatteredWarp};
    let read = |n: &str| {
        let mut p = PointFile::read(&crate::common::sample(n)).unwrap().points;
        p.extend(border_points(512, 512));
        p
    };
    let img = warpmorph_io::image::load(&crate::common::sample("astronaut.png"))
        .unwrap()
        .image;
    let (a, b) = (read("astronaut.txt"), read("cat.txt"));
    for method in [
        Scattered::Tps { smooth: 0.0 },
        Scattered::Mls {
            kind: MlsKind::Rigid,
            alpha: 1.0,
        },
    ] {
        let warp = ScatteredWarp::new(a.clone(), b.clone(), method).unwrap();
        let dense = warp_image(&img, &warp, &WarpSettings::default()).unwrap();
        let exact = WarpSettings {
            step: Some(1),
            ..WarpSettings::default()
        };
        let per_pixel = warp_image(&img, &warp, &exact).unwrap();
        let r = compare(&per_pixel, &dense, 1).unwrap();
        assert!(r.max <= 5 && r.psnr >= 62.0, "{method}: {r:?}");
        // Not the same bytes by accident: the drawn map differs slightly from the exact one.
        assert!(r.differing < r.pixels / 50, "{method}: {r:?}");
        let small = pattern(97, 61, true);
        let pts = with_border(random_points(&mut Rng::new(3), 12, 97, 61, 4.0), 97, 61);
        let moved: Vec<Point> = pts
            .iter()
            .map(|p| Point::new(p.x * 0.9 + 3.0, p.y))
            .collect();
        let w = ScatteredWarp::new(pts, moved, method).unwrap();
        for filter in [Filter::Bilinear, Filter::Bicubic] {
            let s = WarpSettings {
                sampling: Sampling {
                    filter,
                    edge: EdgeMode::Clamp,
                },
                ..WarpSettings::default()
            };
            let one = on_threads(1, || warp_image(&small, &w, &s).unwrap());
            let two = on_threads(2, || warp_image(&small, &w, &s).unwrap());
            assert!(one == two, "{method} {filter}");
        }
    }
}
