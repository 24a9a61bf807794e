//! Golden images, compared whole through the project's own pixel diff, each with its own
//! tolerance: 0 where the whole path is integer or exactly rounded f64 (the fixed-point kernel,
//! nearest sampling), 1 level where f32 arithmetic of the general sampler or the SVG rasteriser
//! may round differently across machines. References are RGBA at the image's full size, stored
//! with the strongest PNG compression.
//!
//! `WARPMORPH_BLESS=1 cargo test` writes a candidate for every reference that is missing or
//! differs into `tests/golden/new/` (with a heat map of the difference beside it) and fails: a
//! reference changes only when someone looks at the candidate and moves it into `tests/golden/`
//! by hand. Nothing writes into `tests/golden/` itself. On a failure, expected / actual / heat
//! map land in `tests/output/` (git-ignored) and the first differing pixels are printed.

use crate::common::{root, sample};
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbaImage};
use warpmorph_core::diff::{compare, heatmap};
use warpmorph_core::geom::Point;
use warpmorph_core::mesh::{border_points, Mesh};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::warp::ScatteredMorph;
use warpmorph_core::{warp_image, Morph, MorphSettings, WarpSettings};
use warpmorph_io::image::{load, save_png};
use warpmorph_io::ReadRecord;

fn write_reference(path: &std::path::Path, img: &RgbaImage) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive)
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgba8,
        )
        .unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// Whether this run writes candidates for the references it does not match.
pub(crate) fn blessing() -> bool {
    std::env::var("WARPMORPH_BLESS").is_ok_and(|v| v == "1")
}

/// Compares `actual` with the reference `name` allowing `tolerance` levels per channel.
pub(crate) fn check_golden(name: &str, actual: &RgbaImage, tolerance: u8) {
    check_golden_with(name, actual, tolerance, 0)
}

/// [`check_golden`] allowing `max_differing` pixels beyond the tolerance (for nearest sampling,
/// where a position a hair either side of a pixel edge picks the neighbour).
pub(crate) fn check_golden_with(
    name: &str,
    actual: &RgbaImage,
    tolerance: u8,
    max_differing: usize,
) {
    let path = root().join("tests/golden").join(format!("{name}.png"));
    let expected = load(&path).ok().map(|l| l.image);
    let report = expected
        .as_ref()
        .and_then(|e| compare(e, actual, tolerance));
    if report.as_ref().is_some_and(|r| r.passes(max_differing)) {
        return;
    }
    if blessing() {
        let new = root().join("tests/golden/new");
        let candidate = new.join(format!("{name}.png"));
        write_reference(&candidate, actual);
        if let Some(heat) = expected
            .as_ref()
            .and_then(|e| heatmap(e, actual, tolerance))
        {
            save_png(&new.join(format!("{name}-diff.png")), &heat, false).unwrap();
        }
        panic!(
            "golden {name}: candidate written to {} ({}x{}); look at it (and its -diff.png), then move it into tests/golden/ by hand",
            candidate.display(),
            actual.width(),
            actual.height()
        );
    }
    let Some(expected) = expected else {
        panic!(
            "{}: no reference; WARPMORPH_BLESS=1 cargo test writes a candidate into tests/golden/new/",
            path.display()
        );
    };
    let Some(report) = report else {
        panic!(
            "{name}: the reference is {}x{} but the image is {}x{}",
            expected.width(),
            expected.height(),
            actual.width(),
            actual.height()
        );
    };
    let out = root().join("tests/output");
    std::fs::create_dir_all(&out).unwrap();
    save_png(&out.join(format!("{name}-expected.png")), &expected, true).unwrap();
    save_png(&out.join(format!("{name}-actual.png")), actual, true).unwrap();
    let heat = heatmap(&expected, actual, tolerance).unwrap();
    save_png(&out.join(format!("{name}-diff.png")), &heat, false).unwrap();
    let first: Vec<String> = expected
        .enumerate_pixels()
        .zip(actual.pixels())
        .filter(|((_, _, e), a)| (0..4).any(|c| e[c].abs_diff(a[c]) > tolerance))
        .take(5)
        .map(|((x, y, e), a)| format!("({x},{y}) {:?} vs {:?}", e.0, a.0))
        .collect();
    panic!(
        "{name}: {} of {} pixels differ by more than {tolerance} (at most {max_differing} may; max {}, psnr {:.2} dB), first {}; see tests/output/",
        report.differing,
        report.pixels,
        report.max,
        report.psnr,
        first.join(", ")
    );
}

fn points(name: &str) -> Vec<Point> {
    let mut p = PointFile::read(&sample(name)).unwrap().points;
    p.extend(border_points(512, 512));
    p
}

fn image(name: &str) -> RgbaImage {
    load(&sample(name)).unwrap().image
}

fn sample_mesh() -> Mesh {
    Mesh::for_morph(points("astronaut.txt"), points("cat.txt")).unwrap()
}

#[test]
fn sample_morph_midpoint_matches_its_golden_frame() {
    let m = Morph::new(
        image("astronaut.png"),
        image("cat.png"),
        sample_mesh(),
        MorphSettings::default(),
    )
    .unwrap();
    check_golden("morph_astronaut_cat_t050", &m.at(0.5).unwrap(), 0);
}

