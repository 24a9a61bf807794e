//! Animation scenes: the language's semantics against hand-computed values, the graph's cache,
//! slices against full renders, images drawn exactly, errors with their line and column, and a
//! fuzz of the parser.

use crate::common::{root, Rng};
use crate::golden::check_golden;
use std::path::Path;
use std::process::Command;
use warpmorph_anim::eval::FrameEval;
use warpmorph_anim::scene::Prop;
use warpmorph_anim::{compile_str, compile_str_limited, Compiled, Renderer, SceneGraph};
use warpmorph_core::geom::Point;
use warpmorph_core::Ease;

fn compile(text: &str) -> Compiled {
    compile_str("s.wm", text, &root().join("samples/scenes")).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> String {
    match compile_str("s.wm", text, &root().join("samples/scenes")) {
        Ok(_) => panic!("compiled, but should not:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn value(c: &Compiled, name: &str, prop: Prop, frame: usize) -> [f64; 4] {
    let id = c
        .scene
        .find(name)
        .unwrap_or_else(|| panic!("no object {name}"));
    FrameEval::new(&c.scene, frame).value(id, prop)
}

fn world_pivot(c: &Compiled, name: &str, frame: usize) -> Point {
    let id = c.scene.find(name).unwrap();
    FrameEval::new(&c.scene, frame)
        .world(id)
        .apply(c.scene.objects[id].pivot)
}

const EASES: [&str; 30] = [
    "linear",
    "smooth",
    "ease-in",
    "ease-out",
    "ease-in-out",
    "cubic-bezier(0.3,-0.5,0.6,1.4)",
    "sine-in",
    "sine-out",
    "sine-in-out",
    "quad-in",
    "quad-out",
    "quad-in-out",
    "cubic-in",
    "cubic-out",
    "cubic-in-out",
    "quart-in",
    "quart-out",
    "quart-in-out",
    "expo-in",
    "expo-out",
    "expo-in-out",
    "back-in",
    "back-out",
    "back-in-out",
    "bounce-in",
    "bounce-out",
    "bounce-in-out",
    "elastic-out",
    "hold",
    "steps(4)",
];

/// Every property keyed by every ease: value = start + (end - start)·b((f - A)/(B - A)), the
/// start being the defined value (position = the centroid (5, 5) of the square).
#[test]
fn tracks_follow_every_ease_between_their_keys() {
    for ease in EASES {
        let c = compile(&format!(
            "canvas 100 100\nframes 41\nshape s rect 0 0 10 10 fill #ff0000\n\
             change position s to 85 45 from frame 0 to frame 40 ease {ease}\n\
             change rotation s by 90 from frame 0 to frame 40 ease {ease}\n\
             change scale s to 3 from frame 0 to frame 40 ease {ease}\n\
             set opacity s 1 at frame 0 ease {ease}\nset opacity s 0.2 at frame 40\n"
        ));
        let e: Ease = ease.parse().unwrap();
        for f in [0, 7, 10, 20, 33, 40] {
            let b = e.apply(f as f64 / 40.0);
            let pos = value(&c, "s", Prop::Position, f);
            assert!(
                (pos[0] - (5.0 + 80.0 * b)).abs() < 1e-12,
                "{ease} frame {f}: x {}",
                pos[0]
            );
            assert!(
                (pos[1] - (5.0 + 40.0 * b)).abs() < 1e-12,
                "{ease} frame {f}: y {}",
                pos[1]
            );
            let rot = value(&c, "s", Prop::Rotation, f)[0];
            assert!(
                (rot - 90.0 * b).abs() < 1e-12,
                "{ease} frame {f}: rotation {rot}"
            );
            let sc = value(&c, "s", Prop::Scale, f);
            assert!(
                (sc[0] - (1.0 + 2.0 * b)).abs() < 1e-12 && sc[0] == sc[1],
                "{ease}: scale"
            );
            let op = value(&c, "s", Prop::Opacity, f)[0];
            assert!(
                (op - (1.0 - 0.8 * b)).abs() < 1e-12,
                "{ease} frame {f}: opacity {op}"
            );
        }
    }
    // Hand values: linear at frame 10 of 0..40 is a quarter of the way.
    let c = compile(
        "frames 41\nshape s rect 0 0 10 10\nchange position s to 85 45 from frame 0 to frame 40\n",
    );
    assert_eq!(value(&c, "s", Prop::Position, 10)[..2], [25.0, 15.0]);
    // Before its first key a track holds the first value, after its last the last.
    let c = compile("frames 41\nshape s rect 0 0 10 10\nset rotation s 30 at frame 10\nset rotation s 50 at frame 20\n");
    assert_eq!(value(&c, "s", Prop::Rotation, 3)[0], 30.0);
    assert_eq!(value(&c, "s", Prop::Rotation, 15)[0], 40.0);
    assert_eq!(value(&c, "s", Prop::Rotation, 40)[0], 50.0);
}

/// A group inside a group, both turning: the hand's world position is the composition of the
/// two rotations about their pivots, computed here by hand.
#[test]
fn the_two_link_arm_puts_the_hand_where_the_rotations_say() {
    let c = compile(
        "canvas 300 300\nframes 40\n\
         group arm pivot 100 100 {\n  shape upper rect 100 95 50 10\n  group fore pivot 150 100 {\n    shape hand circle 180 100 r 5\n  }\n}\n\
         change rotation arm to 90 from frame 0 to frame 20\n\
         change rotation fore by 90 from frame 10 to frame 30\n",
    );
    let rot = |p: Point, c: Point, deg: f64| {
        let (s, k) = deg.to_radians().sin_cos();
        Point::new(
            c.x + k * (p.x - c.x) - s * (p.y - c.y),
            c.y + s * (p.x - c.x) + k * (p.y - c.y),
        )
    };
    let (hand, elbow, shoulder) = (
        Point::new(180.0, 100.0),
        Point::new(150.0, 100.0),
        Point::new(100.0, 100.0),
    );
    for (f, arm, fore) in [(0, 0.0, 0.0), (10, 45.0, 0.0), (25, 90.0, 67.5)] {
        let want = rot(rot(hand, elbow, fore), shoulder, arm);
        let got = world_pivot(&c, "hand", f);
        assert!(got.distance(want) < 1e-9, "frame {f}: {got:?} vs {want:?}");
    }
    // Frame 10 by hand: 45° clockwise on screen about (100, 100).
    let got = world_pivot(&c, "hand", 10);
    let r = 80.0 / 2f64.sqrt();
    assert!(got.distance(Point::new(100.0 + r, 100.0 + r)) < 1e-9);
}

#[test]
fn repeat_makes_objects_named_from_values_and_drive_reads_the_frame() {
    let c = compile(
        "canvas 640 360\nframes 60\nlet n = 10\n\
         repeat i from 0 to n - 1 {\n  shape dot{i} circle 40 + i * 60 60 r 8\n  set opacity dot{i} 0 at frame i * 5\n}\n\
         shape moon circle 320 40 r 12\n\
         drive position moon 320 + 200 * sin(frame * pi / 30) 40\n\
         drive rotation dot{2 + 1} moon.x / 10\n",
    );
    for i in 0..10 {
        let id = c
            .scene
            .find(&format!("dot{i}"))
            .unwrap_or_else(|| panic!("dot{i}"));
        assert!((c.scene.objects[id].pivot.x - (40.0 + i as f64 * 60.0)).abs() < 1e-9);
    }
    assert!(c.scene.find("dot10").is_none());
    for f in [0, 7, 15, 44] {
        let want = 320.0 + 200.0 * (f as f64 * std::f64::consts::PI / 30.0).sin();
        let pos = value(&c, "moon", Prop::Position, f);
        assert!((pos[0] - want).abs() < 1e-12 && pos[1] == 40.0, "frame {f}");
        // A property reference: dot3 turns by moon.x / 10.
        assert!((value(&c, "dot3", Prop::Rotation, f)[0] - want / 10.0).abs() < 1e-12);
    }
}

/// A static image is evaluated once per render, a moving ball on every frame; without the
/// cache both on every frame.
#[test]
fn static_nodes_are_evaluated_once_per_render() {
    let c = compile(
        "canvas 160 90\nframes 12\nimage photo \"../astronaut.png\" at 80 45 size 64 64\n\
         shape ball circle 20 20 r 8 fill red\nchange position ball to 140 70 from frame 0 to frame 11\n",
    );
    let g = SceneGraph::build(&c.scene, &c.lines);
    let photo = c.scene.find("photo").unwrap();
    let ball = c.scene.find("ball").unwrap();
    assert!(!g.graph[g.output[photo]].timed && g.graph[g.output[ball]].timed);
    let r = Renderer::new(&c.scene, &g, 1.0, true);
    let cached: Vec<_> = (0..12).map(|k| r.frame(k).unwrap()).collect();
    assert_eq!((r.evaluations(photo), r.evaluations(ball)), (1, 12));
    let r = Renderer::new(&c.scene, &g, 1.0, false);
    let uncached: Vec<_> = (0..12).map(|k| r.frame(k).unwrap()).collect();
    assert_eq!((r.evaluations(photo), r.evaluations(ball)), (12, 12));
    assert!(cached == uncached, "the cache changes nothing drawn");
}

/// An image placed on whole pixels, unscaled and unturned, is copied bit for bit; a shrunk one
/// is prefiltered (a one-pixel checkerboard at a quarter size is an even grey, not an alias).
#[test]
fn images_are_copied_exactly_and_prefiltered_when_shrunk() {
    let dir = tempfile::tempdir().unwrap();
    let img = crate::common::pattern(20, 10, false);
    img.save(dir.path().join("p.png")).unwrap();
    let checker = image::RgbaImage::from_fn(256, 256, |x, y| {
        let v = if (x + y) % 2 == 0 { 255 } else { 0 };
        image::Rgba([v, v, v, 255])
    });
    checker.save(dir.path().join("c.png")).unwrap();
    let c = compile_str(
        "s.wm",
        "canvas 200 100\nframes 1\nimage p \"p.png\" at 30 25\nimage c \"c.png\" at 130 50 size 64 64\n",
        dir.path(),
    )
    .unwrap();
    let g = SceneGraph::build(&c.scene, &c.lines);
    let f = Renderer::new(&c.scene, &g, 1.0, true).frame(0).unwrap();
    for (x, y, p) in img.enumerate_pixels() {
        assert_eq!(f.get_pixel(20 + x, 20 + y), p, "({x},{y})");
    }
    assert_eq!(f.get_pixel(19, 20).0[3], 0);
    let grey: Vec<u8> = (22..78)
        .flat_map(|y| (102..158).map(move |x| (x, y)))
        .map(|(x, y)| f.get_pixel(x, y).0[0])
        .collect();
    let (lo, hi) = (*grey.iter().min().unwrap(), *grey.iter().max().unwrap());
    assert!(lo >= 100 && hi <= 155, "aliasing: levels {lo}..{hi}");
}

/// A group's opacity composites the group as one layer: where its two opaque squares overlap
/// the colour is the same as where one lies alone.
#[test]
fn group_opacity_is_one_layer() {
    let c = compile(
        "canvas 60 30\nframes 1\nbackground white\ngroup g {\n  shape a rect 0 0 40 30 fill #0000ff\n  shape b rect 20 0 40 30 fill #0000ff\n}\nset opacity g 0.5 at frame 0\n",
    );
    let g = SceneGraph::build(&c.scene, &c.lines);
    let f = Renderer::new(&c.scene, &g, 1.0, true).frame(0).unwrap();
    assert_eq!(f.get_pixel(10, 15), f.get_pixel(30, 15));
    assert!(f.get_pixel(30, 15).0[0] > 100 && f.get_pixel(30, 15).0[0] < 140);
}

fn bin() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_BIN_EXE_warpmorph"))
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn frames_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Slices equal the same frames of a full render byte for byte, whatever the thread count.
#[test]
fn slices_equal_full_renders_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("samples/scenes/demo.wm");
    let (full, part) = (dir.path().join("full"), dir.path().join("part"));
    let s = scene.to_str().unwrap();
    let o = run(&[
        "animate",
        s,
        "--out",
        full.to_str().unwrap(),
        "--threads",
        "2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&[
        "animate",
        s,
        "--slice",
        "30..41",
        "--out",
        part.to_str().unwrap(),
        "--threads",
        "1",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (full, part) = (frames_of(&full), frames_of(&part));
    assert_eq!(full.len(), 120);
    assert_eq!(part.len(), 12);
    for (name, bytes) in &part {
        let f = full
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name}"));
        assert!(&f.1 == bytes, "{name} differs from the full render");
    }
    assert_eq!(part[0].0, "frame_0030.png");
}

/// Golden frames of the sample scenes (pixel diff, 2 levels per channel).
#[test]
fn sample_scenes_match_their_golden_frames() {
    for (name, frame) in [
        ("demo", 45),
        ("ball", 20),
        ("face", 30),
        ("logo", 40),
        ("panel", 45),
        ("snake", 45),
    ] {
        let c = warpmorph_anim::compile_file(&root().join(format!("samples/scenes/{name}.wm")))
            .unwrap_or_else(|e| panic!("{e}"));
        let g = SceneGraph::build(&c.scene, &c.lines);
        let img = Renderer::new(&c.scene, &g, 0.5, true).frame(frame).unwrap();
        check_golden(&format!("scene_{name}_{frame}"), &img, 2);
    }
}

/// Errors say file:line:col, show the line with a caret, and name both lines of a conflict.
#[test]
fn errors_name_the_line_and_column() {
    let cases: [(&str, &str, &str); 12] = [
        ("shape ball circle 1 2 r 3\nset position bal 1 2 at frame 0\n", "s.wm:2:14", "did you mean 'ball'?"),
        ("image p \"../astronaut.png\"\nset fill p red at frame 0\n", "s.wm:2:10", "'fill' is a property of shapes"),
        ("frames 10\nshape b circle 1 2 r 3\nset rotation b 5 at frame 12\n", "s.wm:3:27", "frame 12 is outside the scene's frames 0..9"),
        ("shape s \"missing.svg\"\n", "s.wm:1:9", "missing.svg"),
        ("shape b circle 1 2 r 3\nset rotation b 5 at frame 3\nset rotation b 6 at frame 3\n", "s.wm:3:1", "s.wm:2:1"),
        ("shape a circle 1 2 r 3\nshape b circle 1 2 r 3\ndrive rotation a b.rotation\ndrive rotation b a.rotation\n", "in a circle", "s.wm:"),
        ("group g {\nshape a circle 1 2 r 3\n", "s.wm:1:1", "never closed"),
        ("shape a circle 1 2 r 3\nchange rotation a to 5 from frame 0 to frame 9 ease bouncy\n", "s.wm:2:53", "unknown ease"),
        ("shape a circle 1 2 r 3\nset size a 5 at frame 0\n", "s.wm:2:5", "unknown property 'size'"),
        ("shap a circle 1 2 r 3\n", "s.wm:1:1", "did you mean 'shape'?"),
        ("shape a circle 1 2 r 3\nset position a 1 at frame 0\n", "s.wm:2:", "expected"),
        ("let x = 1 +\n", "s.wm:1:", "expected a number"),
    ];
    for (script, place, words) in cases {
        let e = error(script);
        assert!(e.contains(place), "{script:?}: no {place} in\n{e}");
        assert!(e.contains(words), "{script:?}: no {words:?} in\n{e}");
        assert!(e.contains('^'), "{script:?}: no caret in\n{e}");
    }
    // From the command line: exit 2, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.wm");
    std::fs::write(
        &bad,
        "frames 5\nshape b circle 1 2 r 3\nset rotation b 5 at frame 9\n",
    )
    .unwrap();
    let out = dir.path().join("f");
    let o = run(&[
        "animate",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.wm:3:27"));
    assert!(!out.exists());
    let o = run(&[
        "animate",
        root().join("samples/scenes/ball.wm").to_str().unwrap(),
        "--slice",
        "5..500",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
}

/// The DOT graph names each node's kind, its line and whether it depends on time.
#[test]
fn the_graph_shows_kinds_lines_and_time() {
    let o = run(&[
        "graph",
        root().join("samples/scenes/demo.wm").to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let dot = String::from_utf8(o.stdout).unwrap();
    assert!(dot.starts_with("digraph scene {"));
    assert!(dot.contains("source: ../astronaut.png") && dot.contains("demo.wm:25"));
    let photo_draw = dot.lines().find(|l| l.contains("draw: photo")).unwrap();
    assert!(photo_draw.contains("time=\"timed\""), "{photo_draw}");
    let morph = dot
        .lines()
        .find(|l| l.contains("morph: photo to ../cat.png"))
        .unwrap();
    assert!(
        morph.contains("time=\"timed\"") && morph.contains("demo.wm:26"),
        "{morph}"
    );
    let ball = dot.lines().find(|l| l.contains("transform: ball")).unwrap();
    assert!(ball.contains("time=\"timed\""), "{ball}");
    assert!(dot.contains("compositor"));
}

/// The parser and compiler never panic: 100 000 random and mutated scripts.
#[test]
fn the_parser_survives_random_and_mutated_scripts() {
    let seeds: Vec<String> = ["demo", "ball", "face", "logo"]
        .iter()
        .map(|n| std::fs::read_to_string(root().join(format!("samples/scenes/{n}.wm"))).unwrap())
        // Morph lines read two photos and triangulate: a mutated script that keeps one would
        // spend the test's time there, so the morph seed below names files that are missing.
        .map(|t| t.lines().filter(|l| !l.starts_with("morph")).collect::<Vec<_>>().join("\n"))
        .chain([
            std::fs::read_to_string(root().join("samples/scenes/snake.wm")).unwrap(),
            "frames 20\nimage p \"../astronaut.png\" size 16 16\nmorph p to \"none.png\" points \"a.txt\" \"b.txt\" from frame 2 to frame 9 method tps warp-ease smooth\nshape s circle 5 5 r 4\nlattice l on s rest \"../astronaut-lattice.txt\"\nchange lattice l to \"../astronaut-lattice-moved.txt\" from frame 0 to frame 9\nkey s \"../keys/star.svg\" at frame 3 ease bounce-out\nffd f on p frame 0,0,10,0,0,10 grid \"../astronaut-ffd.txt\"\n".to_string(),
        ])
        .collect();
    const WORDS: [&str; 48] = [
        "shape ",
        "group ",
        "{",
        "}",
        "\n",
        "set ",
        "change ",
        "position ",
        "rotation ",
        "frame ",
        "at ",
        "from ",
        "to ",
        "by ",
        "by-factor ",
        "ease ",
        "repeat ",
        "let ",
        "= ",
        "drive ",
        "move ",
        "along ",
        "\"M 0 0 L 10 10\" ",
        "(",
        ")",
        ",",
        "+",
        "-",
        "*",
        "/",
        "^",
        "#ff0000 ",
        "{i}",
        "ball.x ",
        "sin(",
        "frame",
        " 1e308",
        " -0",
        "def f(a) {\n",
        "use f u (2)\n",
        "key ",
        "morph ",
        "lattice ",
        "bend ",
        "pull ",
        "ffd ",
        "on ",
        "rest ",
    ];
    let mut rng = Rng::new(12);
    let dir = root().join("samples/scenes");
    for case in 0..100_000 {
        let text = if case % 4 == 0 {
            (0..rng.next_u64() % 60)
                .map(|_| WORDS[(rng.next_u64() % WORDS.len() as u64) as usize])
                .collect::<String>()
        } else {
            let mut s = seeds[case % seeds.len()].clone().into_bytes();
            for _ in 0..1 + rng.next_u64() % 6 {
                let at = (rng.next_u64() as usize) % (s.len() + 1);
                match rng.next_u64() % 4 {
                    0 => {
                        let w = WORDS[(rng.next_u64() % WORDS.len() as u64) as usize];
                        s.splice(at..at, w.bytes());
                    }
                    1 => {
                        let end = (at + 1 + (rng.next_u64() as usize) % 20).min(s.len());
                        s.drain(at.min(end)..end);
                    }
                    2 if at < s.len() => s[at] = (rng.next_u64() & 0x7f) as u8,
                    _ => s.insert(
                        at.min(s.len()),
                        b"0123456789 \n{}\"#.-"[(rng.next_u64() % 18) as usize],
                    ),
                }
            }
            String::from_utf8_lossy(&s).into_owned()
        };
        let r = std::panic::catch_unwind(|| compile_str_limited("f.wm", &text, &dir, 5000));
        match r {
            Ok(Ok(c)) => {
                // Any compiled scene evaluates at its ends without panicking.
                for k in [0, c.scene.frames - 1] {
                    let ev = FrameEval::new(&c.scene, k);
                    for id in 0..c.scene.objects.len().min(50) {
                        let _ = ev.world(id);
                    }
                }
            }
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
            }
            Err(_) => {
                let out = root().join("tests/output/fuzz");
                std::fs::create_dir_all(&out).unwrap();
                std::fs::write(out.join(format!("scene_{case}.wm")), &text).unwrap();
                panic!("case {case} panicked: tests/output/fuzz/scene_{case}.wm");
            }
        }
    }
}

/// `def`/`use` instantiate a container with parameters (names inside are the def's own) and
/// `include` reads another file relative to the script.
#[test]
fn defs_are_containers_with_parameters_and_includes_read_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("parts.wm"), "def wheel(x, r) {\n  shape rim circle x 100 r r\n  change rotation rim to 360 from frame 0 to frame 9\n}\n").unwrap();
    let c = compile_str(
        "s.wm",
        "frames 10\ninclude \"parts.wm\"\nuse wheel front (50, 10)\nuse wheel back (150, 20)\nchange position back by 10 0 from frame 0 to frame 9\n",
        dir.path(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let front = c.scene.find("front::rim").unwrap();
    let back = c.scene.find("back::rim").unwrap();
    assert!((c.scene.objects[front].pivot.x - 50.0).abs() < 1e-9);
    assert!((c.scene.objects[back].pivot.x - 150.0).abs() < 1e-9);
    assert_eq!(value(&c, "front::rim", Prop::Rotation, 9)[0], 360.0);
    // The instance is a group whose pivot is its child's; moving it moves the wheel.
    assert!((world_pivot(&c, "back::rim", 9).x - 160.0).abs() < 1e-9);
    let e = compile_str("s.wm", "use wheel w (1)\n", dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("s.wm:1:5") && e.contains("no def named 'wheel'"),
        "{e}"
    );
}
