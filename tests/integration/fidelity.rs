//! SVG drawn as resvg draws it. Each file is read and rendered by warpmorph and compared with
//! resvg 0.45.1's rendering of it: premultiplied RGBA8, at most 0.5 % of pixels off by more than
//! 8 levels in a channel (the issue's bound; anti-aliasing of the two rasterisers differs by a
//! level or two along edges). The references for the reproducers and the hand-made files are
//! committed (tests/data/resvg/, made with the bundled font only, see [`resvg_args`]);
//! `WARPMORPH_BLESS_RESVG=1` remakes them with the resvg on PATH. A second test draws random
//! documents and compares with resvg live (resvg 0.45.1 must be on PATH when
//! `WARPMORPH_REQUIRE_TOOLS` is set, as in CI).

use crate::common::{root, Rng};
use image::RgbaImage;
use std::path::{Path, PathBuf};
use std::process::Command;
use warpmorph_vector::render::render;
use warpmorph_vector::svg::read_svg;

/// The files compared with committed references: the reproducers of the issue, then harder
/// hand-made ones (tests/data/fidelity/).
const FILES: &[&str] = &[
    "repro/stroke_viewbox",
    "repro/stroke_scale",
    "repro/round_caps",
    "repro/s_dashed",
    "repro/s_opacity_group",
    "repro/s_gradient",
    "repro/s_text",
    "repro/s_use",
    "repro/s_clip",
    "repro/s_mask",
    "repro/s_image",
    "repro/s_viewbox",
    "fidelity/gradients",
    "fidelity/strokes",
    "fidelity/layers",
    "fidelity/text",
];

/// resvg's arguments for a rendering that uses the bundled font and nothing else.
fn resvg_args() -> Vec<String> {
    let font = root().join("src/shape/fonts/DejaVuSans.ttf");
    let mut args = vec![
        "--use-font-file".to_string(),
        font.display().to_string(),
        "--skip-system-fonts".into(),
    ];
    for family in [
        "font",
        "serif",
        "sans-serif",
        "monospace",
        "cursive",
        "fantasy",
    ] {
        args.push(format!("--{family}-family"));
        args.push("DejaVu Sans".into());
    }
    args
}

fn resvg_available() -> bool {
    let ok = Command::new("resvg")
        .arg("--version")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0.45.1");
    if !ok && std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_some() {
        panic!("resvg 0.45.1 is not on PATH (cargo install resvg --version 0.45.1)");
    }
    ok
}

