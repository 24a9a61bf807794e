//! Feature-line (Beier–Neely) warps and morphs: the one-line similarity property, identity
//! lines bit for bit through the field, agreement with a float64 per-pixel reference, morph
//! ends, and the errors of line files.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::{pattern, sample};
use image::RgbaImage;
use warpmorph_core::geom::Point;
use warpmorph_core::geom::Segment;
use warpmorph_core::map::Map;
use warpmorph_core::raster::{warp_image, WarpSettings};
use warpmorph_core::warp::lines::{LineParams, LinesWarp};
use warpmorph_io::ReadRecord;

fn seg(a: f64, b: f64, c: f64, d: f64) -> Segment {
    Segment::new(Point::new(a, b), Point::new(c, d))
}

/// Beier–Neely at one pixel, written out plainly in float64 (the paper's pseudocode).
fn reference_source(x: Point, dst: &[Segment], src: &[Segment], prm: LineParams) -> Point {
    let (mut sx, mut sy, mut ws) = (0.0, 0.0, 0.0);
    for (l, m) in dst.iter().zip(src) {
        let (pq, pq2) = (l.q - l.p, m.q - m.p);
        let xp = x - l.p;
        let u = xp.dot(pq) / pq.dot(pq);
        let v = -(xp.cross(pq) / pq.length());
        // v scaled with the line (warpmorph's default; the paper keeps it in pixels).
        let perp2 = warpmorph_core::geom::Vec2::new(-pq2.y, pq2.x) * (1.0 / pq.length());
        let xs = m.p + pq2 * u + perp2 * v;
        let dist = if u < 0.0 {
            x.distance(l.p)
        } else if u > 1.0 {
            x.distance(l.q)
        } else {
            v.abs()
        };
        let w = (pq.length().powf(prm.p) / (prm.a + dist)).powf(prm.b);
        sx += (xs.x - x.x) * w;
        sy += (xs.y - x.y) * w;
        ws += w;
    }
    Point::new(x.x + sx / ws, x.y + sy / ws)
}

/// Bilinear sample of `img` at `p` (clamped), channel by channel in float.
fn bilinear(img: &RgbaImage, p: Point) -> [f64; 4] {
    let (w, h) = (img.width() as f64 - 1.0, img.height() as f64 - 1.0);
    let (x, y) = (p.x.clamp(0.0, w), p.y.clamp(0.0, h));
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |xx: f64, yy: f64| img.get_pixel(xx.min(w) as u32, yy.min(h) as u32).0;
    let (a, b, c, d) = (
        at(x0, y0),
        at(x0 + 1.0, y0),
        at(x0, y0 + 1.0),
        at(x0 + 1.0, y0 + 1.0),
    );
    std::array::from_fn(|k| {
        let top = a[k] as f64 * (1.0 - fx) + b[k] as f64 * fx;
        let bot = c[k] as f64 * (1.0 - fx) + d[k] as f64 * fx;
        top * (1.0 - fy) + bot * fy
    })
}

#[test]
fn one_line_pair_moved_by_a_similarity_moves_the_image_by_it() {
    let img = pattern(160, 120, false);
    // The source line, and the destination: rotated 12°, scaled 1.1, shifted.
    let (c, sn, k) = (12f64.to_radians().cos(), 12f64.to_radians().sin(), 1.1);
    let sim = |p: Point| {
        Point::new(
            k * (c * p.x - sn * p.y) + 9.0,
            k * (sn * p.x + c * p.y) - 14.0,
        )
    };
    let from = seg(40.0, 50.0, 110.0, 70.0);
    let to = Segment::new(sim(from.p), sim(from.q));
    let warp = LinesWarp::new(vec![from], vec![to], LineParams::default()).unwrap();
    // Points: the forward map is the similarity.
    for p in [Point::new(3.0, 4.0), Point::new(150.0, 100.0)] {
        assert!(warp.apply(p).unwrap().distance(sim(p)) < 0.5);
    }
    // Pixels: each destination pixel reads where the inverse similarity sends it.
    let out = warp_image(&img, &warp, &WarpSettings::default()).unwrap();
    let inv = |q: Point| {
        let (x, y) = ((q.x - 9.0) / k, (q.y + 14.0) / k);
        Point::new(c * x + sn * y, -sn * x + c * y)
    };
    let mut worst = 0.0f64;
    for y in 0..120 {
        for x in 0..160 {
            let src = inv(Point::new(x as f64, y as f64));
            let drawn = warp.inverse().eval(Point::new(x as f64, y as f64));
            worst = worst.max(src.distance(drawn));
        }
    }
    assert!(worst < 0.5, "field strays {worst} px from the similarity");
    assert_eq!(out.dimensions(), (160, 120));
}

#[test]
fn identity_lines_return_the_input_bit_for_bit_through_the_field() {
    let img = pattern(97, 64, true);
    let l = vec![seg(10.0, 10.0, 80.0, 15.0), seg(30.0, 50.0, 35.0, 20.0)];
    let warp = LinesWarp::new(l.clone(), l, LineParams::default()).unwrap();
    // The plan is the field's (not a copy): every node reads exactly where it lies.
    let plan = warp
        .plan(&warpmorph_core::map::PlanRequest::same_size(97, 64))
        .unwrap();
    assert!(plan.dst().len() > 4 && plan.is_identity());
    let out = warp_image(&img, &warp, &WarpSettings::default()).unwrap();
    assert!(out == img, "identity lines changed the image");
}

