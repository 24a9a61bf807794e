//! SVG shapes under deformers: reading, identity, round trip through SVG, golden, errors.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::sample;
use warpmorph::deform::PolylineDeform;
use warpmorph::diff::compare;
use warpmorph::io::points::PointFile;
use warpmorph::shape::{deform::deform_drawing, render::render, svg, Seg};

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
        &crate::golden::crop(&render(&bent, Some([0.957, 0.937, 0.882, 1.0]))),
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
