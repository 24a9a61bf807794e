//! Identities that cannot pass by a copy shortcut: the image blended with itself at d = 0.5
//! through identity maps runs the whole sampling, blending and rounding path of every filter,
//! edge mode, alpha kind and blend space, and must return the input. (Fully transparent pixels
//! come back as (0, 0, 0, 0): premultiplied alpha keeps no colour under alpha 0.) The fast
//! kernel in use is the one the environment selects: CI runs these tests again with
//! `WARPMORPH_KERNEL=portable`.

use crate::common::{pattern, random_points, Rng};
use image::RgbaImage;
use std::borrow::Cow;
use warpmorph_core::geom::{Grid, Point};
use warpmorph_core::mesh::{border_points, delaunay};
use warpmorph_core::morph::{MorphGeometry, MorphSettings};
use warpmorph_core::raster::{draw_pair, PairPlan};
use warpmorph_core::warp::mls::MlsKind;
use warpmorph_core::warp::Scattered;
use warpmorph_core::warp::ScatteredMorph;
use warpmorph_core::{BlendSpace, EdgeMode, Filter, Morph, Sampling, Source};

pub(crate) fn normalised(img: &RgbaImage) -> RgbaImage {
    let mut out = img.clone();
    for p in out.pixels_mut() {
        if p[3] == 0 {
            p.0 = [0; 4];
        }
    }
    out
}

fn first_difference(a: &RgbaImage, b: &RgbaImage) -> String {
    a.enumerate_pixels()
        .zip(b.pixels())
        .find(|((_, _, p), q)| p != q)
        .map(|((x, y, p), q)| format!("({x}, {y}): {:?} vs {:?}", p.0, q.0))
        .unwrap_or_default()
}

#[test]
fn an_image_blended_with_itself_through_identity_maps_is_itself() {
    let (w, h) = (61u32, 47u32);
    let mut rng = Rng::new(8);
    let mut pts = random_points(&mut rng, 20, w, h, 2.0);
    pts.extend(border_points(w, h));
    let tris = delaunay(&pts).unwrap();
    for alpha in [false, true] {
        let mut img = pattern(w, h, alpha);
        if alpha {
            img.put_pixel(3, 3, image::Rgba([200, 100, 50, 0]));
            img.put_pixel(4, 3, image::Rgba([255, 255, 255, 1]));
        }
        let src = Source::new(&img);
        for filter in [Filter::Nearest, Filter::Bilinear, Filter::Bicubic] {
            for edge in [EdgeMode::Clamp, EdgeMode::Transparent, EdgeMode::Reflect] {
                for space in [BlendSpace::Srgb, BlendSpace::Linear] {
                    let mut out = RgbaImage::new(w, h);
                    let sampling = Sampling { filter, edge };
                    let plan = PairPlan::Shared {
                        dst: Cow::Borrowed(&pts),
                        triangles: Cow::Borrowed(&tris),
                        lattice: None,
                        src_a: Cow::Borrowed(&pts),
                        src_b: Cow::Borrowed(&pts),
                    };
                    draw_pair(&src, &src, plan, (0.5, space), sampling, &mut out).unwrap();
                    let want = normalised(&img);
                    assert!(
                        out == want,
                        "alpha {alpha}, {filter}, {edge}, {space:?}: {}",
                        first_difference(&out, &want)
                    );
                }
            }
        }
    }
}

#[test]
fn morphs_of_an_image_into_itself_are_the_image_at_every_time_and_method() {
    let (w, h) = (64u32, 48u32);
    let img = pattern(w, h, false);
    let mut rng = Rng::new(5);
    let mut pts = random_points(&mut rng, 12, w, h, 4.0);
    pts.extend(border_points(w, h));
    let grid = Grid::regular(w, h, 4, 3).unwrap();
    let mut maps: Vec<(String, Box<dyn MorphGeometry>)> = [
        Scattered::Tps { smooth: 0.0 },
        Scattered::Mls {
            kind: MlsKind::Rigid,
            alpha: 1.0,
        },
        Scattered::Mls {
            kind: MlsKind::Affine,
            alpha: 1.0,
        },
    ]
    .into_iter()
    .map(|method| {
        let m = ScatteredMorph::new(pts.clone(), pts.clone(), method, None).unwrap();
        (format!("{method}"), Box::new(m) as Box<dyn MorphGeometry>)
    })
    .collect();
    maps.push((
        "grid".into(),
        Box::new(warpmorph_core::warp::spline::sampled_mesh(&grid, &grid, 5).unwrap()),
    ));
    maps.push((
        "triangles".into(),
        Box::new(warpmorph_core::mesh::Mesh::for_morph(pts.clone(), pts.clone()).unwrap()),
    ));
    for (name, map) in maps {
        let m = Morph::new(img.clone(), img.clone(), map, MorphSettings::default()).unwrap();
        for t in [0.25, 0.5, 0.9] {
            let f = m.at(t).unwrap();
            assert!(f == img, "{name} t = {t}: {}", first_difference(&f, &img));
        }
    }
}

#[test]
fn a_deformer_that_moves_nothing_noticeable_draws_the_image_unchanged() {
    // A lattice moved by 1e-12 px is not recognised as the identity, so the mesh is sampled.
    let img = pattern(50, 40, true);
    let rest = Grid::regular(50, 40, 3, 3).unwrap();
    let mut points = rest.points().to_vec();
    points[4] = Point::new(points[4].x + 1e-12, points[4].y);
    let moved = Grid::new(3, 3, points).unwrap();
    let lattice = warpmorph_core::deform::Lattice::new(rest, moved).unwrap();
    let out = warpmorph_core::warp_image(&img, &lattice, &Default::default()).unwrap();
    let want = normalised(&img);
    assert!(out == want, "{}", first_difference(&out, &want));
}