#[test]
fn a_morph_with_alpha_in_linear_light_matches_its_golden_frame() {
    // The astronaut fading out towards its corners, into the opaque cat, mixed in linear light.
    let mut a = image("astronaut.png");
    for (x, y, p) in a.enumerate_pixels_mut() {
        let d = ((x as f64 - 256.0).powi(2) + (y as f64 - 256.0).powi(2)).sqrt();
        p[3] = (255.0 * (1.0 - d / 380.0).clamp(0.0, 1.0)) as u8;
    }
    let settings = MorphSettings {
        blend: warpmorph_core::BlendSpace::Linear,
        ..MorphSettings::default()
    };
    let m = Morph::new(a, image("cat.png"), sample_mesh(), settings).unwrap();
    check_golden("morph_alpha_linear_t040", &m.at(0.4).unwrap(), 1);
}

#[test]
fn sample_overlay_matches_its_golden_image() {
    let mesh = sample_mesh();
    let (img, unnumbered) = warpmorph_vector::overlay::draw_overlay(
        &image("cat.png"),
        mesh.points_b(),
        mesh.triangles(),
        mesh.points_a().len() - 8,
        &[],
        warpmorph_vector::overlay::Labels::Auto,
    );
    assert_eq!(
        unnumbered, 0,
        "the sample's points all have room for their numbers"
    );
    check_golden("overlay_cat", &img, 1);
}

#[test]
fn sample_grid_warp_and_tps_morph_match_their_golden_images() {
    use warpmorph_core::records::grid::GridFile;
    use warpmorph_core::warp::{Scattered, SplineWarp};
    let grid = |n: &str| GridFile::read(&sample(n)).unwrap().grid;
    let warp = SplineWarp::new(grid("astronaut-grid.txt"), grid("cat-grid.txt")).unwrap();
    let warped = warp_image(&image("astronaut.png"), &warp, &WarpSettings::default()).unwrap();
    check_golden("mesh_warp_astronaut_to_cat_grid", &warped, 0);

    let map = ScatteredMorph::new(
        points("astronaut.txt"),
        points("cat.txt"),
        Scattered::Tps { smooth: 0.0 },
        None,
    )
    .unwrap();
    let m = Morph::new(
        image("astronaut.png"),
        image("cat.png"),
        map,
        MorphSettings::default(),
    )
    .unwrap();
    check_golden("tps_morph_astronaut_cat_t050", &m.at(0.5).unwrap(), 1);
}

/// The astronaut shrunk towards its centre by a thin-plate spline, so that the frame's edges
/// read beyond the source's: what each edge mode is for.
fn shrunk(sampling: warpmorph_core::Sampling) -> RgbaImage {
    use warpmorph_core::warp::{Scattered, ScatteredWarp};
    let from = points("astronaut.txt");
    let to: Vec<Point> = from
        .iter()
        .map(|p| {
            // A shrink with a ripple: an exactly affine 0.8 shrink would put a quarter of the
            // nearest-neighbour samples on pixel boundaries, where the last bit decides.
            Point::new(
                256.0 + (p.x - 256.0) * 0.8 + 3.0 * (p.y / 37.0).sin(),
                256.0 + (p.y - 256.0) * 0.8 + 10.0 + 3.0 * (p.x / 41.0).cos(),
            )
        })
        .collect();
    let warp = ScatteredWarp::new(from, to, Scattered::Tps { smooth: 0.0 }).unwrap();
    let settings = WarpSettings {
        sampling,
        ..WarpSettings::default()
    };
    warp_image(&image("astronaut.png"), &warp, &settings).unwrap()
}

#[test]
fn edge_modes_and_filters_match_their_golden_images() {
    use warpmorph_core::{EdgeMode, Filter, Sampling};
    for (name, filter, edge, tol) in [
        (
            "warp_tps_shrink_bicubic_clamp",
            Filter::Bicubic,
            EdgeMode::Clamp,
            1,
        ),
        (
            "warp_tps_shrink_bilinear_transparent",
            Filter::Bilinear,
            EdgeMode::Transparent,
            1,
        ),
        (
            "warp_tps_shrink_nearest_reflect",
            Filter::Nearest,
            EdgeMode::Reflect,
            1,
        ),
    ] {
        check_golden(name, &shrunk(Sampling { filter, edge }), tol);
    }
}

#[test]
fn mls_and_pull_warps_match_their_golden_images() {
    use warpmorph_core::deform::Pull;
    use warpmorph_core::geom::Vec2;
    use warpmorph_core::warp::mls::MlsKind;
    use warpmorph_core::warp::{Scattered, ScatteredWarp};
    let mls = ScatteredWarp::new(
        points("astronaut.txt"),
        points("cat.txt"),
        Scattered::Mls {
            kind: MlsKind::Rigid,
            alpha: 1.0,
        },
    )
    .unwrap();
    let out = warp_image(&image("astronaut.png"), &mls, &WarpSettings::default()).unwrap();
    check_golden("warp_mls_rigid_astronaut_to_cat", &out, 1);
    let pull = Pull::new(
        Point::new(250.0, 180.0),
        Vec2::new(10.0, -30.0),
        8.0,
        2.0,
        false,
    )
    .unwrap();
    let out = warp_image(&image("astronaut.png"), &pull, &WarpSettings::default()).unwrap();
    check_golden("deform_pull_astronaut", &out, 0);
}
