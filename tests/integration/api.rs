//! Every public constructor of the library fed bad input (NaN, empty, mismatched sizes, 0x0)
//! answers with an error, never a panic; the drawing entry points take degenerate images and
//! plans without panicking.

use image::RgbaImage;
use std::panic::{catch_unwind, AssertUnwindSafe};
use warpmorph_core::deform::Frame;
use warpmorph_core::flow::{Flow, FlowMorph, FlowSettings};
use warpmorph_core::geom::Segment;
use warpmorph_core::mesh::Correspondence;
use warpmorph_core::physics::{
    BodyMesh, Carry, Material, Pin, Rubber, RubberSettings, Sim, SimSettings,
};
use warpmorph_core::raster::{draw_pair, PairPlan};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::warp::lines::{LineParams, LinesMorph};
use warpmorph_core::warp::ScatteredMorph;
use warpmorph_core::*;

const NAN: f64 = f64::NAN;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn square() -> Vec<Point> {
    vec![p(0.0, 0.0), p(10.0, 0.0), p(10.0, 10.0), p(0.0, 10.0)]
}

fn with_nan() -> Vec<Point> {
    vec![p(0.0, 0.0), p(NAN, 0.0), p(10.0, 10.0), p(0.0, 10.0)]
}

/// Runs `f`, which must not panic and must give `Err` with a one-line message (a script
/// error's first line, which the caret display follows); `what` names the case.
fn refused<T, E: std::fmt::Display>(what: &str, f: impl FnOnce() -> Result<T, E>) -> String {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(_)) => panic!("{what}: accepted"),
        Ok(Err(e)) => {
            let msg = e.to_string();
            let first = msg.lines().next().unwrap_or("");
            assert!(!first.is_empty(), "{what}: message {msg:?}");
            let script = what.starts_with("compile_str");
            assert!(script || !msg.contains('\n'), "{what}: message {msg:?}");
            msg
        }
        Err(_) => panic!("{what}: panicked"),
    }
}

/// Runs `f`, which must not panic (it may succeed or fail).
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) {
    if catch_unwind(AssertUnwindSafe(f)).is_err() {
        panic!("{what}: panicked");
    }
}

#[test]
fn geometry_constructors_refuse_bad_input() {
    refused("Grid::new empty", || Grid::new(0, 0, Vec::new()));
    refused("Grid::new count", || Grid::new(3, 3, square()));
    refused("Grid::new NaN", || Grid::new(2, 2, with_nan()));
    refused("Grid::regular 1 column", || Grid::regular(10, 10, 1, 4));
    let g = Grid::regular(11, 11, 2, 2).unwrap();
    refused("Grid::lerp sizes", || {
        g.lerp(&Grid::regular(11, 11, 3, 3).unwrap(), 0.5)
    });
    refused("Grid::map_points NaN", || g.map_points(|_| p(NAN, 0.0)));
    refused("Mesh::new mismatched", || {
        Mesh::new(square(), square()[..3].to_vec(), vec![])
    });
    refused("Mesh::new index", || {
        Mesh::new(square(), square(), vec![[0, 1, 9]])
    });
    refused("Mesh::new NaN", || {
        Mesh::new(with_nan(), square(), vec![[0, 1, 2]])
    });
    refused("Mesh::for_morph empty", || {
        Mesh::for_morph(Vec::new(), Vec::new())
    });
    refused("Mesh::for_morph NaN", || {
        Mesh::for_morph(with_nan(), square())
    });
    refused("Mesh::for_warp collinear", || {
        let line = vec![p(0.0, 0.0), p(1.0, 1.0), p(2.0, 2.0)];
        Mesh::for_warp(line.clone(), line)
    });
    refused("Plan::new mismatched", || {
        Plan::new(square(), Vec::new(), vec![])
    });
    refused("Plan::new index", || {
        Plan::new(square(), square(), vec![[0, 4, 1]])
    });
    refused("Plan::lattice shape", || {
        Plan::lattice(3, 3, square(), square())
    });
    refused("Correspondence counts", || {
        let a = PointFile::parse("1 1\n5 1\n1 5\n", "a.txt").unwrap();
        let b = PointFile::parse("1 1\n5 1\n", "b.txt").unwrap();
        Correspondence::new(a, b)
    });
    refused("Correspondence lines", || {
        let mut a = PointFile::parse("1 1\n5 1\n1 5\n", "a.txt").unwrap();
        a.lines.clear();
        Correspondence::new(a.clone(), a)
    });
    refused("PointFile NaN", || PointFile::parse("1 NaN\n", "n.txt"));
    refused("PointFile empty", || PointFile::parse("", "e.txt"));
}

