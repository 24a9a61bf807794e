//! Optical flow and morphs without points: known motions recovered, `.flo` output, the
//! `--auto` morph's ends and its warning for different subjects, bad input.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::sample;
use image::RgbaImage;
use warpmorph_core::flow::{optical_flow, Flow, FlowSettings};
use warpmorph_core::geom::Point;

/// The astronaut moved by `f` (a forward map, inverted by fixed-point steps) through the
/// library's own bicubic sampling of the exact inverse map.
fn moved(img: &RgbaImage, disp: impl Fn(Point) -> (f64, f64)) -> RgbaImage {
    let src = warpmorph_core::raster::Source::new(img);
    let (w, h) = img.dimensions();
    let mesh = warpmorph_core::map::ImageMesh::new(w as usize, h as usize, 1);
    let from: Vec<Point> = mesh
        .points
        .iter()
        .map(|&y| {
            let mut x = y;
            for _ in 0..60 {
                let (dx, dy) = disp(x);
                x = Point::new(y.x - dx, y.y - dy);
            }
            x
        })
        .collect();
    let plan = warpmorph_core::map::Plan::lattice(mesh.cols, mesh.rows, mesh.points.clone(), from)
        .unwrap();
    let mut out = RgbaImage::new(w, h);
    let sampling = warpmorph_core::raster::Sampling {
        filter: warpmorph_core::Filter::Bicubic,
        ..Default::default()
    };
    warpmorph_core::raster::draw(&src, &plan, sampling, &mut out);
    out
}

/// Mean end-point error of `f` against `disp` over pixels 12 px inside the frame whose truth
/// stays 12 px inside too.
fn epe(f: &Flow, disp: impl Fn(Point) -> (f64, f64)) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    let m = 12.0;
    for y in 0..f.size().1 {
        for x in 0..f.size().0 {
            let p = Point::new(x as f64, y as f64);
            let (tu, tv) = disp(p);
            let (tx, ty) = (p.x + tu, p.y + tv);
            let inside = |v: f64, n: usize| v >= m && v <= n as f64 - 1.0 - m;
            if inside(p.x, f.size().0)
                && inside(p.y, f.size().1)
                && inside(tx, f.size().0)
                && inside(ty, f.size().1)
            {
                let (u, v) = f.at(x, y);
                sum += ((u as f64 - tu).powi(2) + (v as f64 - tv).powi(2)).sqrt();
                n += 1;
            }
        }
    }
    sum / n as f64
}

/// A known motion: the displacement of each point.
type Motion<'a> = dyn Fn(Point) -> (f64, f64) + 'a;