fn resvg(svg: &Path, png: &Path) -> RgbaImage {
    let out = Command::new("resvg")
        .args(resvg_args())
        .arg(svg)
        .arg(png)
        .output()
        .expect("resvg runs");
    assert!(
        out.status.success(),
        "resvg failed on {}: {}",
        svg.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    image::open(png).unwrap().to_rgba8()
}

fn premultiplied(p: &image::Rgba<u8>) -> [u8; 4] {
    let a = p[3] as u32;
    let m = |c: usize| ((p[c] as u32 * a + 127) / 255) as u8;
    [m(0), m(1), m(2), p[3]]
}

/// How many pixels differ by more than 8 levels (premultiplied), and the largest difference.
fn differing(a: &RgbaImage, b: &RgbaImage) -> (usize, u8) {
    assert_eq!(a.dimensions(), b.dimensions(), "canvas sizes");
    let mut n = 0;
    let mut max = 0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let (p, q) = (premultiplied(p), premultiplied(q));
        let d = (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap();
        max = max.max(d);
        if d > 8 {
            n += 1;
        }
    }
    (n, max)
}

fn assert_close(name: &str, ours: &RgbaImage, theirs: &RgbaImage) {
    let (n, max) = differing(ours, theirs);
    let total = (ours.width() * ours.height()) as usize;
    if n * 200 > total {
        let out = root().join("tests/output");
        std::fs::create_dir_all(&out).unwrap();
        let stem = name.replace('/', "_");
        ours.save(out.join(format!("{stem}-ours.png"))).unwrap();
        theirs.save(out.join(format!("{stem}-resvg.png"))).unwrap();
        panic!("{name}: {n} of {total} pixels differ from resvg by more than 8 levels (max {max}); see tests/output/");
    }
}

fn data(name: &str) -> PathBuf {
    root().join("tests/data").join(format!("{name}.svg"))
}

#[test]
fn key_frames_render_as_resvg_renders_them() {
    let bless = std::env::var("WARPMORPH_BLESS_RESVG").is_ok_and(|v| v == "1");
    for name in FILES {
        let stem = name.rsplit('/').next().unwrap();
        let reference = root().join("tests/data/resvg").join(format!("{stem}.png"));
        if bless {
            assert!(resvg_available(), "blessing needs resvg 0.45.1 on PATH");
            resvg(&data(name), &reference);
        }
        let theirs = image::open(&reference)
            .unwrap_or_else(|e| panic!("{}: {e}", reference.display()))
            .to_rgba8();
        let drawing = read_svg(&data(name)).unwrap();
        assert!(
            drawing.unsupported.is_empty(),
            "{name}: {:?}",
            drawing.unsupported
        );
        assert_close(name, &render(&drawing, None), &theirs);
    }
}

#[test]
fn filters_are_named_in_one_warning_and_the_rest_still_draws() {
    let d = read_svg(&data("repro/s_filter")).unwrap();
    assert_eq!(d.unsupported.len(), 1, "{:?}", d.unsupported);
    let note = &d.unsupported[0];
    assert!(
        note.contains("filter \"f\"") && note.contains("\"r\""),
        "{note}"
    );
    // The rectangle is drawn (unblurred).
    let img = render(&d, None);
    assert_eq!(img.get_pixel(30, 25).0, [255, 0, 0, 255]);
}

#[test]
fn text_becomes_outlines_that_can_be_deformed() {
    let d = read_svg(&data("repro/s_text")).unwrap();
    // "Hi": the letters are shapes of their own with outlines (plus the rectangle).
    let outlines: usize = d.shapes.iter().map(|s| s.subpaths.len()).sum();
    assert!(outlines >= 3, "{} outlines", outlines);
}

/// A random document of the features compared: shapes under transforms and viewBoxes, strokes
/// with caps, joins and dashes, gradients, group opacity, clip paths and masks.
fn random_svg(rng: &mut Rng) -> String {
    let mut s = String::new();
    let vb = rng.range(0.3, 3.0);
    s.push_str(&format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"96\" height=\"80\" viewBox=\"0 0 {} {}\">\n<defs>\n",
        96.0 * vb,
        80.0 * vb
    ));
    let colour = |rng: &mut Rng| {
        format!(
            "rgb({},{},{})",
            (rng.unit() * 255.0) as u8,
            (rng.unit() * 255.0) as u8,
            (rng.unit() * 255.0) as u8
        )
    };
    let spreads = ["pad", "reflect", "repeat"];
    for g in 0..3 {
        let spread = spreads[(rng.unit() * 3.0) as usize % 3];
        let stops: String = (0..3)
            .map(|k| {
                format!(
                    "<stop offset=\"{}\" stop-color=\"{}\" stop-opacity=\"{:.2}\"/>",
                    k as f64 * 0.5,
                    colour(rng),
                    rng.range(0.3, 1.0)
                )
            })
            .collect();
        if g % 2 == 0 {
            s.push_str(&format!(
                "<linearGradient id=\"g{g}\" x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" spreadMethod=\"{spread}\">{stops}</linearGradient>\n",
                rng.range(0.0, 0.5), rng.range(0.0, 0.5), rng.range(0.5, 1.0), rng.range(0.5, 1.0)
            ));
        } else {
            let (cx, cy, r) = (
                rng.range(20.0, 60.0) * vb,
                rng.range(20.0, 60.0) * vb,
                rng.range(10.0, 40.0) * vb,
            );
            s.push_str(&format!(
                // The focal point inside the end circle (outside it, resvg 0.45 and SVG 2 differ).
                "<radialGradient id=\"g{g}\" gradientUnits=\"userSpaceOnUse\" cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{r:.1}\" fx=\"{:.1}\" fy=\"{:.1}\" spreadMethod=\"{spread}\" gradientTransform=\"rotate({:.0}) scale(1 {:.2})\">{stops}</radialGradient>\n",
                cx + rng.range(-0.6, 0.6) * r / 1.5, cy + rng.range(-0.6, 0.6) * r / 1.5,
                rng.range(-20.0, 20.0), rng.range(0.6, 1.4)
            ));
        }
    }
    s.push_str(&format!(
        "<clipPath id=\"c\"><circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{:.1}\"/></clipPath>\n",
        rng.range(30.0, 60.0) * vb,
        rng.range(30.0, 50.0) * vb,
        rng.range(15.0, 35.0) * vb
    ));
    s.push_str(&format!(
        "<mask id=\"m\"><rect width=\"{:.1}\" height=\"{:.1}\" fill=\"url(#g0)\"/></mask>\n</defs>\n",
        96.0 * vb,
        80.0 * vb
    ));
    let caps = ["butt", "round", "square"];
    let joins = ["miter", "round", "bevel"];
    for e in 0..6 {
        let fill = match (rng.unit() * 4.0) as u32 {
            0 => "none".to_string(),
            1 => colour(rng),
            2 => "url(#g0)".into(),
            _ => format!("url(#g{})", 1 + (rng.unit() * 2.0) as u32),
        };
        let stroke = if rng.unit() < 0.6 {
            let dash = if rng.unit() < 0.4 {
                format!(
                    " stroke-dasharray=\"{:.1} {:.1}\" stroke-dashoffset=\"{:.1}\"",
                    rng.range(2.0, 9.0),
                    rng.range(1.0, 5.0),
                    rng.range(0.0, 5.0)
                )
            } else {
                String::new()
            };
            format!(
                " stroke=\"{}\" stroke-width=\"{:.1}\" stroke-linecap=\"{}\" stroke-linejoin=\"{}\"{dash}",
                if rng.unit() < 0.7 { colour(rng) } else { "url(#g1)".into() },
                rng.range(1.0, 7.0),
                caps[(rng.unit() * 3.0) as usize % 3],
                joins[(rng.unit() * 3.0) as usize % 3]
            )
        } else {
            String::new()
        };
        let shape = match e % 3 {
            0 => format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" rx=\"{:.1}\"",
                rng.range(0.0, 50.0),
                rng.range(0.0, 40.0),
                rng.range(10.0, 45.0),
                rng.range(10.0, 40.0),
                rng.range(0.0, 6.0)
            ),
            1 => format!(
                "<ellipse cx=\"{:.1}\" cy=\"{:.1}\" rx=\"{:.1}\" ry=\"{:.1}\"",
                rng.range(20.0, 70.0),
                rng.range(20.0, 60.0),
                rng.range(5.0, 30.0),
                rng.range(5.0, 25.0)
            ),
            _ => {
                let pts: Vec<String> = (0..5)
                    .map(|_| format!("{:.1},{:.1}", rng.range(0.0, 90.0), rng.range(0.0, 75.0)))
                    .collect();
                format!("<polyline points=\"{}\"", pts.join(" "))
            }
        };
        let el = format!("{shape} fill=\"{fill}\"{stroke}/>");
        let t = format!(
            "translate({:.1} {:.1}) rotate({:.0}) scale({:.2} {:.2})",
            rng.range(-5.0, 15.0) * vb,
            rng.range(-5.0, 15.0) * vb,
            rng.range(-30.0, 30.0),
            rng.range(0.7, 1.3) * vb,
            rng.range(0.7, 1.3) * vb
        );
        let wrap = match (rng.unit() * 4.0) as u32 {
            0 => format!(
                "<g transform=\"{t}\" opacity=\"{:.2}\">{el}</g>",
                rng.range(0.3, 0.9)
            ),
            1 => format!("<g clip-path=\"url(#c)\"><g transform=\"{t}\">{el}</g></g>"),
            2 => format!("<g mask=\"url(#m)\"><g transform=\"{t}\">{el}</g></g>"),
            _ => format!("<g transform=\"{t}\">{el}</g>"),
        };
        s.push_str(&wrap);
        s.push('\n');
    }
    s.push_str("</svg>\n");
    s
}

