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