#[test]
fn known_motions_are_recovered() {
    let a = image::open(sample("astronaut.png")).unwrap().to_rgba8();
    let c = 255.5;
    let rot = |p: Point| {
        let (s, co) = 5f64.to_radians().sin_cos();
        let (x, y) = (p.x - c, p.y - c);
        (co * x - s * y + c - p.x, s * x + co * y + c - p.y)
    };
    let bump = |p: Point| {
        let g = 12.0
            * (-((p.x - 230.0).powi(2) + (p.y - 280.0).powi(2)) / (2.0 * 85.0f64.powi(2))).exp();
        (0.8 * g, 0.6 * g)
    };
    let shift = |_: Point| (7.0, 0.0);
    let cases: [(&str, &Motion<'_>, f64); 3] = [
        ("rotation 5°", &rot, 1.0),
        ("bump 12 px", &bump, 0.15),
        ("shift 7 px", &shift, 0.1),
    ];
    for (name, disp, limit) in cases {
        let b = moved(&a, disp);
        let f = optical_flow(&a, &b, &FlowSettings::default()).unwrap();
        let e = epe(&f, disp);
        // Regression limits (measured here: 0.85, 0.09, 0.03 px; the rotation's corners come
        // from a clamped edge). The comparison with OpenCV's DIS on the same pairs is
        // benches/flow_vs_dis.py (there: 0.40 / 0.56, 0.09 / 0.12, 0.02 / 0.08 px at 512²).
        assert!(e < limit, "{name}: end-point error {e:.3} px");
    }
}

#[test]
fn flow_command_writes_flo_and_picture_and_same_bytes_on_any_thread_count() {
    let dir = tmp();
    let a = image::open(sample("astronaut.png")).unwrap().to_rgba8();
    let b = moved(&a, |_| (3.0, -2.0));
    let pb = dir.path().join("b.png");
    b.save(&pb).unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let (flo, png) = (
            dir.path().join(format!("f{threads}.flo")),
            dir.path().join(format!("f{threads}.png")),
        );
        let r = run(&[
            "flow",
            s(&sample("astronaut.png")),
            s(&pb),
            "-o",
            s(&png),
            "--raw",
            s(&flo),
            "--threads",
            threads,
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        outs.push((std::fs::read(&flo).unwrap(), std::fs::read(&png).unwrap()));
    }
    assert!(outs[0] == outs[1], "bytes depend on the thread count");
    let f = Flow::from_flo(&outs[0].0).unwrap();
    assert_eq!((f.size().0, f.size().1), (512, 512));
    let (u, v) = f.at(256, 200);
    assert!((u - 3.0).abs() < 0.1 && (v + 2.0).abs() < 0.1, "{u} {v}");
    // Images of different sizes are refused, nothing written.
    let small = dir.path().join("small.png");
    RgbaImage::new(40, 30).save(&small).unwrap();
    let o = dir.path().join("x.flo");
    let r = run(&[
        "flow",
        s(&sample("astronaut.png")),
        s(&small),
        "--raw",
        s(&o),
    ]);
    assert_bad(&r, &["small.png is 40x30", "--resize"], &o);
}

#[test]
fn auto_morph_ends_are_the_inputs_and_different_subjects_are_warned_about() {
    let dir = tmp();
    let a = image::open(sample("astronaut.png")).unwrap().to_rgba8();
    let b = moved(&a, |p| (4.0 + 0.01 * p.y, 2.0));
    let pb = dir.path().join("b.png");
    b.save(&pb).unwrap();
    let out = dir.path().join("frames");
    let r = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&pb),
        "--auto",
        "--frames",
        "3",
        "--out",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(!String::from_utf8_lossy(&r.stderr).contains("different subjects"));
    let f = |i: u32| {
        image::open(out.join(format!("frame_000{i}.png")))
            .unwrap()
            .to_rgba8()
    };
    assert!(f(0) == a && f(2) == b);
    // A slice on another thread count: the same bytes as the full render's frame.
    let part = dir.path().join("part");
    let r = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&pb),
        "--auto",
        "--frames",
        "3",
        "--slice",
        "1..1",
        "--out",
        s(&part),
        "--threads",
        "1",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        std::fs::read(part.join("frame_0001.png")).unwrap(),
        std::fs::read(out.join("frame_0001.png")).unwrap()
    );
    // The middle frame is sharp: close to the half-way move (not a ghosted double image).
    let half = moved(&a, |p| (2.0 + 0.005 * p.y, 1.0));
    let mid = f(1);
    let mut se = 0.0;
    let mut n = 0.0;
    for y in 16..496 {
        for x in 16..496 {
            for c in 0..3 {
                se += (mid.get_pixel(x, y)[c] as f64 - half.get_pixel(x, y)[c] as f64).powi(2);
                n += 1.0;
            }
        }
    }
    let psnr = 10.0 * (255.0f64.powi(2) / (se / n)).log10();
    assert!(psnr > 35.0, "middle frame PSNR {psnr:.1} dB");
    // The astronaut and the cat: warned, still made.
    let o = dir.path().join("mid.png");
    let r = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "--auto",
        "--at",
        "0.5",
        "-o",
        s(&o),
    ]);
    assert!(r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("different subjects") && err.contains("points"),
        "{err}"
    );
    // Too small.
    let tiny = dir.path().join("tiny.png");
    RgbaImage::new(1, 1).save(&tiny).unwrap();
    let o2 = dir.path().join("t.png");
    let r = run(&[
        "morph",
        s(&tiny),
        s(&tiny),
        "--auto",
        "--at",
        "0.5",
        "-o",
        s(&o2),
    ]);
    assert_bad(&r, &["tiny.png", "at least 8x8"], &o2);
}

