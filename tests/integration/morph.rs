//! Morph sequences: end frames equal the inputs; in-betweens blend and move as specified.

use crate::common::{on_threads, pattern, random_points, Rng};
use warpmorph_core::ease::Ease;
use warpmorph_core::geom::Point;
use warpmorph_core::mesh::{border_points, Mesh};
use warpmorph_core::{BlendSpace, Filter, Morph, MorphSettings, Sampling};

fn setup(alpha: bool) -> (image::RgbaImage, image::RgbaImage, Mesh) {
    let (w, h) = (120u32, 90u32);
    let a = pattern(w, h, alpha);
    let mut b = pattern(w, h, alpha);
    image::imageops::flip_horizontal_in_place(&mut b);
    let mut rng = Rng::new(21);
    let mut pa = random_points(&mut rng, 20, w, h, 4.0);
    let mut pb: Vec<Point> = pa
        .iter()
        .map(|p| Point::new(p.x + rng.range(-3.0, 3.0), p.y + rng.range(-3.0, 3.0)))
        .map(|p| {
            Point::new(
                p.x.clamp(1.0, w as f64 - 2.0),
                p.y.clamp(1.0, h as f64 - 2.0),
            )
        })
        .collect();
    pa.extend(border_points(w, h));
    pb.extend(border_points(w, h));
    (a, b, Mesh::for_morph(pa, pb).unwrap())
}

#[test]
fn end_frames_equal_the_inputs_byte_for_byte() {
    for alpha in [false, true] {
        for (warp_ease, dissolve_ease) in [
            (Ease::Linear, Ease::Linear),
            (Ease::Smooth, Ease::EASE_IN_OUT),
            (
                "cubic-bezier(0.2,-0.5,0.8,1.5)".parse().unwrap(),
                Ease::EASE_OUT,
            ),
        ] {
            let (a, b, mesh) = setup(alpha);
            let settings = MorphSettings {
                warp_ease,
                dissolve_ease,
                sampling: Sampling {
                    filter: Filter::Bicubic,
                    ..Sampling::default()
                },
                blend: BlendSpace::Linear,
            };
            let m = Morph::new(a.clone(), b.clone(), mesh, settings).unwrap();
            assert!(m.at(0.0).unwrap() == a, "t=0, alpha {alpha}");
            assert!(m.at(1.0).unwrap() == b, "t=1, alpha {alpha}");
        }
    }
}

#[test]
fn a_morph_between_equal_point_sets_is_a_cross_dissolve() {
    let (a, b, mesh) = setup(false);
    let same = mesh.points_a().to_vec();
    let fixed = mesh.with_points_b(same).unwrap();
    let m = Morph::new(a.clone(), b.clone(), fixed, MorphSettings::default()).unwrap();
    let t = 0.3;
    let f = m.at(t).unwrap();
    for (x, y, p) in f.enumerate_pixels() {
        for c in 0..3 {
            let want = (1.0 - t) * a.get_pixel(x, y)[c] as f64 + t * b.get_pixel(x, y)[c] as f64;
            assert!(
                (p[c] as f64 - want).abs() <= 0.5 + 1e-4,
                "({x},{y}) c{c}: {} vs {want}",
                p[c]
            );
        }
    }
}

#[test]
fn frames_are_identical_on_one_and_two_threads() {
    let (a, b, mesh) = setup(true);
    let m = Morph::new(a, b, mesh, MorphSettings::default()).unwrap();
    for t in [0.25, 0.5, 0.77] {
        let one = on_threads(1, || m.at(t).unwrap());
        let two = on_threads(2, || m.at(t).unwrap());
        assert!(one == two, "t={t}");
    }
}

#[test]
fn in_between_points_follow_the_warp_ease() {
    let (_, _, mesh) = setup(false);
    let e = Ease::Smooth;
    let t = 0.2;
    let p = mesh.points_at(e.apply(t));
    let (a, b) = (mesh.points_a()[0], mesh.points_b()[0]);
    let bt = 3.0 * t * t * (1.0 - t) + t * t * t;
    let want = Point::new(a.x + (b.x - a.x) * bt, a.y + (b.y - a.y) * bt);
    assert!(p[0].distance(want) < 1e-12);
}

/// A shift by `k` pixels along x: a map of this test's own, not one of the library's.
struct ShiftX(f64);

impl warpmorph_core::Map for ShiftX {
    fn apply(&self, p: Point) -> Option<Point> {
        Some(Point::new(p.x + self.0, p.y))
    }
    fn kind(&self) -> &'static str {
        "shift"
    }
}

/// The shifts from none (t = 0) to `k` pixels (t = 1).
struct Shifts(f64);

impl warpmorph_core::Timed for Shifts {
    type Output = ShiftX;
    fn at(&self, t: f64) -> ShiftX {
        ShiftX(self.0 * t)
    }
}

/// A morph moved by a map defined here: B is A shifted 6 px right, A is carried by shifts of
/// 6t and B by -6(1 - t), so every in-between frame is A shifted by 6t — exactly so at t = 0.5,
/// where both sides read whole pixels — and the ends are the inputs.
#[test]
fn a_map_of_the_callers_own_morphs_through_the_same_engine() {
    let (w, h) = (96u32, 40u32);
    let a = pattern(w, h, false);
    let b = image::RgbaImage::from_fn(w, h, |x, y| *a.get_pixel(x.saturating_sub(6), y));
    let geometry = warpmorph_core::MapPair::new(Shifts(6.0), Shifts(-6.0));
    let m = Morph::new(a.clone(), b.clone(), geometry, MorphSettings::default()).unwrap();
    assert_eq!(m.geometry().kind(), "maps");
    assert!(m.at(0.0).unwrap() == a && m.at(1.0).unwrap() == b);
    let mid = m.at(0.5).unwrap();
    for y in 0..h {
        for x in 9..w - 9 {
            assert_eq!(mid.get_pixel(x, y), a.get_pixel(x - 3, y), "({x}, {y})");
        }
    }
    let one = on_threads(1, || m.at(0.3).unwrap());
    let two = on_threads(2, || m.at(0.3).unwrap());
    assert!(one == two);
}
