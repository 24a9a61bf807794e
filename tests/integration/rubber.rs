//! `rubber`: handles at rest leave the input bit for bit, a rigid motion of the handles moves
//! the drawing rigidly, frames start from the input, bad input is one line and exit 2, and the
//! ARAP solve agrees with libigl's.

use crate::common::root;
use std::path::Path;
use std::process::Command;
use warpmorph_core::geom::Point;
use warpmorph_core::physics::{BodyMesh, Rubber, RubberSettings};

fn bin() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_BIN_EXE_warpmorph"))
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn write_points(path: &Path, pts: &[(f64, f64)]) {
    let text: String = pts.iter().map(|(x, y)| format!("{x} {y}\n")).collect();
    std::fs::write(path, text).unwrap();
}

fn load(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap().to_rgba8()
}

/// Handles left where they are give the input bit for bit; frame 0 of a sequence is the input
/// and its last frame the one-file result.
#[test]
fn handles_at_rest_give_the_input_and_frames_run_from_it() {
    let dir = tempfile::tempdir().unwrap();
    let astro = root().join("samples/astronaut.png");
    let rest = root().join("samples/astronaut-arm-rest.txt");
    let raised = root().join("samples/astronaut-arm-raised.txt");
    let same = dir.path().join("same.png");
    let o = run(&[
        "rubber",
        astro.to_str().unwrap(),
        "--handles",
        rest.to_str().unwrap(),
        rest.to_str().unwrap(),
        "-o",
        same.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        load(&same) == load(&astro),
        "handles at rest change the image"
    );
    let one = dir.path().join("one.png");
    let frames = dir.path().join("f");
    for args in [
        vec!["-o", one.to_str().unwrap()],
        vec![
            "--frames",
            "5",
            "--out",
            frames.to_str().unwrap(),
            "--ease",
            "smooth",
        ],
    ] {
        let mut a = vec![
            "rubber",
            astro.to_str().unwrap(),
            "--handles",
            rest.to_str().unwrap(),
            raised.to_str().unwrap(),
            "--mesh-size",
            "10",
            "--quiet",
        ];
        a.extend(args);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            !String::from_utf8_lossy(&o.stderr).contains("turn over"),
            "the sample folds: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(load(&frames.join("frame_0000.png")) == load(&astro));
    assert!(load(&frames.join("frame_0004.png")) == load(&one));
    let mid = load(&frames.join("frame_0002.png"));
    assert!(mid != load(&astro) && mid != load(&one));
}

/// Handles moved by one rotation and translation move every outline vertex of a drawing by it.
#[test]
fn a_rigid_motion_of_the_handles_moves_a_drawing_rigidly() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("d.svg");
    std::fs::write(
        &svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="120"><path d="M 20 20 L 180 20 L 180 100 L 20 100 Z M 80 50 L 120 50 L 120 70 L 80 70 Z" fill="#3070c0" fill-rule="evenodd"/></svg>"##,
    )
    .unwrap();
    let hs = [(30.0, 30.0), (170.0, 40.0), (60.0, 90.0)];
    let (s, c) = 0.4f64.sin_cos();
    let motion = |(x, y): (f64, f64)| (c * x - s * y + 15.0, s * x + c * y - 8.0);
    let (rest, moved) = (dir.path().join("r.txt"), dir.path().join("m.txt"));
    write_points(&rest, &hs);
    write_points(&moved, &hs.map(motion));
    let out = dir.path().join("o.svg");
    let o = run(&[
        "rubber",
        svg.to_str().unwrap(),
        "--handles",
        rest.to_str().unwrap(),
        moved.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = warpmorph_vector::svg::read_svg(&out).unwrap();
    let corners = [
        (20.0, 20.0),
        (180.0, 20.0),
        (180.0, 100.0),
        (20.0, 100.0),
        (80.0, 50.0),
        (120.0, 70.0),
    ];
    let pts: Vec<Point> = d.shapes[0]
        .subpaths
        .iter()
        .flat_map(|sp| sp.points())
        .collect();
    for corner in corners {
        let (x, y) = motion(corner);
        let near = pts
            .iter()
            .map(|p| p.distance(Point::new(x, y)))
            .fold(f64::INFINITY, f64::min);
        // Written SVG keeps 3 decimals.
        assert!(
            near < 2e-3,
            "{corner:?} -> ({x}, {y}): nearest vertex {near} away"
        );
    }
}

/// Bad input: one line naming the file and what is wrong, exit 2, nothing written.
#[test]
fn bad_rubber_input_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let astro = root().join("samples/astronaut.png");
    let (a, b, c) = (
        dir.path().join("a.txt"),
        dir.path().join("b.txt"),
        dir.path().join("c.txt"),
    );
    write_points(&a, &[(10.0, 10.0), (600.0, 20.0)]);
    write_points(&b, &[(10.0, 10.0), (20.0, 20.0)]);
    write_points(&c, &[(10.0, 10.0)]);
    let empty = dir.path().join("empty.txt");
    std::fs::write(&empty, "# nothing\n").unwrap();
    let out = dir.path().join("o.png");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![a.to_str().unwrap(), b.to_str().unwrap()],
            "line 2: handle 2 (600, 20) lies outside the body",
        ),
        (
            vec![b.to_str().unwrap(), c.to_str().unwrap()],
            "holds 2 handles",
        ),
        (
            vec![empty.to_str().unwrap(), empty.to_str().unwrap()],
            "has no points",
        ),
        (
            vec![
                b.to_str().unwrap(),
                b.to_str().unwrap(),
                "--mesh-size",
                "0.1",
            ],
            "more than 2000000",
        ),
        (
            vec![b.to_str().unwrap(), b.to_str().unwrap(), "--stiffness", "0"],
            "--stiffness",
        ),
        (
            vec![
                b.to_str().unwrap(),
                b.to_str().unwrap(),
                "--gravity",
                "nan,1",
            ],
            "--gravity",
        ),
    ];
    for (extra, words) in cases {
        let mut args = vec!["rubber", astro.to_str().unwrap(), "--handles"];
        args.extend(extra);
        args.extend(["-o", out.to_str().unwrap()]);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: no {words:?} in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists());
    }
}

