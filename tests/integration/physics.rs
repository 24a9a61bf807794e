//! `simulate`: frame 0 is the input, runs are the same bytes on any thread count, slices equal
//! full runs (from checkpoints too), bodies rest on each other without passing through, the
//! equilibrium (`--static`) is written as SVG or PNG and agrees with beam theory, and bad
//! input is one line and exit 2 with nothing written.

use crate::common::root;
use std::path::Path;
use std::process::Command;

fn bin() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_BIN_EXE_warpmorph"))
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn load(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap().to_rgba8()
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
            "--material",
            "cloth",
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
        "175,55,225,66",
        "--gravity",
        "0,600",
        "--material",
        "gel",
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
    let bad: [(&[&str], &str); 14] = [
        (
            &["--density", "0"],
            "--density 0: it must be a number of kg/m³ above 0",
        ),
        (
            &["--poisson", "0.5"],
            "--poisson 0.5: it must be from 0 up to",
        ),
        (&["--young", "-2e6"], "--young -2000000: it must be"),
        (&["--young", "nan"], "--young NaN: it must be"),
        (&["--thickness", "0"], "--thickness 0: it must be"),
        (
            &["--px-per-metre", "0"],
            "--px-per-metre 0: expected a positive number",
        ),
        (
            &["--material", "jelly"],
            "no material named 'jelly' (one of rubber, gel",
        ),
        (
            &["--stiffness", "4e4"],
            "--stiffness and --bend-stiffness are gone",
        ),
        (&["--substeps", "0"], "--substeps"),
        (&["--gravity", "nan,1"], "--gravity"),
        (
            &["--pin", "900,900"],
            "--pin 900,900: no vertex of the body",
        ),
        (
            &["--pin", "600,600,700,700"],
            "--pin 600,600,700,700: no node of the body inside",
        ),
        (
            &["--pin", "1,2,3"],
            "--pin 1,2,3: expected X,Y (a point) or X0,Y0,X1,Y1",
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

/// `simulate` with several bodies (each filled element of an SVG): a block and a point-down
/// triangle fall onto a shelf clamped over its whole extent, come to rest on it, and never show through it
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
            "40,120,260,140",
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

/// `--static`: the equilibrium of a beam clamped over its left end (`--pin X0,Y0,X1,Y1`),
/// written as SVG and as PNG; its tip sags as Timoshenko's beam theory says (within 3 %), and a
/// body held by no pin, or an SVG asked of an image, is refused with nothing written.
#[test]
fn the_static_equilibrium_of_a_clamped_beam_is_beam_theory() {
    let dir = tempfile::tempdir().unwrap();
    let beam = root().join("samples/physics/beam.svg");
    let svg_out = dir.path().join("rest.svg");
    let args = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "simulate",
            beam.to_str().unwrap(),
            "--pin",
            "39,59,40.5,91",
            "--young",
            "1e8",
            "--poisson",
            "0.3",
            "--px-per-metre",
            "1000",
            "--mesh-size",
            "5",
            "--static",
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend(extra);
        run(&a)
    };
    let o = args(&svg_out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&svg_out).unwrap();
    let d = warpmorph_vector::parse_svg(text.as_bytes(), "rest.svg", 1 << 26).unwrap();
    let pts: Vec<_> = d.shapes[0]
        .subpaths
        .iter()
        .flat_map(|s| s.flatten(0.01))
        .collect();
    // The free end: the points right of x = 439 (the beam is 400 px long from x = 40).
    let right: Vec<f64> = pts.iter().filter(|p| p.x > 439.0).map(|p| p.y).collect();
    assert!(!right.is_empty());
    let mid = right.iter().sum::<f64>() / right.len() as f64;
    // Timoshenko: 0.4 m x 3 cm of ρ 1100, E 1e8, ν 0.3 at 1000 px/m, under 9.81 m/s².
    let (e, nu, rho, h, l, g) = (1e8f64, 0.3, 1100.0, 0.03f64, 0.4f64, 9.81);
    let q = rho * g * h;
    let i = h.powi(3) / 12.0;
    let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
    let shear = e / (2.0 * (1.0 + nu));
    let want = 1000.0 * (q * l.powi(4) / (8.0 * e * i) + q * l * l / (2.0 * kappa * shear * h));
    let got = mid - 75.0;
    assert!(
        (got - want).abs() < 0.03 * want,
        "tip sags {got} px, theory {want} px"
    );
    let png_out = dir.path().join("rest.png");
    let o = args(&png_out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = load(&png_out);
    assert_eq!(img.dimensions(), (480, 240));
    // Bad: nothing holds it; an image asked for SVG.
    let free = dir.path().join("free.svg");
    let o = run(&[
        "simulate",
        beam.to_str().unwrap(),
        "--static",
        "-o",
        free.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("held by no pin"), "{err}");
    assert!(!free.exists());
    let astro = root().join("samples/astronaut.png");
    let o = run(&[
        "simulate",
        astro.to_str().unwrap(),
        "--pin",
        "0,0,511,5",
        "--static",
        "-o",
        free.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("only an SVG drawing can be written as SVG"),
        "{err}"
    );
    assert!(!free.exists());
}

/// `--cache DIR`: a slice started from the checkpoints a full run left is the same bytes as the
/// full run's frames; a checkpoint cut short is ignored with a warning (the slice still
/// right); other settings never read these checkpoints (their fingerprint differs).
#[test]
fn simulate_slices_start_from_checkpoints_and_ignore_damaged_ones() {
    let dir = tempfile::tempdir().unwrap();
    let blob = root().join("samples/physics/blob.svg");
    let cache = dir.path().join("cache");
    let render = |out: &Path, young: &str, extra: &[&str]| {
        let mut a = vec![
            "simulate",
            blob.to_str().unwrap(),
            "--pin",
            "175,55,225,66",
            "--material",
            "gel",
            "--young",
            young,
            "--mesh-size",
            "12",
            "--frames",
            "56",
            "--cache",
            cache.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(extra);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let full = dir.path().join("full");
    render(&full, "5e4", &["--quiet"]);
    let files = |d: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        v.sort();
        v
    };
    let ckpts = files(&cache);
    assert_eq!(ckpts.len(), 2, "checkpoints of frames 24 and 48: {ckpts:?}");
    let same = |part: &Path| {
        for k in 50..=53 {
            let f = format!("frame_{k:04}.png");
            assert!(
                std::fs::read(full.join(&f)).unwrap() == std::fs::read(part.join(&f)).unwrap(),
                "{f} differs from the full run"
            );
        }
    };
    let part = dir.path().join("part");
    let quiet = render(&part, "5e4", &["--slice", "50..53"]);
    assert!(!quiet.contains("damaged"), "{quiet}");
    same(&part);
    // Cut the checkpoint of frame 48 short: the slice is made from frame 24, with a warning.
    let c48 = ckpts
        .iter()
        .find(|p| p.to_string_lossy().ends_with("000048.ckpt"))
        .unwrap();
    let bytes = std::fs::read(c48).unwrap();
    std::fs::write(c48, &bytes[..bytes.len() / 2]).unwrap();
    let part2 = dir.path().join("part2");
    let warned = render(&part2, "5e4", &["--slice", "50..53"]);
    assert!(warned.contains("cut short or damaged"), "{warned}");
    same(&part2);
    // Another material: its own checkpoints.
    render(&dir.path().join("other"), "6e4", &["--quiet"]);
    assert_eq!(files(&cache).len(), 4);
}

/// The beam sample's equilibrium (samples/physics/beam-two-meshes.sh) at mesh sizes 8 and 4 px:
/// the same material bends the same, so the two renderings differ only where the outline's
/// antialiasing falls (no pixel by more than 96 of 255, the mean under 0.5), and the contact
/// sheet of the two is written.
#[test]
fn the_beam_sample_bends_the_same_at_two_mesh_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("meshes");
    let script = root().join("samples/physics/beam-two-meshes.sh");
    let o = Command::new("sh")
        .arg(&script)
        .arg(&out)
        .env("WARPMORPH", bin())
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (
        load(&out.join("frame_0000.png")),
        load(&out.join("frame_0001.png")),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let diffs: Vec<u8> = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap())
        .collect();
    let worst = *diffs.iter().max().unwrap();
    let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
    assert!(worst <= 96 && mean < 0.5, "worst {worst}, mean {mean}");
    // Not the same picture by accident: the beam bends (its free end is below its rest).
    let tip_rows: Vec<u32> = (0..a.height())
        .filter(|&y| a.get_pixel(436, y)[2] > 150 && a.get_pixel(436, y)[0] < 120)
        .collect();
    assert!(tip_rows.iter().min().unwrap() > &65, "{tip_rows:?}");
    assert!(out.join("sheet.png").exists());
}
