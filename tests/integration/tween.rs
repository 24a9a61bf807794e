//! Key-frame tweening of SVG shapes from the command line.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::sample;
use warpmorph_core::Timed;
use warpmorph_vector::{render::render, svg};

/// The distance from `v` to a polyline (a finely flattened curve).
fn distance_to_curve(curve: &[warpmorph_core::geom::Point], v: warpmorph_core::geom::Point) -> f64 {
    curve
        .windows(2)
        .map(|w| v.distance_to_segment(w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// How many pixels of frame `k`'s SVG, rendered, differ from its PNG by more than `tol`, and
/// the PNG.
fn svg_frame_against_png(out: &std::path::Path, k: usize, tol: u8) -> (usize, image::RgbaImage) {
    let frame = svg::read_svg(&out.join(format!("frame_{k:04}.svg"))).unwrap();
    let png = image::open(out.join(format!("frame_{k:04}.png")))
        .unwrap()
        .to_rgba8();
    let off = render(&frame, None)
        .pixels()
        .zip(png.pixels())
        .filter(|(a, b)| (0..4).any(|c| a[c].abs_diff(b[c]) > tol))
        .count();
    (off, png)
}

fn keys() -> [std::path::PathBuf; 3] {
    ["keys/circle.svg", "keys/star.svg", "keys/frame.svg"].map(sample)
}

#[test]
fn frames_at_key_times_are_the_keys_and_svg_frames_are_written() {
    let d = tmp();
    let out = d.path().join("f");
    let k = keys();
    let r = run(&[
        "tween",
        s(&k[0]),
        s(&k[1]),
        s(&k[2]),
        "--frames",
        "11",
        "--keys",
        "0,4,10",
        "--ease",
        "smooth,cubic-bezier(0.3,0,0.2,1)",
        "--out",
        s(&out),
        "--svg",
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for (frame, key) in [(0, &k[0]), (4, &k[1]), (10, &k[2])] {
        let got = image::open(out.join(format!("frame_{frame:04}.png")))
            .unwrap()
            .to_rgba8();
        let want = render(&svg::read_svg(key).unwrap(), None);
        assert!(got == want, "frame {frame}");
    }
    assert!(out.join("frame_0007.svg").exists());
    assert!(
        svg::read_svg(&out.join("frame_0007.svg"))
            .unwrap()
            .shapes
            .len()
            == 2
    );
}

#[test]
fn a_midway_frame_matches_its_golden_image() {
    let k = keys();
    let drawings: Vec<_> = k[..2].iter().map(|p| svg::read_svg(p).unwrap()).collect();
    let tw = warpmorph_vector::tween::Tween::new(
        drawings,
        vec![0.0, 1.0],
        vec![warpmorph_core::ease::Ease::Linear],
        Default::default(),
    )
    .unwrap();
    crate::golden::check_golden(
        "tween_circle_star_t050",
        &render(&tw.at(0.5), Some([1.0, 1.0, 1.0, 1.0])),
        1,
    );
    // A key with a hole: the hole grows from its centroid.
    let drawings: Vec<_> = [&k[0], &k[2]]
        .iter()
        .map(|p| svg::read_svg(p).unwrap())
        .collect();
    let tw = warpmorph_vector::tween::Tween::new(
        drawings,
        vec![0.0, 1.0],
        vec![warpmorph_core::ease::Ease::Linear],
        Default::default(),
    )
    .unwrap();
    crate::golden::check_golden(
        "tween_circle_frame_t050",
        &render(&tw.at(0.5), Some([1.0, 1.0, 1.0, 1.0])),
        1,
    );
}

#[test]
fn bad_tween_inputs_are_refused_in_one_line() {
    let d = tmp();
    let k = keys();
    let out = d.path().join("f");
    let broken = d.path().join("broken.svg");
    std::fs::write(&broken, "<svg><path d=").unwrap();
    let empty = d.path().join("empty.svg");
    std::fs::write(
        &empty,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"4\"></svg>",
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![s(&broken), s(&k[0])], "cannot read SVG"),
        (vec![s(&k[0]), s(&empty)], "no drawable path"),
        (
            vec![s(&k[0]), s(&k[1]), "--keys", "0,5,3"],
            "3 key frames given for 2 keys",
        ),
        (
            vec![s(&k[0]), s(&k[1]), s(&k[2]), "--keys", "0,5,3"],
            "must increase",
        ),
        (
            vec![
                s(&k[0]),
                s(&k[1]),
                s(&k[2]),
                "--ease",
                "smooth,linear,linear",
            ],
            "3 eases for 2 segments",
        ),
        (vec![s(&k[0]), s(&k[1]), "--path", "M 10 10"], "motion path"),
    ];
    for (args, needle) in cases {
        let mut a = vec!["tween"];
        a.extend(args);
        a.extend(["--out", s(&out)]);
        assert_bad(&run(&a), &[needle], &out);
    }
    let r = run(&[
        "tween",
        s(&k[0]),
        s(&k[1]),
        "--frames",
        "1",
        "--out",
        s(&out),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let r = run(&["tween", s(&k[0]), "--out", s(&out)]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn align_writes_the_matched_pair() {
    let d = tmp();
    let k = keys();
    let out = d.path().join("pair");
    assert!(run(&["align", s(&k[0]), s(&k[1]), "-o", s(&out)])
        .status
        .success());
    let (a, b) = (
        svg::read_svg(&out.join("a.svg")).unwrap(),
        svg::read_svg(&out.join("b.svg")).unwrap(),
    );
    let count = |d: &warpmorph_vector::Drawing| d.shapes[0].subpaths[0].segs.len();
    assert_eq!(count(&a), count(&b));
    assert!(out.join("pair.png").exists());
}

#[test]
fn align_shows_exactly_the_pairing_the_tween_interpolates() {
    use warpmorph_vector::align::align;
    use warpmorph_vector::tween::{MatchOptions, Tween};
    use warpmorph_vector::Drawing;
    let k = keys();
    let d: Vec<Drawing> = k.iter().map(|p| svg::read_svg(p).unwrap()).collect();
    // Ids (the dot), different outline counts and a hole (the frame), in both orders.
    for (a, b) in [(&d[0], &d[2]), (&d[2], &d[1]), (&d[1], &d[0])] {
        let opts = MatchOptions::default();
        let al = align(a, b, opts);
        let tw = Tween::new(
            vec![a.clone(), b.clone()],
            vec![0.0, 1.0],
            vec![warpmorph_core::Ease::Linear],
            opts,
        )
        .unwrap();
        for (t, side) in [(1e-12, &al.a), (1.0 - 1e-12, &al.b)] {
            let mid = tw.at(t);
            assert_eq!(mid.shapes.len(), side.shapes.len());
            for (x, y) in mid.shapes.iter().zip(&side.shapes) {
                assert_eq!(x.id, y.id);
                assert_eq!(x.subpaths.len(), y.subpaths.len());
                // The in-between passes through align's vertices (within the refit's
                // tolerance; exactly where both outlines have one structure).
                for (p, q) in x.subpaths.iter().zip(&y.subpaths) {
                    let curve = p.flatten(0.001);
                    for v in std::iter::once(q.start).chain(q.segs.iter().map(|g| g.end())) {
                        let near = distance_to_curve(&curve, v);
                        assert!(
                            near <= warpmorph_vector::tween::FIT_TOLERANCE + 1e-6,
                            "{near}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn later_keys_of_another_size_are_fitted_to_the_first_canvas_with_a_warning() {
    let d = tmp();
    let out = d.path().join("f");
    let repro = crate::common::root().join("tests/data/repro");
    let r = run(&[
        "tween",
        s(&repro.join("key64.svg")),
        s(&repro.join("key128x96.svg")),
        "-n",
        "5",
        "--out",
        s(&out),
        "--svg",
        "--background",
        "#ff8000",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("key128x96.svg: its canvas is 128 x 96") && err.contains("scaled by 0.5"),
        "{err}"
    );
    // Every frame, the last key's included, is the first key's size.
    for k in 0..5 {
        let img = image::open(out.join(format!("frame_{k:04}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (64, 64), "frame {k}");
    }
    // The last frame is the second key scaled by 1/2 and centred (vertically: 64 - 48 = 16, so
    // 8 px above and below), on the background.
    let mut key = svg::read_svg(&repro.join("key128x96.svg")).unwrap();
    key.transform(&warpmorph_core::geom::Affine::new([
        0.5, 0.0, 0.0, 0.0, 0.5, 8.0,
    ]));
    (key.width, key.height) = (64.0, 64.0);
    let want = render(&key, Some([1.0, 0.5, 0.0, 1.0]));
    let got = image::open(out.join("frame_0004.png")).unwrap().to_rgba8();
    assert!(got == want, "the last frame is the fitted key");
    // --background is in the SVG frames too: rendering the SVG frame gives the PNG frame.
    for k in [0, 2, 4] {
        let (off, _) = svg_frame_against_png(&out, k, 1);
        assert!(
            off == 0,
            "frame {k}: {off} pixels differ between the SVG and PNG frames"
        );
    }
}

#[test]
fn gradients_interpolate_and_svg_frames_keep_paint_strokes_and_layers() {
    let d = tmp();
    let out = d.path().join("f");
    let fid = crate::common::root().join("tests/data/fidelity");
    // Two keys with gradients, strokes in viewBox units and layers: the SVG frames, read back,
    // render as the PNG frames (so gradients, strokes and groups survive the round trip).
    let r = run(&[
        "tween",
        s(&fid.join("gradients.svg")),
        s(&fid.join("gradients.svg")),
        "-n",
        "3",
        "--out",
        s(&out),
        "--svg",
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for k in 0..3 {
        let (off, png) = svg_frame_against_png(&out, k, 2);
        assert!(
            off * 200 <= (png.width() * png.height()) as usize,
            "frame {k}: {off} pixels differ"
        );
    }
}

/// Two 40x40 squares on a full-canvas background rect; the path starts at the first square's
/// centroid and ends at the second's.
fn path_keys(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let key = |x: u32, c: &str| {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"256\" height=\"256\"><rect id=\"bg\" width=\"256\" height=\"256\" fill=\"#eeeeee\"/><rect id=\"sq\" x=\"{x}\" y=\"180\" width=\"40\" height=\"40\" fill=\"{c}\"/></svg>"
        )
    };
    let (a, b) = (dir.join("a.svg"), dir.join("b.svg"));
    std::fs::write(&a, key(20, "red")).unwrap();
    std::fs::write(&b, key(196, "blue")).unwrap();
    (a, b)
}

#[test]
fn a_motion_path_carries_only_what_moves_and_its_keys_are_exact() {
    let d = tmp();
    let (a, b) = path_keys(d.path());
    let out = d.path().join("f");
    let path = "M 40 200 C 40 40 216 40 216 200";
    let r = run(&[
        "tween",
        s(&a),
        s(&b),
        "--path",
        path,
        "-n",
        "9",
        "--no-orient",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let frame = |k: usize| {
        image::open(out.join(format!("frame_{k:04}.png")))
            .unwrap()
            .to_rgba8()
    };
    // Both keys exactly: the path passes through the square's centroid at both ends.
    assert!(
        frame(0) == render(&svg::read_svg(&a).unwrap(), None),
        "frame 0 is key A"
    );
    assert!(
        frame(8) == render(&svg::read_svg(&b).unwrap(), None),
        "frame 8 is key B"
    );
    // The background stays: every frame is grey but for the square (and its anti-aliased rim).
    for k in 0..9 {
        let f = frame(k);
        let other = f.pixels().filter(|p| p.0 != [238, 238, 238, 255]).count();
        assert!((40 * 40..=41 * 41).contains(&other), "frame {k}: {other}");
    }
    // Half way the square's centre is on the path's midpoint: x = 128, y = 200 - 0.75 * 160.
    let f = frame(4);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (x, y, p) in f.enumerate_pixels() {
        if p.0 != [238, 238, 238, 255] {
            xs.push(x as f64);
            ys.push(y as f64);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64 + 0.5;
    assert!(
        (mean(&xs) - 128.0).abs() < 1.0 && (mean(&ys) - 80.0).abs() < 1.5,
        "{} {}",
        mean(&xs),
        mean(&ys)
    );
    // --path-ids chooses the riders: naming the background moves it and leaves the square.
    let out2 = d.path().join("g");
    let r = run(&[
        "tween",
        s(&a),
        s(&a),
        "--path",
        "M 128 128 L 148 128",
        "--path-ids",
        "bg",
        "-n",
        "3",
        "--out",
        s(&out2),
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let f = image::open(out2.join("frame_0001.png")).unwrap().to_rgba8();
    assert_eq!(f.get_pixel(5, 5)[3], 0, "the background moved right by 10");
    assert_eq!(
        f.get_pixel(40, 200).0,
        [255, 0, 0, 255],
        "the square stayed"
    );
    let r = run(&[
        "tween",
        s(&a),
        s(&b),
        "--path",
        path,
        "--path-ids",
        "nope",
        "--out",
        s(&d.path().join("h")),
    ]);
    assert_bad(
        &r,
        &["--path-ids nope: no element or group"],
        &d.path().join("h"),
    );
}

/// An in-between of outlines of different structure (the sample circle, 4 cubics, and star,
/// 10 lines) is refitted: at most 40 segments, every interpolated vertex within 0.1 unit.
#[test]
fn in_betweens_of_different_structures_are_compact_smooth_cubics() {
    use warpmorph_vector::tween::{pair_shapes, MatchOptions, SubPair, Tween};
    let k = keys();
    let (a, b) = (svg::read_svg(&k[0]).unwrap(), svg::read_svg(&k[1]).unwrap());
    let pairs = pair_shapes(&a, &b, MatchOptions::default());
    let SubPair::Matched(m) = &pairs[0].subs[0] else {
        panic!("a circle and a star have different structures");
    };
    let tween = Tween::new(
        vec![a.clone(), b.clone()],
        vec![0.0, 1.0],
        vec![warpmorph_core::ease::Ease::Linear],
        MatchOptions::default(),
    )
    .unwrap();
    for t in [0.1, 0.5, 0.9] {
        let d = tween.at(t);
        let sp = &d.shapes[0].subpaths[0];
        assert!(sp.segs.len() <= 40, "t = {t}: {} segments", sp.segs.len());
        let curve = sp.flatten(0.001);
        let worst =
            m.a.iter()
                .zip(&m.b)
                .map(|(p, q)| {
                    let v = p.lerp(*q, t);
                    distance_to_curve(&curve, v)
                })
                .fold(0.0, f64::max);
        assert!(
            worst <= 0.1 + 1e-9,
            "t = {t}: a vertex is {worst} from the curve"
        );
        let mut before = d.clone();
        let pts: Vec<_> = m.a.iter().zip(&m.b).map(|(p, q)| p.lerp(*q, t)).collect();
        before.shapes[0].subpaths[0] = warpmorph_vector::Subpath::polyline(&pts, true);
        eprintln!(
            "t = {t}: {} segments (polyline: {}), max deviation {worst:.4}, SVG {} bytes (polyline: {})",
            sp.segs.len(),
            pts.len(),
            svg::write_svg(&d).len(),
            svg::write_svg(&before).len()
        );
    }
}