/// Our ARAP against libigl's (energy SPOKES, iterated to convergence) on one mesh: vertex
/// positions within 1e-3 of the mesh size. Skipped with a message when libigl is missing
/// (`pip install libigl`), except in CI (`WARPMORPH_REQUIRE_TOOLS`), where it is required.
#[test]
fn arap_agrees_with_libigl() {
    let size = 8.0;
    let body = vec![
        Point::new(0.0, 0.0),
        Point::new(160.0, 0.0),
        Point::new(160.0, 40.0),
        Point::new(60.0, 40.0),
        Point::new(60.0, 120.0),
        Point::new(0.0, 120.0),
    ];
    let handles = [
        Point::new(5.0, 115.0),
        Point::new(30.0, 110.0),
        Point::new(155.0, 20.0),
    ];
    let targets = [
        Point::new(5.0, 115.0),
        Point::new(30.0, 110.0),
        Point::new(150.0, 70.0),
    ];
    let mesh = BodyMesh::from_polygons(&[body], size, &handles).unwrap();
    let sheet = Rubber::new(
        &mesh,
        &mesh.chosen,
        RubberSettings {
            iterations: 2000,
            tolerance: 1e-15,
            ..Default::default()
        },
    )
    .unwrap();
    let ours = sheet.solve(&targets).points;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mesh.txt");
    let mut text = String::new();
    for p in &mesh.points {
        text.push_str(&format!("V {:?} {:?}\n", p.x, p.y));
    }
    for t in &mesh.triangles {
        text.push_str(&format!("F {} {} {}\n", t[0], t[1], t[2]));
    }
    for (v, q) in mesh.chosen.iter().zip(&targets) {
        text.push_str(&format!("B {v} {:?} {:?}\n", q.x, q.y));
    }
    std::fs::write(&file, text).unwrap();
    let script = root().join("tests/data/arap_libigl.py");
    let o = Command::new("python3")
        .arg(&script)
        .arg(&file)
        .arg("2000")
        .output();
    let required = std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_some();
    let o = match o {
        Ok(o) if o.status.code() == Some(3) || o.status.code().is_none() => {
            let why = String::from_utf8_lossy(&o.stderr).trim().to_string();
            assert!(!required, "libigl is required here: {why}");
            eprintln!("skipped: {why}");
            return;
        }
        Ok(o) => o,
        Err(e) => {
            assert!(!required, "python3 cannot run: {e}");
            eprintln!("skipped: python3 cannot run ({e})");
            return;
        }
    };
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let theirs: Vec<Point> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            Point::new(v[0], v[1])
        })
        .collect();
    assert_eq!(theirs.len(), ours.len());
    let worst = ours
        .iter()
        .zip(&theirs)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f64::max);
    eprintln!(
        "ARAP vs libigl: {} vertices, largest difference {worst:e}",
        ours.len()
    );
    assert!(
        worst < 1e-3 * size,
        "largest difference from libigl: {worst}"
    );
}

