//! SVG shapes under deformers: reading, identity, round trip through SVG, golden, errors.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::sample;
use warpmorph_core::deform::PolylineDeform;
use warpmorph_core::diff::compare;
use warpmorph_core::records::points::PointFile;
use warpmorph_io::ReadRecord;
use warpmorph_vector::{deform::deform_drawing, render::render, svg, Seg};

fn snake_chain() -> PolylineDeform {
    let rest = PointFile::read(&sample("snake-spine.txt")).unwrap().points;
    let bent = PointFile::read(&sample("snake-spine-bent.txt"))
        .unwrap()
        .points;
    PolylineDeform::new(rest, bent).unwrap()
}

#[test]
fn the_sample_svg_reads_with_its_curves_and_canvas() {
    let d = svg::read_svg(&sample("snake.svg")).unwrap();
    assert_eq!((d.width, d.height), (480.0, 240.0));
    let ids: Vec<&str> = d.shapes.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["body", "stripes", "head", "eye"]);
    assert!(d.shapes[0].subpaths[0]
        .segs
        .iter()
        .all(|s| matches!(s, Seg::Cubic(..))));
    assert_eq!(d.shapes[1].subpaths.len(), 5);
    assert!(d.shapes[1].style.fill.is_none() && d.shapes[1].style.stroke.is_some());
}

#[test]
fn identity_keeps_the_drawing_and_svg_output_round_trips() {
    let d = svg::read_svg(&sample("snake.svg")).unwrap();
    let rest = PointFile::read(&sample("snake-spine.txt")).unwrap().points;
    let same = PolylineDeform::new(rest.clone(), rest).unwrap();
    assert_eq!(deform_drawing(&d, &same, 0.25).unwrap(), d);
    let bent = deform_drawing(&d, &snake_chain(), 0.25).unwrap();
    let dir = tmp();
    let path = dir.path().join("bent.svg");
    std::fs::write(&path, svg::write_svg(&bent)).unwrap();
    let back = svg::read_svg(&path).unwrap();
    assert_eq!(back.shapes.len(), bent.shapes.len());
    let r = compare(&render(&bent, None), &render(&back, None), 1).unwrap();
    assert!(r.differing <= 20, "{r:?}");
}

#[test]
fn the_bent_snake_matches_its_golden_image() {
    let d = svg::read_svg(&sample("snake.svg")).unwrap();
    let bent = deform_drawing(&d, &snake_chain(), 0.25).unwrap();
    crate::golden::check_golden(
        "snake_polyline",
        &render(&bent, Some([0.957, 0.937, 0.882, 1.0])),
        1,
    );
}

#[test]
fn bad_svgs_are_refused_in_one_line() {
    let d = tmp();
    let (broken, empty) = (d.path().join("broken.svg"), d.path().join("empty.svg"));
    std::fs::write(
        &broken,
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=",
    )
    .unwrap();
    std::fs::write(
        &empty,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"></svg>",
    )
    .unwrap();
    let out = d.path().join("o.png");
    for (file, needle) in [(&broken, "cannot read SVG"), (&empty, "no drawable path")] {
        let r = run(&[
            "deform",
            s(file),
            "--pull",
            "1,1",
            "--by",
            "1,0",
            "-o",
            s(&out),
        ]);
        assert_bad(&r, &[needle], &out);
    }
}

