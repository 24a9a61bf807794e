//! Golden images, compared through the project's own pixel diff.
//!
//! Tolerance: a channel may differ by at most 1 (float rounding across compilers and CPUs) and no
//! pixel may differ by more. `WARPMORPH_BLESS=1 cargo test` rewrites the references; nothing else
//! does. On a failure, expected / actual / heat map land in `tests/output/` (git-ignored).

use crate::common::{root, sample};
use image::RgbaImage;
use warpmorph::diff::{compare, heatmap};
use warpmorph::io::image::{load, save_png};
use warpmorph::job::{build_mesh, morph_inputs, MeshKind, PointOptions};
use warpmorph::morph::{Morph, MorphSettings};
use warpmorph::overlay::draw_overlay;

const TOLERANCE: u8 = 1;

pub(crate) fn check_golden(name: &str, actual: &RgbaImage) {
    let path = root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("WARPMORPH_BLESS").is_some() {
        save_png(&path, actual, false).unwrap();
        return;
    }
    let expected = load(&path)
        .unwrap_or_else(|e| panic!("{e}: run WARPMORPH_BLESS=1 cargo test to create it"))
        .image;
    let report = compare(&expected, actual, TOLERANCE).expect("golden image of another size");
    if !report.passes(0) {
        let out = root().join("tests/output");
        std::fs::create_dir_all(&out).unwrap();
        save_png(&out.join(format!("{name}-expected.png")), &expected, true).unwrap();
        save_png(&out.join(format!("{name}-actual.png")), actual, true).unwrap();
        let heat = heatmap(&expected, actual, TOLERANCE).unwrap();
        save_png(&out.join(format!("{name}-diff.png")), &heat, false).unwrap();
        panic!(
            "{name}: {} of {} pixels differ by more than {TOLERANCE} (max {}, psnr {:.2} dB); see tests/output/",
            report.differing, report.pixels, report.max, report.psnr
        );
    }
}

fn sample_inputs() -> warpmorph::job::MorphInputs {
    morph_inputs(
        &sample("astronaut.png"),
        &sample("cat.png"),
        &sample("astronaut.txt"),
        &sample("cat.txt"),
        PointOptions {
            border: true,
            resize: false,
        },
    )
    .unwrap()
}

#[test]
fn sample_morph_midpoint_matches_its_golden_frame() {
    let inputs = sample_inputs();
    assert!(inputs.warnings.is_empty(), "{:?}", inputs.warnings);
    let m = Morph::new(
        &inputs.a.image,
        &inputs.b.image,
        false,
        inputs.mesh.clone(),
        MorphSettings::default(),
    )
    .unwrap();
    check_golden("morph_astronaut_cat_t050", &m.frame_at(0.5));
}

#[test]
fn sample_overlay_matches_its_golden_image() {
    let inputs = sample_inputs();
    let mesh = build_mesh(&inputs.points, MeshKind::Morph).unwrap();
    let labelled = inputs.points.a.len() - 8;
    let img = draw_overlay(
        &inputs.b.image,
        &mesh.points_b,
        &mesh.triangles,
        labelled,
        &[],
    );
    check_golden("overlay_cat", &img);
}

#[test]
fn sample_grid_warp_and_tps_morph_match_their_golden_images() {
    use warpmorph::morph::MorphMap;
    use warpmorph::warp::scattered::Scattered;
    let g = warpmorph::job::grid_inputs(
        &sample("astronaut.png"),
        None,
        &sample("astronaut-grid.txt"),
        &sample("cat-grid.txt"),
        false,
    )
    .unwrap();
    assert!(g.warnings.is_empty() && g.covers);
    let warped =
        warpmorph::warp::PiecewiseAffine::new(g.mesh).apply(&g.a.image, false, Default::default());
    check_golden("mesh_warp_astronaut_to_cat_grid", &warped);

    let inputs = sample_inputs();
    let map = MorphMap::Scattered {
        a: inputs.points.a.clone(),
        b: inputs.points.b.clone(),
        method: Scattered::Tps { smooth: 0.0 },
        grid_step: 4,
    };
    let m = Morph::with_map(
        &inputs.a.image,
        &inputs.b.image,
        false,
        map,
        MorphSettings::default(),
    )
    .unwrap();
    check_golden("tps_morph_astronaut_cat_t050", &m.frame_at(0.5));
}