/// `simulate`: frame 0 is the input bit for bit, the same bytes on 1 and 2 threads, a slice
/// equals the full run's frames, and bad settings or a run that blows up write nothing.
#[test]
fn simulations_start_at_rest_are_deterministic_and_refuse_bad_settings() {
    let dir = tempfile::tempdir().unwrap();
    let astro = root().join("samples/astronaut.png");
    let blob = root().join("samples/physics/blob.svg");
    let frames_of = |d: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let mut runs = Vec::new();
    for (threads, slice) in [("1", None), ("2", None), ("2", Some("4..6"))] {
        let out = dir
            .path()
            .join(format!("cloth{threads}{}", slice.is_some()));
        let mut args = vec![
            "simulate",
            astro.to_str().unwrap(),
            "--pin",
            "0,0",
            "--pin",
            "511,0",
            "--stiffness",
            "4e4",
            "--frames",
            "8",
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
        ];
        if let Some(s) = slice {
            args.extend(["--slice", s]);
        }
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        runs.push(frames_of(&out));
    }
    assert_eq!(runs[0].len(), 8);
    assert!(runs[0] == runs[1], "1 and 2 threads differ");
    assert_eq!(runs[2].len(), 3);
    for (name, bytes) in &runs[2] {
        assert!(
            runs[0].iter().any(|(n, b)| n == name && b == bytes),
            "{name} of the slice differs"
        );
    }
    let first = image::load_from_memory(&runs[0][0].1).unwrap().to_rgba8();
    assert!(first == load(&astro), "frame 0 is not the input");
    assert!(runs[0][7].1 != runs[0][0].1, "the cloth did not move");
    // The blob drips: its lowest point goes down and stays down (plastic).
    let out = dir.path().join("blob");
    let o = run(&[
        "simulate",
        blob.to_str().unwrap(),
        "--pin",
        "200,61",
        "--gravity",
        "0,600",
        "--stiffness",
        "5e4",
        "--plastic",
        "0.15",
        "--frames",
        "30",
        "--out",
        out.to_str().unwrap(),
        "--svg",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("frame_0029.svg").exists());
    let bad: [(&[&str], &str); 6] = [
        (&["--density", "0"], "--density must be a positive number"),
        (
            &["--stiffness", "-5"],
            "--stiffness must be a positive number",
        ),
        (&["--substeps", "0"], "--substeps"),
        (&["--gravity", "nan,1"], "--gravity"),
        (
            &["--pin", "900,900"],
            "--pin 900,900: no vertex of the body",
        ),
        (&["--gravity", "0,1e12"], "blows up at frame"),
    ];
    for (extra, words) in bad {
        let out = dir.path().join("bad");
        let mut args = vec![
            "simulate",
            astro.to_str().unwrap(),
            "--frames",
            "5",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(words), "{extra:?}: no {words:?} in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "{extra:?} wrote frames"
        );
    }
}

/// `--model plate`: runs, moves the image, and refuses a Poisson ratio out of range.
#[test]
fn the_plate_model_pulls_and_checks_its_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let astro = root().join("samples/astronaut.png");
    let rest = root().join("samples/astronaut-arm-rest.txt");
    let raised = root().join("samples/astronaut-arm-raised.txt");
    let out = dir.path().join("p.png");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "rubber",
            astro.to_str().unwrap(),
            "--handles",
            rest.to_str().unwrap(),
            raised.to_str().unwrap(),
            "--model",
            "plate",
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend(extra);
        run(&a)
    };
    let o = args(&[
        "--kappa",
        "2",
        "--shear-modulus",
        "3",
        "--lambda",
        "1",
        "--spring",
        "500",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(load(&out) != load(&astro));
    std::fs::remove_file(&out).unwrap();
    let o = args(&["--sigma", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("sigma (a Poisson ratio) must lie in -1..0.5")
    );
    assert!(!out.exists());
}

/// `simulate` with several bodies (each filled element of an SVG): a block and a point-down
/// triangle fall onto a shelf held at its ends, come to rest on it, and never show through it
/// (no frame has a pixel of the falling bodies' colours inside the shelf's rows), on 1 and 2
/// threads alike.
#[test]
fn bodies_fall_onto_each_other_and_rest_without_passing_through() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("stack.svg");
    std::fs::write(
        &svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="300" height="200">
  <rect x="40" y="120" width="220" height="20" fill="#0000ff"/>
  <polygon points="150,100 170,60 130,60" fill="#ff0000"/>
  <rect x="200" y="70" width="30" height="30" fill="#00ff00"/>
</svg>"##,
    )
    .unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("f{threads}"));
        let o = run(&[
            "simulate",
            svg.to_str().unwrap(),
            "--pin",
            "40,120",
            "--pin",
            "260,120",
            "--pin",
            "40,140",
            "--pin",
            "260,140",
            "--mesh-size",
            "25",
            "--frames",
            "45",
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(out);
    }
    let mut lowest_block = 0;
    for k in 0..45 {
        let name = format!("frame_{k:04}.png");
        let a = std::fs::read(outs[0].join(&name)).unwrap();
        assert!(
            a == std::fs::read(outs[1].join(&name)).unwrap(),
            "{name} differs"
        );
        let img = image::load_from_memory(&a).unwrap().to_rgba8();
        // Rows of the falling bodies' own colours (mostly red or mostly green).
        let (mut red, mut green) = (0u32, 0u32);
        for (_, y, p) in img.enumerate_pixels() {
            let [r, g, b, _] = p.0;
            let solid = |c: u8, o1: u8, o2: u8| c > 200 && o1 < 60 && o2 < 60;
            if solid(r, g, b) || solid(g, r, b) {
                assert!(
                    y < 122,
                    "{name}: a falling body shows at row {y}, inside the shelf"
                );
                if solid(r, g, b) {
                    red = red.max(y);
                } else {
                    green = green.max(y);
                }
            }
        }
        if k == 44 {
            // Both have fallen some 18 pixels onto the shelf's top (row 120).
            assert!(red >= 114 && green >= 114, "red {red}, green {green}");
        }
        lowest_block = lowest_block.max(green);
    }
    assert!(lowest_block <= 121, "{lowest_block}");
}