#[test]
fn random_documents_render_as_resvg_renders_them() {
    if !resvg_available() {
        eprintln!("resvg 0.45.1 is not on PATH: the live comparison is skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng::new(0x5eed_f1de);
    for k in 0..40 {
        let text = random_svg(&mut rng);
        let svg = dir.path().join(format!("r{k}.svg"));
        std::fs::write(&svg, &text).unwrap();
        let theirs = resvg(&svg, &dir.path().join(format!("r{k}.png")));
        let drawing = read_svg(&svg).unwrap();
        let ours = render(&drawing, None);
        let (n, max) = differing(&ours, &theirs);
        if n * 200 > (ours.width() * ours.height()) as usize {
            let out = root().join("tests/output");
            std::fs::create_dir_all(&out).unwrap();
            std::fs::write(out.join(format!("random{k}.svg")), &text).unwrap();
            ours.save(out.join(format!("random{k}-ours.png"))).unwrap();
            theirs
                .save(out.join(format!("random{k}-resvg.png")))
                .unwrap();
            panic!("random document {k}: {n} pixels differ from resvg by more than 8 (max {max}); see tests/output/random{k}.svg");
        }
    }
}

/// The focal radius `fr` (SVG 2, which resvg 0.45 ignores) follows the two-point conical
/// gradient's definition: the colour at p is that of the largest t with |p - c(t)| = r(t), where
/// the circles c(t), r(t) run from the focal circle to the end circle.
#[test]
fn focal_radii_follow_the_two_point_conical_definition() {
    let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="80" height="80">
      <radialGradient id="g" gradientUnits="userSpaceOnUse" cx="40" cy="40" r="36" fx="30" fy="34" fr="8">
        <stop offset="0" stop-color="#000000"/><stop offset="1" stop-color="#ffffff"/>
      </radialGradient>
      <rect width="80" height="80" fill="url(#g)"/></svg>"##;
    let d = warpmorph_vector::svg::parse_svg(svg.as_bytes(), "focal.svg", 1 << 20).unwrap();
    let img = render(&d, None);
    let (f, fr, c, r) = ((30.0f64, 34.0f64), 8.0f64, (40.0f64, 40.0f64), 36.0f64);
    let mut worst = 0.0f64;
    for y in (2..78).step_by(5) {
        for x in (2..78).step_by(5) {
            let p = (x as f64 + 0.5, y as f64 + 0.5);
            // |p - f - t (c - f)|² = (fr + t (r - fr))², a quadratic in t.
            let (dx, dy) = (c.0 - f.0, c.1 - f.1);
            let (px, py) = (p.0 - f.0, p.1 - f.1);
            let dr = r - fr;
            let a = dx * dx + dy * dy - dr * dr;
            let b = -2.0 * (px * dx + py * dy + fr * dr);
            let cc = px * px + py * py - fr * fr;
            let disc = (b * b - 4.0 * a * cc).max(0.0);
            let t = [
                (-b + disc.sqrt()) / (2.0 * a),
                (-b - disc.sqrt()) / (2.0 * a),
            ]
            .into_iter()
            .filter(|t| fr + t * dr >= 0.0)
            .fold(f64::NEG_INFINITY, f64::max);
            let expected = t.clamp(0.0, 1.0) * 255.0;
            let got = img.get_pixel(x, y)[0] as f64;
            worst = worst.max((got - expected).abs());
        }
    }
    assert!(worst <= 3.0, "worst difference {worst} levels");
}

/// Written SVG keeps what was read: every compared file, written by warpmorph and read back,
/// renders as the original does (gradients, strokes in their own units, layers with opacity,
/// clip paths and masks, images, text outlines).
#[test]
fn written_svg_renders_as_what_was_read() {
    for name in FILES {
        let d = read_svg(&data(name)).unwrap();
        let text = warpmorph_vector::svg::write_svg(&d);
        let back = warpmorph_vector::svg::parse_svg(text.as_bytes(), name, 1 << 24)
            .unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_close(
            &format!("{name} written"),
            &render(&back, None),
            &render(&d, None),
        );
    }
}
