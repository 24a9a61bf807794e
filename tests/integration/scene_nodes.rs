//! The library's operations as scene nodes: key shapes (tween), morphs, and the deformers with
//! keys of their own, each checked against the operation run on its own (the `tween`, `morph`
//! and `deform` library calls), plus their errors and their place in the graph.

use crate::common::root;
use std::path::Path;
use warpmorph_anim::{compile_str, Compiled, Renderer, SceneGraph};
use warpmorph_core::deform::{Chain, Pull};
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::map::Timed;
use warpmorph_core::Ease;
use warpmorph_io::inputs::{Correspond, MorphFiles};
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::tween::{MatchOptions, Tween};
use warpmorph_vector::{svg, Drawing, Shape};

fn samples() -> std::path::PathBuf {
    root().join("samples")
}

fn compile(text: &str) -> Compiled {
    compile_str("s.wm", text, &samples().join("scenes")).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> String {
    match compile_str("s.wm", text, &samples().join("scenes")) {
        Ok(_) => panic!("compiled, but should not:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn renderer(c: &Compiled) -> (SceneGraph, &Compiled) {
    (SceneGraph::build(&c.scene, &c.lines), c)
}

fn frame(c: &Compiled, k: usize) -> image::RgbaImage {
    let (g, c) = renderer(c);
    Renderer::new(&c.scene, &g, 1.0, true).frame(k).unwrap()
}

fn shapes_at(c: &Compiled, k: usize) -> Vec<Shape> {
    let (g, c) = renderer(c);
    Renderer::new(&c.scene, &g, 1.0, true)
        .drawing(k)
        .unwrap()
        .shapes
}

fn load(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap().to_rgba8()
}

/// How many channel values differ by more than `tol`, and the largest difference.
fn diff(a: &image::RgbaImage, b: &image::RgbaImage, tol: u8) -> (usize, u8) {
    assert_eq!(a.dimensions(), b.dimensions());
    let mut n = 0;
    let mut worst = 0;
    for (p, q) in a.as_raw().iter().zip(b.as_raw()) {
        let d = p.abs_diff(*q);
        worst = worst.max(d);
        if d > tol {
            n += 1;
        }
    }
    (n, worst)
}

fn flat(path: &Path, w: f32, h: f32) -> Drawing {
    let d = svg::read_svg(path).unwrap();
    let mut shapes = d.shapes;
    for s in &mut shapes {
        s.layer = None;
    }
    Drawing::new(w, h, shapes)
}

/// A shape keyed with two SVG files is the tween of the two (the ease on the first key governs
/// the segment): the first key before it, the second after it, the tween's in-between between.
#[test]
fn key_shapes_are_the_tweens_in_betweens() {
    let c = compile(
        "canvas 400 400\nframes 31\nshape s \"../keys/circle.svg\"\n\
         key s \"../keys/circle.svg\" at frame 5 ease ease-in\nkey s \"../keys/star.svg\" at frame 25\n",
    );
    let keys = samples().join("keys");
    let (a, b) = (
        flat(&keys.join("circle.svg"), 400.0, 400.0),
        flat(&keys.join("star.svg"), 400.0, 400.0),
    );
    let tween = Tween::new(
        vec![a.clone(), b.clone()],
        vec![0.0, 1.0],
        vec!["ease-in".parse::<Ease>().unwrap()],
        MatchOptions::default(),
    )
    .unwrap();
    let outlines = |s: &[Shape]| s.iter().map(|s| s.subpaths.clone()).collect::<Vec<_>>();
    for (k, t) in [
        (0, 0.0),
        (5, 0.0),
        (10, 0.25),
        (15, 0.5),
        (25, 1.0),
        (30, 1.0),
    ] {
        let want = tween.at(t).shapes;
        assert_eq!(outlines(&shapes_at(&c, k)), outlines(&want), "frame {k}");
    }
    assert_eq!(outlines(&shapes_at(&c, 0)), outlines(&a.shapes));
    assert_eq!(outlines(&shapes_at(&c, 30)), outlines(&b.shapes));
    // The graph: a timed tween node fed by both key files.
    let (g, _) = renderer(&c);
    let dot = g.dot();
    let tw = dot.lines().find(|l| l.contains("tween: s")).unwrap();
    assert!(tw.contains("time=\"timed\""), "{tw}");
    assert!(dot.contains("star.svg (key at frame 25)"));
}

/// A morph node: before its first frame the image, from its last the target byte for byte, and
/// between them the morph's own frame (an unscaled image on whole pixels is copied exactly).
#[test]
fn morph_frames_are_the_morphs_frames_and_its_ends_the_inputs() {
    let c = compile(
        "canvas 512 512\nframes 17\nimage p \"../astronaut.png\"\n\
         morph p to \"../cat.png\" points \"../astronaut.txt\" \"../cat.txt\" from frame 4 to frame 12 warp-ease smooth dissolve-ease ease-in\n",
    );
    let (a, b) = (
        load(&samples().join("astronaut.png")),
        load(&samples().join("cat.png")),
    );
    let job = MorphFiles {
        a: samples().join("astronaut.png"),
        b: samples().join("cat.png"),
        correspond: Correspond::Points {
            a: samples().join("astronaut.txt"),
            b: samples().join("cat.txt"),
        },
        method: None,
        options: Default::default(),
        border: true,
        resize: Default::default(),
        settings: warpmorph_core::morph::MorphSettings {
            warp_ease: Ease::Smooth,
            dissolve_ease: "ease-in".parse::<Ease>().unwrap(),
            ..Default::default()
        },
        max_pixels: warpmorph_io::image::DEFAULT_MAX_PIXELS,
    };
    let (morph, _) = job.load(&warpmorph_core::report::Silent).unwrap();
    for k in [0, 4] {
        assert!(frame(&c, k) == a, "frame {k} is the astronaut");
    }
    for k in [12, 16] {
        assert!(frame(&c, k) == b, "frame {k} is the cat");
    }
    for (k, t) in [(6, 0.25), (8, 0.5), (11, 0.875)] {
        assert!(
            frame(&c, k) == morph.at(t).unwrap(),
            "frame {k} is the morph at {t}"
        );
    }
    let (g, _) = renderer(&c);
    let m = g
        .dot()
        .lines()
        .find(|l| l.contains("morph: p to ../cat.png (frames 4..12)"))
        .map(String::from)
        .unwrap();
    assert!(m.contains("time=\"timed\"") && m.contains("s.wm:4"), "{m}");
}

/// A morph node by feature lines draws the line morph's frames.
#[test]
fn morph_by_lines_is_the_line_morph() {
    let c = compile(
        "canvas 512 512\nframes 5\nimage p \"../astronaut.png\"\n\
         morph p to \"../cat.png\" lines \"../astronaut.lines\" \"../cat.lines\" from frame 0 to frame 4\n",
    );
    let job = MorphFiles {
        a: samples().join("astronaut.png"),
        b: samples().join("cat.png"),
        correspond: Correspond::Lines {
            a: samples().join("astronaut.lines"),
            b: samples().join("cat.lines"),
        },
        method: None,
        options: Default::default(),
        border: true,
        resize: Default::default(),
        settings: Default::default(),
        max_pixels: warpmorph_io::image::DEFAULT_MAX_PIXELS,
    };
    let (morph, _) = job.load(&warpmorph_core::report::Silent).unwrap();
    assert!(
        frame(&c, 2) == morph.at(0.5).unwrap(),
        "frame 2 is the line morph at 0.5"
    );
    assert!(frame(&c, 4) == load(&samples().join("cat.png")));
}

/// What the `warpmorph` command writes for `args` followed by `-o OUT.png`.
fn command_image(args: &[&str]) -> image::RgbaImage {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_warpmorph"))
        .current_dir(samples())
        .args(args)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    load(&out)
}

/// A lattice and an FFD bound to an image draw what `deform` draws with the same files (the
/// same plan through the same raster engine); at rest the image is copied exactly, and a
/// change blends the lattices as numbers blend.
#[test]
fn lattice_and_ffd_of_an_image_draw_what_deform_draws() {
    let c = compile(
        "canvas 512 512\nframes 11\nimage p \"../astronaut.png\"\n\
         lattice l on p rest \"../astronaut-lattice.txt\"\n\
         change lattice l to \"../astronaut-lattice-moved.txt\" from frame 2 to frame 10 ease smooth\n",
    );
    let a = load(&samples().join("astronaut.png"));
    assert!(frame(&c, 0) == a && frame(&c, 2) == a, "at rest, the image");
    let want = command_image(&[
        "deform",
        "astronaut.png",
        "--lattice",
        "astronaut-lattice.txt",
        "astronaut-lattice-moved.txt",
    ]);
    let (n, worst) = diff(&frame(&c, 10), &want, 2);
    assert!(n == 0, "{n} values off by more than 2 (worst {worst})");
    // Half way (smooth(0.5) = 0.5): the mean of the rest and moved lattices.
    let d = &c.scene.deformers[0];
    let (rest, moved) = (&d.basis[0], &d.basis[1]);
    for (i, p) in d.points_at(6.0).iter().enumerate() {
        let m = rest[i].lerp(moved[i], 0.5);
        assert!((p.x - m.x).abs() < 1e-12 && (p.y - m.y).abs() < 1e-12);
    }
    let c = compile(
        "canvas 512 512\nframes 3\nimage p \"../astronaut.png\"\n\
         ffd f on p frame 150,10,160,0,0,180 grid \"../astronaut-ffd.txt\"\n",
    );
    let want = command_image(&[
        "deform",
        "astronaut.png",
        "--ffd",
        "astronaut-ffd.txt",
        "--frame",
        "150,10,160,0,0,180",
    ]);
    let (n, worst) = diff(&frame(&c, 1), &want, 2);
    assert!(n == 0, "{n} values off by more than 2 (worst {worst})");
}

/// A bend bound to the snake draws what `deform --polyline` draws; keys resolve in frame order.
#[test]
fn a_bent_snake_is_what_deform_bends() {
    let c = compile(
        "canvas 480 240\nframes 20\nshape snake \"../snake.svg\"\nbend b on snake rest \"../snake-spine.txt\"\n\
         set bend b \"../snake-spine-bent.txt\" at frame 19\nset bend b \"../snake-spine.txt\" at frame 4\n",
    );
    let want = command_image(&[
        "deform",
        "snake.svg",
        "--polyline",
        "snake-spine.txt",
        "snake-spine-bent.txt",
        "--tolerance",
        "0.05",
    ]);
    let (n, worst) = diff(&frame(&c, 19), &want, 2);
    assert!(n == 0, "{n} values off by more than 2 (worst {worst})");
    let straight = warpmorph_vector::render::render(
        &svg::read_svg(&samples().join("snake.svg")).unwrap(),
        None,
    );
    let (n, _) = diff(&frame(&c, 0), &straight, 0);
    assert_eq!(
        n, 0,
        "before its first key the snake holds the straight spine"
    );
}

/// A pull rests before its first frame, pulls fully from its last, and between them pulls by
/// the eased fraction of its displacement.
#[test]
fn a_pull_grows_from_rest_to_its_displacement() {
    let c = compile(
        "canvas 100 100\nframes 11\nshape s polygon 20,20 80,20 80,80 20,80 fill #2040d0\n\
         pull p on s at 50 20 by 0 -16 range 3 power 2 from frame 2 to frame 8\n",
    );
    let rest = shapes_at(&c, 0);
    assert_eq!(shapes_at(&c, 2), rest);
    let d = Drawing::new(100.0, 100.0, rest.clone());
    for (k, by) in [(5, -8.0), (8, -16.0), (10, -16.0)] {
        let pull = Pull::new(Point::new(50.0, 20.0), Vec2::new(0.0, by), 3.0, 2.0, false).unwrap();
        let want = deform_drawing(&d, &Chain::new().with(pull), 0.05).unwrap();
        let got = shapes_at(&c, k);
        assert_eq!(got.len(), want.shapes.len());
        for (g, w) in got.iter().zip(&want.shapes) {
            assert_eq!(g.subpaths, w.subpaths, "frame {k}");
        }
    }
    // The pulled corner rose by the whole displacement.
    let top = shapes_at(&c, 8)[0]
        .subpaths
        .iter()
        .flat_map(|sp| sp.points())
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    assert!((top - 4.0).abs() < 1e-9, "{top}");
}

/// Errors of the new commands: where, what, and for conflicts the other line.
#[test]
fn node_errors_name_the_line_and_what_is_wrong() {
    let img = "canvas 512 512\nframes 20\nimage p \"../astronaut.png\"\n";
    let cases: Vec<(String, &str, &str)> = vec![
        (format!("{img}lattice face on p rest \"../astronaut-lattice.txt\"\nset lattice fase \"../astronaut-lattice-moved.txt\" at frame 3\n"), "s.wm:5:13", "did you mean 'face'?"),
        (format!("{img}lattice l on p rest \"../astronaut-lattice.txt\"\nset bend l \"../snake-spine.txt\" at frame 3\n"), "s.wm:5:10", "'l' is a lattice, not a bend"),
        (format!("{img}lattice l on p rest \"../astronaut-lattice.txt\"\nset lattice l \"../astronaut-lattice-moved.txt\" at frame 3\nset lattice l \"../astronaut-lattice.txt\" at frame 3\n"), "s.wm:6:1", "s.wm:5:1"),
        (format!("{img}lattice l on p rest \"../astronaut-grid.txt\"\nset lattice l \"../astronaut-lattice-moved.txt\" at frame 3\n"), "s.wm:5:15", "is a 5x5 grid and the lattice 'l' rests on 9x9"),
        (format!("{img}key p \"../keys/star.svg\" at frame 3\n"), "s.wm:4:5", "key shapes belong to shape objects, and 'p' is an image"),
        ("shape s circle 5 5 r 3\nmorph s to \"../cat.png\" points \"../astronaut.txt\" \"../cat.txt\" from frame 0 to frame 9\n".to_string(), "s.wm:2:7", "morphs belong to image objects"),
        (format!("{img}morph p to \"../cat.png\" points \"../astronaut.txt\" \"../cat.txt\" from frame 0 to frame 9\nmorph p to \"../astronaut.png\" points \"../cat.txt\" \"../astronaut.txt\" from frame 5 to frame 15\n"), "s.wm:5:1", "overlaps"),
        (format!("{img}morph p to \"../cat.png\" points \"../astronaut.txt\" \"../missing.txt\" from frame 0 to frame 9\n"), "s.wm:4:1", "missing.txt"),
        (format!("{img}morph p to \"../cat.png\" points \"../astronaut.txt\" \"../cat.txt\" from frame 0 to frame 9 method tsp\n"), "s.wm:4:", "did you mean 'tps'?"),
        ("frames 20\nshape s circle 5 5 r 3\nkey s \"../keys/star.svg\" at frame 3\nkey s \"../keys/circle.svg\" at frame 3\n".to_string(), "s.wm:4:1", "s.wm:3:1"),
        ("shape s circle 5 5 r 3\nkey s \"../keys/star.svg\" at frame 3 ease spline\n".to_string(), "s.wm:2:", "spline"),
        ("shape s circle 900 900 r 3\nlattice l on s rest \"../astronaut-lattice.txt\"\nset lattice l \"../astronaut-lattice-moved.txt\" at frame 0\n".to_string(), "s.wm:3:15", "cannot move 's'"),
        ("group g {\n}\nbend b on g rest \"../snake-spine.txt\"\n".to_string(), "s.wm:3:11", "deformers act on shapes and images, and 'g' is a group"),
        ("shape s circle 5 5 r 3\npull p on s at 5 5 by 1 1 range 0 power 2 from frame 0 to frame 9\n".to_string(), "s.wm:2:", "range is positive"),
        (format!("{img}ffd f on p frame 0,0,10,0,20,0 grid \"../astronaut-ffd.txt\"\n"), "s.wm:4:"  , "frame"),
    ];
    for (script, place, words) in cases {
        let e = error(&script);
        assert!(e.contains(place), "{script:?}: no {place} in\n{e}");
        assert!(e.contains(words), "{script:?}: no {words:?} in\n{e}");
        assert!(e.contains('^'), "{script:?}: no caret in\n{e}");
    }
}

/// The photo panel: titles, thumbnails and the border are static nodes evaluated once per
/// render; the morph is timed and evaluated on every frame; cached and uncached frames agree.
#[test]
fn the_panels_static_nodes_are_evaluated_once() {
    let c = warpmorph_anim::compile_file(&samples().join("scenes/panel.wm")).unwrap();
    let g = SceneGraph::build(&c.scene, &c.lines);
    let id = |n: &str| c.scene.find(n).unwrap();
    let frames = [0, 9, 10, 30, 45, 80, 89];
    let r = Renderer::new(&c.scene, &g, 0.5, true);
    let cached: Vec<_> = frames.iter().map(|&k| r.frame(k).unwrap()).collect();
    for n in ["titles", "thumb_a", "thumb_b", "border"] {
        assert_eq!(r.evaluations(id(n)), 1, "{n}");
    }
    assert_eq!(r.evaluations(id("photo")), frames.len());
    let r = Renderer::new(&c.scene, &g, 0.5, false);
    let uncached: Vec<_> = frames.iter().map(|&k| r.frame(k).unwrap()).collect();
    assert!(cached == uncached);
}

/// Graphviz reads every sample scene's graph (`warpmorph graph s.wm | dot -Tsvg`, as README
/// shows); required in CI (`WARPMORPH_REQUIRE_TOOLS`), skipped with a message elsewhere.
#[test]
fn graphviz_draws_every_sample_graph() {
    let have = std::process::Command::new("dot")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_none(),
            "Graphviz's dot is not on PATH (apt-get install graphviz)"
        );
        eprintln!("skipped: Graphviz's dot is not on PATH");
        return;
    }
    for name in ["demo", "ball", "face", "logo", "panel", "snake", "flag"] {
        let script = samples().join(format!("scenes/{name}.wm"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_warpmorph"))
            .args(["graph", script.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}");
        let mut dot = std::process::Command::new("dot")
            .arg("-Tsvg")
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        use std::io::Write;
        dot.stdin.take().unwrap().write_all(&o.stdout).unwrap();
        let out = dot.wait_with_output().unwrap();
        assert!(
            out.status.success() && out.stderr.is_empty(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let svg = String::from_utf8_lossy(&out.stdout);
        assert!(svg.contains("<svg") && svg.contains("compositor"), "{name}");
    }
}

/// A rubber sheet bound to an image draws what `warpmorph rubber` draws with the same handles;
/// with its handles at rest the image is copied exactly.
#[test]
fn a_rubber_sheet_in_a_scene_draws_what_rubber_draws() {
    let c = compile(
        "canvas 512 512\nframes 11\nimage p \"../astronaut.png\"\n\
         rubber arm on p handles \"../astronaut-arm-rest.txt\" mesh-size 10\n\
         change rubber arm to \"../astronaut-arm-raised.txt\" from frame 2 to frame 10 ease smooth\n",
    );
    let a = load(&samples().join("astronaut.png"));
    assert!(frame(&c, 0) == a && frame(&c, 2) == a, "at rest, the image");
    let want = command_image(&[
        "rubber",
        "astronaut.png",
        "--handles",
        "astronaut-arm-rest.txt",
        "astronaut-arm-raised.txt",
        "--mesh-size",
        "10",
    ]);
    let (n, worst) = diff(&frame(&c, 10), &want, 2);
    assert!(n == 0, "{n} values off by more than 2 (worst {worst})");
    let (g, _) = renderer(&c);
    assert!(g.dot().contains("deformer: rubber arm"));
    let e = error(
        "canvas 512 512\nimage p \"../astronaut.png\"\nrubber r on p handles \"../astronaut-arm-rest.txt\"\nset rubber r \"../snake-spine.txt\" at frame 3\n",
    );
    assert!(
        e.contains("s.wm:4:14") && e.contains("holds 13 handles and the rubber sheet 'r' 11"),
        "{e}"
    );
}

/// A simulation in a scene carries state from frame to frame: a slice started from the
/// checkpoints a full render left (`--cache`) and a slice simulated from frame 0 are both the
/// same bytes as the full render's frames.
#[test]
fn simulated_slices_from_checkpoints_equal_the_full_render() {
    let dir = tempfile::tempdir().unwrap();
    let script = samples().join("scenes/flag.wm");
    let bin = env!("CARGO_BIN_EXE_warpmorph");
    let cache = dir.path().join("cache");
    let render = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "animate",
            script.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--scale",
            "0.5",
        ];
        args.extend(extra);
        let o = std::process::Command::new(bin)
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let full = dir.path().join("full");
    render(
        &full,
        &["--cache", cache.to_str().unwrap(), "--slice", "0..75"],
    );
    let ckpts: Vec<_> = std::fs::read_dir(&cache).unwrap().collect();
    assert_eq!(
        ckpts.len(),
        2,
        "checkpoints after 24 and 48 simulated frames (scene frames 34, 58)"
    );
    for (name, extra) in [
        (
            "from_checkpoint",
            vec!["--cache", cache.to_str().unwrap(), "--slice", "68..75"],
        ),
        ("from_rest", vec!["--slice", "68..75"]),
    ] {
        let part = dir.path().join(name);
        render(&part, &extra);
        for k in 68..=75 {
            let f = format!("frame_{k:04}.png");
            let (a, b) = (
                std::fs::read(full.join(&f)).unwrap(),
                std::fs::read(part.join(&f)).unwrap(),
            );
            assert!(a == b, "{name}: {f} differs from the full render");
        }
    }
    let c = warpmorph_anim::compile_file(&script).unwrap();
    let (g, _) = renderer(&c);
    let sim = g
        .dot()
        .lines()
        .find(|l| l.contains("deformer: simulate drop"))
        .map(String::from)
        .unwrap();
    assert!(sim.contains("time=\"timed\""), "{sim}");
}