#[test]
fn drawn_warp_agrees_with_a_float64_per_pixel_reference() {
    let img = image::open(sample("astronaut.png")).unwrap().to_rgba8();
    let read = |n: &str| {
        warpmorph_core::records::lines::LineFile::read(&sample(n))
            .unwrap()
            .segments
    };
    let (from, to) = (read("astronaut.lines"), read("cat.lines"));
    // Half way, so the field stays inside the frame mostly.
    let half = warpmorph_core::warp::lines::lines_at(&from, &to, 0.5);
    let prm = LineParams::default();
    let warp = LinesWarp::new(from.clone(), half.clone(), prm).unwrap();
    // Nodes at every pixel: the drawn map is the exact field at every pixel centre, so what is
    // compared is the sampling (the default adaptive plan's 0.1 px bound is measured below).
    let exact = WarpSettings {
        step: Some(1),
        ..WarpSettings::default()
    };
    let out = warp_image(&img, &warp, &exact).unwrap();
    let (mut off, mut worst) = (0usize, 0.0f64);
    for y in 0..512u32 {
        for x in 0..512u32 {
            let src = reference_source(Point::new(x as f64, y as f64), &half, &from, prm);
            let want = bilinear(&img, src);
            let got = out.get_pixel(x, y).0;
            let d = (0..3)
                .map(|k| (got[k] as f64 - want[k]).abs())
                .fold(0.0, f64::max);
            worst = worst.max(d);
            off += (d > 1.0) as usize;
        }
    }
    assert!(
        off == 0,
        "{off} pixels off by more than 1 level (worst {worst})"
    );
    // The default plan: every pixel's source within 0.1 px of the exact field.
    let plan = warp
        .plan(&warpmorph_core::map::PlanRequest::same_size(512, 512))
        .unwrap();
    let errs = warpmorph_core::map::pixel_errors(
        (512, 512),
        plan.dst(),
        plan.src(),
        plan.triangles(),
        |p| warp.inverse().eval(p),
    );
    let max = errs.into_iter().flatten().fold(0.0, f64::max);
    assert!(max <= 0.1, "adaptive plan strays {max} px");
}

#[test]
fn line_morph_ends_are_the_inputs_and_the_cli_errors_are_one_line() {
    let dir = tmp();
    let out = dir.path().join("frames");
    let o = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "--lines-a",
        s(&sample("astronaut.lines")),
        "--lines-b",
        s(&sample("cat.lines")),
        "--frames",
        "3",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = |i: u32| {
        image::open(out.join(format!("frame_000{i}.png")))
            .unwrap()
            .to_rgba8()
    };
    let (a, b) = (
        image::open(sample("astronaut.png")).unwrap().to_rgba8(),
        image::open(sample("cat.png")).unwrap().to_rgba8(),
    );
    assert!(f(0) == a && f(2) == b);
    assert!(f(1) != a && f(1) != b);

    // Errors: zero length, counts that differ, a method without line files.
    let bad = dir.path().join("bad.lines");
    std::fs::write(&bad, "1 2 3 4\n5 5 5 5\n").unwrap();
    let o1 = dir.path().join("o1.png");
    let r = run(&[
        "warp",
        s(&sample("astronaut.png")),
        "--from-lines",
        s(&bad),
        "--to-lines",
        s(&sample("cat.lines")),
        "-o",
        s(&o1),
    ]);
    assert_bad(&r, &["bad.lines:2:", "zero length"], &o1);
    let two = dir.path().join("two.lines");
    std::fs::write(&two, "1 2 3 4\n5 5 9 9\n").unwrap();
    let r = run(&[
        "warp",
        s(&sample("astronaut.png")),
        "--from-lines",
        s(&two),
        "--to-lines",
        s(&sample("cat.lines")),
        "-o",
        s(&o1),
    ]);
    assert_bad(&r, &["two.lines has 2 lines", "has 15"], &o1);
    let r = run(&[
        "warp",
        s(&sample("astronaut.png")),
        "--method",
        "lines",
        "--from",
        s(&sample("astronaut.txt")),
        "--to",
        s(&sample("cat.txt")),
        "-o",
        s(&o1),
    ]);
    assert_bad(&r, &["--method lines reads line files"], &o1);
    let r = run(&[
        "warp",
        s(&sample("astronaut.png")),
        "--from-lines",
        s(&sample("astronaut.lines")),
        "--to-lines",
        s(&sample("cat.lines")),
        "--line-a",
        "0",
        "-o",
        s(&o1),
    ]);
    assert_bad(&r, &["--line-a is 0"], &o1);
}

#[test]
fn overlay_draws_lines() {
    let dir = tmp();
    let o = dir.path().join("l.png");
    let r = run(&[
        "overlay",
        s(&sample("cat.png")),
        "--lines",
        s(&sample("cat.lines")),
        "-o",
        s(&o),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (a, b) = (
        image::open(&o).unwrap().to_rgba8(),
        image::open(sample("cat.png")).unwrap().to_rgba8(),
    );
    // Along the first line (the left eye) the picture changed; far from every line it did not.
    let l = warpmorph_core::records::lines::LineFile::read(&sample("cat.lines"))
        .unwrap()
        .segments[0];
    let m = l.p.midpoint(l.q);
    assert_ne!(
        a.get_pixel(m.x as u32, m.y as u32),
        b.get_pixel(m.x as u32, m.y as u32)
    );
    assert_eq!(a.get_pixel(256, 330), b.get_pixel(256, 330));
}