#[test]
fn shapes_are_moved_by_tps_mls_and_spline_warps_too() {
    let d = tmp();
    let drawing = d.path().join("tri.svg");
    std::fs::write(
        &drawing,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="80"><path d="M20 20 L50 50 L30 60 Z" fill="#204080"/></svg>"##,
    )
    .unwrap();
    let (from, to) = (d.path().join("from.txt"), d.path().join("to.txt"));
    std::fs::write(&from, "20 20\n50 50\n30 60\n80 10\n").unwrap();
    std::fs::write(&to, "22 18\n60 55\n30 62\n80 10\n").unwrap();
    let out = d.path().join("moved.svg");
    for method in ["tps", "mls-rigid", "mls-affine", "triangles"] {
        let r = run(&[
            "deform",
            s(&drawing),
            "--method",
            method,
            "--from",
            s(&from),
            "--to",
            s(&to),
            "-o",
            s(&out),
        ]);
        assert!(
            r.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let moved = svg::read_svg(&out).unwrap();
        let sp = &moved.shapes[0].subpaths[0];
        let pts: Vec<_> = std::iter::once(sp.start)
            .chain(sp.segs.iter().map(|g| g.end()))
            .collect();
        // Every method sends a control point exactly to its target.
        let target = warpmorph_core::geom::Point::new(60.0, 55.0);
        let nearest = pts
            .iter()
            .map(|p| p.distance(target))
            .fold(f64::MAX, f64::min);
        assert!(
            nearest < 1e-6,
            "{method}: nearest vertex {nearest} from (60, 55)"
        );
    }
    // A spline grid warp of the canvas.
    let (ga, gb) = (d.path().join("ga.txt"), d.path().join("gb.txt"));
    std::fs::write(&ga, "grid 2 2\n0 0\n100 0\n0 80\n100 80\n").unwrap();
    std::fs::write(&gb, "grid 2 2\n0 0\n110 0\n0 80\n100 90\n").unwrap();
    let r = run(&[
        "deform",
        s(&drawing),
        "--from-grid",
        s(&ga),
        "--to-grid",
        s(&gb),
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(svg::read_svg(&out).unwrap() != svg::read_svg(&drawing).unwrap());
}

/// Polyline deformation is continuous across the spine's joints: points on a small circle
/// around each joint (where the nearest segment changes) move without a jump, so the bent
/// snake has no notch or wedge; its outlines do not cross themselves (no back-tracking loop)
/// and carry no near-duplicate vertices.
#[test]
fn the_bent_snake_has_no_crack_loop_or_duplicate_vertex() {
    use warpmorph_core::map::Map;
    let deform = snake_chain();
    let rest = PointFile::read(&sample("snake-spine.txt")).unwrap().points;
    for &j in &rest[1..rest.len() - 1] {
        for radius in [5.0, 15.0, 30.0] {
            let ring: Vec<_> = (0..=720)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::TAU / 720.0;
                    deform
                        .apply(warpmorph_core::geom::Point::new(
                            j.x + radius * a.cos(),
                            j.y + radius * a.sin(),
                        ))
                        .unwrap()
                })
                .collect();
            let step = std::f64::consts::TAU * radius / 720.0;
            let jump = ring
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .fold(0.0, f64::max);
            assert!(
                jump < 4.0 * step,
                "joint {j:?}, radius {radius}: a jump of {jump} (step {step})"
            );
        }
    }
    let d = svg::read_svg(&sample("snake.svg")).unwrap();
    let bent = deform_drawing(&d, &deform, 0.25).unwrap();
    for shape in &bent.shapes {
        for sp in &shape.subpaths {
            let mut pts: Vec<_> = std::iter::once(sp.start)
                .chain(sp.segs.iter().map(Seg::end))
                .collect();
            if sp.closed {
                pts.push(sp.start);
            }
            for w in pts.windows(2) {
                assert!(
                    w[0].distance(w[1]) > 1e-3,
                    "{}: near-duplicate vertices {w:?}",
                    shape.id
                );
            }
            let n = pts.len() - 1;
            let cross = |a: warpmorph_core::geom::Point,
                         b: warpmorph_core::geom::Point,
                         c: warpmorph_core::geom::Point,
                         d: warpmorph_core::geom::Point| {
                let o =
                    |p: warpmorph_core::geom::Point,
                     q: warpmorph_core::geom::Point,
                     r: warpmorph_core::geom::Point| (q - p).cross(r - p);
                o(a, b, c) * o(a, b, d) < 0.0 && o(c, d, a) * o(c, d, b) < 0.0
            };
            for i in 0..n {
                for k in i + 2..n {
                    if sp.closed && i == 0 && k == n - 1 {
                        continue;
                    }
                    assert!(
                        !cross(pts[i], pts[i + 1], pts[k], pts[k + 1]),
                        "{}: the outline crosses itself (edges {i} and {k})",
                        shape.id
                    );
                }
            }
        }
    }
}

/// Raster images are resampled through the deformer: a TPS through points all moved by (6, 4)
/// (a translation, which TPS reproduces) draws the image 6 px right and 4 px down.
#[test]
fn deformers_resample_raster_images() {
    use warpmorph_core::geom::Point;
    use warpmorph_core::warp::{Scattered, ScatteredWarp};
    let svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"96\" height=\"96\"><image x=\"10\" y=\"10\" width=\"64\" height=\"64\" href=\"{}\"/></svg>",
        sample("cat.png").display()
    );
    let d = warpmorph_vector::svg::parse_svg(svg.as_bytes(), "img.svg", 1 << 20).unwrap();
    let from: Vec<Point> = [
        (0.0, 0.0),
        (96.0, 0.0),
        (96.0, 96.0),
        (0.0, 96.0),
        (40.0, 50.0),
    ]
    .iter()
    .map(|&(x, y)| Point::new(x, y))
    .collect();
    let to: Vec<Point> = from
        .iter()
        .map(|p| Point::new(p.x + 6.0, p.y + 4.0))
        .collect();
    let warp = ScatteredWarp::new(from, to, Scattered::Tps { smooth: 0.0 }).unwrap();
    let moved = deform_drawing(&d, &warp, 0.25).unwrap();
    let (before, after) = (render(&d, None), render(&moved, None));
    let mut worst = 0u8;
    for y in 12..72 {
        for x in 12..72 {
            let (p, q) = (before.get_pixel(x, y), after.get_pixel(x + 6, y + 4));
            worst = worst.max((0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap());
        }
    }
    assert!(
        worst <= 2,
        "the moved image differs by up to {worst} levels"
    );
    // Outside the moved image nothing is drawn.
    assert_eq!(after.get_pixel(12, 12)[3], 0);
}