/// `suggest` on the synthetic pairs: at least 40 pairs, at least 5 in every quarter, at least
/// 90 % within 1.5 px of the true correspondence, no fold; the astronaut and the cat are
/// refused with nothing written.
#[test]
fn suggested_pairs_are_many_spread_accurate_and_unfolded() {
    let a = image::open(sample("astronaut.png")).unwrap().to_rgba8();
    let c = 255.5;
    let rot = |p: Point| {
        let (s, co) = 5f64.to_radians().sin_cos();
        let (x, y) = (p.x - c, p.y - c);
        (co * x - s * y + c - p.x, s * x + co * y + c - p.y)
    };
    let scale = |p: Point| (0.05 * (p.x - c), 0.05 * (p.y - c));
    let bump = |p: Point| {
        let g = 12.0
            * (-((p.x - 230.0).powi(2) + (p.y - 280.0).powi(2)) / (2.0 * 85.0f64.powi(2))).exp();
        (0.8 * g, 0.6 * g)
    };
    let shift = |_: Point| (7.0, 0.0);
    let cases: [(&str, &Motion<'_>); 4] = [
        ("rotation 5°", &rot),
        ("scale 1.05", &scale),
        ("bump 12 px", &bump),
        ("shift 7 px", &shift),
    ];
    for (name, disp) in cases {
        let b = moved(&a, disp);
        let pairs = warpmorph_core::suggest::suggest(&a, &b, &Default::default()).unwrap();
        let n = pairs.a.len();
        assert!(n >= 40, "{name}: {n} pairs");
        let mut quarters = [0usize; 4];
        let mut close = 0usize;
        for (p, q) in pairs.a.iter().zip(&pairs.b) {
            quarters[(p.x >= 256.0) as usize + 2 * (p.y >= 256.0) as usize] += 1;
            let (u, v) = disp(*p);
            close += (Point::new(p.x + u, p.y + v).distance(*q) <= 1.5) as usize;
        }
        assert!(
            quarters.iter().all(|&k| k >= 5),
            "{name}: quarters {quarters:?}"
        );
        assert!(close * 10 >= n * 9, "{name}: {close} of {n} within 1.5 px");
        let mut pa = pairs.a.clone();
        let mut pb = pairs.b.clone();
        pa.extend(warpmorph_core::mesh::border_points(512, 512));
        pb.extend(warpmorph_core::mesh::border_points(512, 512));
        let mesh = warpmorph_core::mesh::Mesh::for_morph(pa, pb).unwrap();
        assert!(mesh.fold_overs().is_empty(), "{name}: the mesh folds");
    }
    // Different subjects: refused, no files.
    let dir = tmp();
    let (oa, ob) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
    let r = run(&[
        "suggest",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "-o",
        s(&oa),
        s(&ob),
    ]);
    assert_bad(&r, &["share too little to match"], &oa);
    assert!(!ob.exists());
    // And a pair that matches writes both files, which morph reads as they are.
    let pb = dir.path().join("b.png");
    moved(&a, rot).save(&pb).unwrap();
    let pic = dir.path().join("pairs.png");
    let r = run(&[
        "suggest",
        s(&sample("astronaut.png")),
        s(&pb),
        "-o",
        s(&oa),
        s(&ob),
        "--overlay",
        s(&pic),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(image::image_dimensions(&pic).unwrap(), (1024, 512));
    // The same files on one thread.
    let (oa1, ob1) = (dir.path().join("a1.txt"), dir.path().join("b1.txt"));
    let r1 = run(&[
        "suggest",
        s(&sample("astronaut.png")),
        s(&pb),
        "-o",
        s(&oa1),
        s(&ob1),
        "--threads",
        "1",
    ]);
    assert!(r1.status.success());
    // (The header names the other file; the points must be the same bytes.)
    let body = |p: &std::path::Path| {
        let t = std::fs::read_to_string(p).unwrap();
        t.split_once('\n').unwrap().1.to_string()
    };
    assert!(
        body(&oa) == body(&oa1) && body(&ob) == body(&ob1),
        "points depend on the thread count"
    );
    let mid = dir.path().join("mid.png");
    let r = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&pb),
        "--points-a",
        s(&oa),
        "--points-b",
        s(&ob),
        "--at",
        "0.5",
        "-o",
        s(&mid),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}