#[test]
fn map_constructors_refuse_bad_input() {
    refused("Lattice sizes", || {
        Lattice::new(
            Grid::regular(9, 9, 2, 2).unwrap(),
            Grid::regular(9, 9, 3, 3).unwrap(),
        )
    });
    refused("Frame NaN", || {
        Frame::new(p(NAN, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0))
    });
    refused("Frame degenerate", || {
        Frame::new(p(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0))
    });
    let frame = Frame::new(p(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(0.0, 10.0)).unwrap();
    refused("Ffd count", || {
        Ffd::new(frame, 1, 1, square()[..3].to_vec())
    });
    refused("Ffd NaN", || Ffd::new(frame, 1, 1, with_nan()));
    refused("Ffd degree 0", || {
        Ffd::new(frame, 0, 1, vec![p(0.0, 0.0), p(0.0, 1.0)])
    });
    refused("PolylineDeform empty", || {
        PolylineDeform::new(Vec::new(), Vec::new())
    });
    refused("PolylineDeform mismatched", || {
        PolylineDeform::new(square(), square()[..2].to_vec())
    });
    refused("PolylineDeform NaN", || {
        PolylineDeform::new(with_nan(), square())
    });
    refused("Pull NaN", || {
        Pull::new(p(NAN, 0.0), Vec2::new(1.0, 0.0), 3.0, 1.0, false)
    });
    refused("Pull range -1", || {
        Pull::new(p(0.0, 0.0), Vec2::new(1.0, 0.0), -1.0, 1.0, false)
    });
    refused("Pull power NaN", || {
        Pull::new(p(0.0, 0.0), Vec2::new(1.0, 0.0), 3.0, NAN, false)
    });
    let tps = Scattered::Tps { smooth: 0.0 };
    refused("ScatteredWarp empty", || {
        ScatteredWarp::new(Vec::new(), Vec::new(), tps)
    });
    refused("ScatteredWarp mismatched", || {
        ScatteredWarp::new(square(), square()[..3].to_vec(), tps)
    });
    refused("ScatteredWarp NaN", || {
        ScatteredWarp::new(with_nan(), square(), tps)
    });
    refused("ScatteredWarp smoothing NaN", || {
        ScatteredWarp::new(square(), square(), Scattered::Tps { smooth: NAN })
    });
    refused("ScatteredMorph NaN", || {
        ScatteredMorph::new(square(), with_nan(), tps, None)
    });
    refused("SplineWarp sizes", || {
        SplineWarp::new(
            Grid::regular(9, 9, 2, 2).unwrap(),
            Grid::regular(9, 9, 3, 2).unwrap(),
        )
    });
    let seg = |a: f64| Segment::new(p(a, 0.0), p(a, 10.0));
    refused("LinesWarp empty", || {
        LinesWarp::new(Vec::new(), Vec::new(), LineParams::default())
    });
    refused("LinesWarp mismatched", || {
        LinesWarp::new(
            vec![seg(1.0)],
            vec![seg(1.0), seg(2.0)],
            LineParams::default(),
        )
    });
    refused("LinesWarp NaN", || {
        LinesWarp::new(vec![seg(NAN)], vec![seg(1.0)], LineParams::default())
    });
    refused("LinesMorph zero length", || {
        let dot = Segment::new(p(1.0, 1.0), p(1.0, 1.0));
        LinesMorph::new(vec![dot], vec![dot], LineParams::default())
    });
    refused("Carry mismatched", || {
        Carry::new(square(), square()[..2].to_vec(), vec![[0, 1, 2]])
    });
    refused("Carry NaN", || {
        Carry::new(with_nan(), square(), vec![[0, 1, 2]])
    });
}

#[test]
fn image_constructors_refuse_bad_input() {
    let (a, empty) = (RgbaImage::new(16, 16), RgbaImage::new(0, 0));
    let mesh = Mesh::for_morph(square(), square()).unwrap();
    refused("Morph 0x0", || {
        Morph::new(
            empty.clone(),
            empty.clone(),
            mesh.clone(),
            MorphSettings::default(),
        )
    });
    refused("Morph sizes", || {
        Morph::new(
            a.clone(),
            RgbaImage::new(8, 8),
            mesh.clone(),
            MorphSettings::default(),
        )
    });
    refused("Morph::from_points NaN", || {
        Morph::from_points(
            a.clone(),
            a.clone(),
            &with_nan(),
            &square(),
            MorphSettings::default(),
        )
    });
    refused("Morph::from_points mismatched", || {
        Morph::from_points(
            a.clone(),
            a.clone(),
            &square(),
            &square()[..3],
            MorphSettings::default(),
        )
    });
    refused("KeyMorph empty", || KeyMorph::new(Vec::new(), Vec::new()));
    refused("KeyMorph times", || {
        let m = Morph::new(a.clone(), a.clone(), mesh.clone(), MorphSettings::default()).unwrap();
        KeyMorph::new(vec![m], vec![0.0, NAN])
    });
    refused("Flow 0x0", || Flow::new(0, 0, Vec::new(), Vec::new()));
    refused("Flow mismatched", || {
        Flow::new(2, 2, vec![0.0; 4], vec![0.0; 3])
    });
    refused("FlowMorph sizes", || {
        FlowMorph::new(Flow::zero(4, 4), Flow::zero(5, 4), 2)
    });
    refused("optical_flow 0x0", || {
        optical_flow(&empty, &empty, &FlowSettings::default())
    });
    refused("optical_flow sizes", || {
        optical_flow(&a, &RgbaImage::new(8, 8), &FlowSettings::default())
    });
    refused("suggest 0x0", || {
        warpmorph_core::suggest::suggest(&empty, &empty, &Default::default())
    });
    // A plan whose parts disagree, and sources of two sizes, drawn as a morph frame.
    let mut out = RgbaImage::new(16, 16);
    let (src, small) = (Source::new(&a), RgbaImage::new(8, 8));
    let bad = || PairPlan::Shared {
        dst: square().into(),
        triangles: vec![[0, 1, 7]].into(),
        lattice: None,
        src_a: square().into(),
        src_b: square().into(),
    };
    refused("draw_pair index", || {
        draw_pair(
            &src,
            &src,
            bad(),
            (0.5, BlendSpace::Srgb),
            Sampling::default(),
            &mut out,
        )
    });
    refused("draw_pair sources", || {
        let other = Source::new(&small);
        draw_pair(
            &src,
            &other,
            bad(),
            (0.5, BlendSpace::Srgb),
            Sampling::default(),
            &mut out,
        )
    });
    // Degenerate images through the drawing entry points: no panic.
    let pull = Pull::new(p(4.0, 4.0), Vec2::new(1.0, 0.0), 3.0, 1.0, false).unwrap();
    no_panic("warp_image 0x0", || {
        warp_image(&empty, &pull, &WarpSettings::default())
    });
    no_panic("warp_image 1x1", || {
        warp_image(&RgbaImage::new(1, 1), &pull, &WarpSettings::default())
    });
    no_panic("compare 0x0", || compare(&empty, &empty, 0));
}

#[test]
fn physics_constructors_refuse_bad_input() {
    refused("BodyMesh empty", || BodyMesh::from_polygons(&[], 2.0, &[]));
    refused("BodyMesh size 0", || {
        BodyMesh::from_polygons(&[square()], 0.0, &[])
    });
    refused("BodyMesh size NaN", || {
        BodyMesh::from_polygons(&[square()], NAN, &[])
    });
    refused("BodyMesh NaN", || {
        BodyMesh::from_polygons(&[with_nan()], 2.0, &[])
    });
    let far = (p(-1e6, -1e6), p(1e6, 1e6));
    let mesh = BodyMesh::from_polygons(&[square()], 4.0, &[]).unwrap();
    let sim =
        |body: Vec<u32>, pins: &[Pin], s: SimSettings| Sim::from_mesh(&mesh, body, pins, s, far);
    let n = mesh.points.len();
    refused("Sim mismatched bodies", || {
        sim(vec![0; 3], &[], SimSettings::default())
    });
    for (what, bad) in [
        (
            "Sim young NaN",
            Material {
                young: NAN,
                ..Material::default()
            },
        ),
        (
            "Sim young 0",
            Material {
                young: 0.0,
                ..Material::default()
            },
        ),
        (
            "Sim poisson 0.5",
            Material {
                poisson: 0.5,
                ..Material::default()
            },
        ),
        (
            "Sim density -1",
            Material {
                density: -1.0,
                ..Material::default()
            },
        ),
    ] {
        refused(what, || {
            sim(
                vec![0; n],
                &[],
                SimSettings {
                    material: bad,
                    ..SimSettings::default()
                },
            )
        });
    }
    refused("Sim scale 0", || {
        sim(
            vec![0; n],
            &[],
            SimSettings {
                px_per_metre: 0.0,
                ..SimSettings::default()
            },
        )
    });
    refused("Sim pin far", || {
        sim(
            vec![0; n],
            &[Pin::Point(p(9999.0, 0.0))],
            SimSettings::default(),
        )
    });
    refused("Sim pin NaN", || {
        sim(
            vec![0; n],
            &[Pin::Point(p(NAN, 0.0))],
            SimSettings::default(),
        )
    });
    refused("Sim pin rect empty", || {
        sim(
            vec![0; n],
            &[Pin::Rect {
                min: p(500.0, 500.0),
                max: p(600.0, 600.0),
            }],
            SimSettings::default(),
        )
    });
    let mut broken = mesh.clone();
    broken.triangles.push([0, 1, 9999]);
    refused("Sim mesh", || {
        Sim::from_mesh(
            &broken,
            vec![0; broken.points.len()],
            &[],
            SimSettings::default(),
            far,
        )
    });
    refused("Rubber no handle", || {
        Rubber::new(&mesh, &[], RubberSettings::default())
    });
    refused("Rubber handle", || {
        Rubber::new(&mesh, &[9999], RubberSettings::default())
    });
    refused("Rubber mesh", || {
        Rubber::new(&broken, &[0], RubberSettings::default())
    });
}

#[test]
fn vector_and_scene_constructors_refuse_bad_input() {
    use warpmorph_vector::{parse_svg, Drawing, Tween};
    refused("parse_svg empty", || parse_svg(b"", "e.svg", 1 << 20));
    refused("parse_svg garbage", || {
        parse_svg(b"\xff\xfe<svg", "g.svg", 1 << 20)
    });
    refused("parse_svg NaN size", || {
        parse_svg(
            br#"<svg xmlns="http://www.w3.org/2000/svg" width="NaN" height="4"/>"#,
            "n.svg",
            1 << 20,
        )
    });
    let empty = Drawing::new(10.0, 10.0, Vec::new());
    refused("Tween one key", || {
        Tween::new(
            vec![empty.clone()],
            vec![0.0],
            vec![Ease::Linear],
            Default::default(),
        )
    });
    refused("Tween times", || {
        Tween::new(
            vec![empty.clone(), empty.clone()],
            vec![0.0, NAN],
            vec![Ease::Linear],
            Default::default(),
        )
    });
    no_panic("render 0x0", || {
        warpmorph_vector::render(&Drawing::new(0.0, 0.0, Vec::new()), None)
    });
    no_panic("render NaN", || {
        warpmorph_vector::render(&Drawing::new(f32::NAN, 5.0, Vec::new()), None)
    });
    let dir = std::path::Path::new(".");
    refused("compile_str garbage", || {
        warpmorph_anim::compile_str("g.wm", "\u{0}\u{1} !!", dir)
    });
    refused("compile_str canvas 0", || {
        warpmorph_anim::compile_str("z.wm", "canvas 0 0\n", dir)
    });
    refused("compile_str NaN", || {
        warpmorph_anim::compile_str(
            "n.wm",
            "canvas 8 8\nlet x = 0 / 0\nshape a rect x 0 1 1\n",
            dir,
        )
    });
}
