//! The command line as a user meets it: outputs, exit codes, one-line errors, nothing half-written.

use crate::common::{pattern, sample, write_points};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use warpmorph_core::geom::Point;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_warpmorph"))
}

pub(crate) fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

pub(crate) fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts exit code 2, exactly one line on stderr containing every `needle`, and no `output`.
pub(crate) fn assert_bad(out: &Output, needles: &[&str], output: &Path) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks '{n}': {err}");
    }
    assert!(!output.exists(), "{} was written", output.display());
}

/// A morph over two small images with the given point-file texts; returns its output and folder.
/// `morph DIR/a.png DIR/b.png --points-a DIR/a.txt --points-b DIR/b.txt --frames N --out OUT`
/// followed by `extra`.
fn morph_args(dir: &Path, frames: &str, out: &Path, extra: &[&str]) -> Vec<String> {
    let f = |n: &str| s(&dir.join(n)).to_string();
    let mut args: Vec<String> = vec![
        "morph".into(),
        f("a.png"),
        f("b.png"),
        "--points-a".into(),
        f("a.txt"),
        "--points-b".into(),
        f("b.txt"),
        "--frames".into(),
        frames.into(),
        "--out".into(),
        s(out).into(),
    ];
    args.extend(extra.iter().map(|x| x.to_string()));
    args
}

fn morph_with(pa: &str, pb: &str, extra: &[&str]) -> (Output, PathBuf, tempfile::TempDir) {
    let d = tmp();
    let (a, b) = (d.path().join("a.png"), d.path().join("b.png"));
    pattern(64, 48, false).save(&a).unwrap();
    pattern(64, 48, false).save(&b).unwrap();
    std::fs::write(d.path().join("a.txt"), pa).unwrap();
    std::fs::write(d.path().join("b.txt"), pb).unwrap();
    let out_dir = d.path().join("frames");
    let out = bin()
        .args(morph_args(d.path(), "3", &out_dir, extra))
        .output()
        .unwrap();
    (out, out_dir, d)
}

#[test]
fn morph_writes_numbered_frames_whose_ends_are_the_inputs_and_a_gif() {
    let d = tmp();
    let frames = d.path().join("f");
    let gif = d.path().join("m.gif");
    let out = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "--points-a",
        s(&sample("astronaut.txt")),
        "--points-b",
        s(&sample("cat.txt")),
        "--frames",
        "4",
        "--out",
        s(&frames),
        "--gif",
        s(&gif),
        "--threads",
        "2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "frame_0000.png",
            "frame_0001.png",
            "frame_0002.png",
            "frame_0003.png"
        ]
    );
    let first = image::open(frames.join("frame_0000.png")).unwrap();
    assert_eq!(
        first.color(),
        image::ColorType::Rgb8,
        "no input has alpha: RGB out"
    );
    assert!(first.to_rgba8() == image::open(sample("astronaut.png")).unwrap().to_rgba8());
    let last = image::open(frames.join("frame_0003.png"))
        .unwrap()
        .to_rgba8();
    assert!(last == image::open(sample("cat.png")).unwrap().to_rgba8());
    let g = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    use image::AnimationDecoder;
    assert_eq!(g.into_frames().count(), 4);
}

#[test]
fn morph_at_renders_one_frame_equal_to_the_sequence_frame() {
    let d = tmp();
    let one = d.path().join("one.png");
    let files = ["astronaut.png", "cat.png", "astronaut.txt", "cat.txt"].map(sample);
    let base = [
        "morph",
        s(&files[0]),
        s(&files[1]),
        "--points-a",
        s(&files[2]),
        "--points-b",
        s(&files[3]),
    ];
    let mut args = base.to_vec();
    args.extend(["--at", "0.5", "-o", s(&one), "--warp-ease", "smooth"]);
    assert!(run(&args).status.success());
    let frames = d.path().join("f");
    let mut args = base.to_vec();
    args.extend([
        "--frames",
        "3",
        "--out",
        s(&frames),
        "--warp-ease",
        "smooth",
        "--quiet",
    ]);
    assert!(run(&args).status.success());
    let a = image::open(&one).unwrap().to_rgba8();
    let b = image::open(frames.join("frame_0001.png"))
        .unwrap()
        .to_rgba8();
    assert!(a == b);
}

#[test]
fn warp_identity_of_a_16_bit_gray_image_is_exact() {
    let d = tmp();
    let img = d.path().join("g16.png");
    let gray = image::ImageBuffer::<image::Luma<u16>, _>::from_fn(40, 30, |x, y| {
        image::Luma([(x * 1500 + y * 700) as u16])
    });
    gray.save(&img).unwrap();
    let pts = d.path().join("p.txt");
    write_points(
        &pts,
        &[
            Point::new(10.0, 10.0),
            Point::new(30.5, 12.25),
            Point::new(20.0, 25.0),
        ],
    );
    let out = d.path().join("o.png");
    let r = run(&[
        "warp",
        s(&img),
        "--from",
        s(&pts),
        "--to",
        s(&pts),
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let want = image::open(&img).unwrap().to_rgba8();
    assert!(image::open(&out).unwrap().to_rgba8() == want);
}

#[test]
fn diff_exit_codes_metrics_and_heatmap() {
    let d = tmp();
    let (a, b, c) = (
        d.path().join("a.png"),
        d.path().join("b.png"),
        d.path().join("c.png"),
    );
    let img = pattern(30, 20, false);
    img.save(&a).unwrap();
    let mut other = img.clone();
    other.put_pixel(3, 4, image::Rgba([0, 0, 0, 255]));
    other.save(&b).unwrap();
    pattern(31, 20, false).save(&c).unwrap();
    let same = run(&["diff", s(&a), s(&a)]);
    assert_eq!(same.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&same.stdout).contains("psnr inf"));
    let heat = d.path().join("h.png");
    let differ = run(&["diff", s(&a), s(&b), "--heatmap", s(&heat)]);
    assert_eq!(differ.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&differ.stdout).contains("differing 1 of 600"));
    assert!(heat.exists());
    assert_eq!(
        run(&["diff", s(&a), s(&b), "--max-differing", "1"])
            .status
            .code(),
        Some(0)
    );
    assert_eq!(
        run(&["diff", s(&a), s(&b), "--tolerance", "255"])
            .status
            .code(),
        Some(0)
    );
    assert_eq!(run(&["diff", s(&a), s(&c)]).status.code(), Some(1));
    assert_eq!(
        run(&["diff", s(&a), "/nonexistent.png"]).status.code(),
        Some(2)
    );
}

#[test]
fn overlay_draws_over_the_image() {
    let d = tmp();
    let out = d.path().join("o.png");
    let r = run(&[
        "overlay",
        s(&sample("cat.png")),
        "--points",
        s(&sample("cat.txt")),
        "-o",
        s(&out),
    ]);
    assert!(r.status.success());
    let o = image::open(&out).unwrap().to_rgba8();
    let i = image::open(sample("cat.png")).unwrap().to_rgba8();
    let rep = warpmorph_core::diff::compare(&i, &o, 0).unwrap();
    assert!(rep.differing > 1000, "{rep:?}");
}

const OK3: &str = "10 10\n50 10\n30 40\n";

#[test]
fn different_point_counts_name_both_files_and_counts() {
    let (out, dir, _d) = morph_with(OK3, "10 10\n50 10\n", &[]);
    assert_bad(&out, &["a.txt has 3 points", "b.txt has 2"], &dir);
}

#[test]
fn a_malformed_line_is_named_by_file_line_and_text() {
    let (out, dir, _d) = morph_with(OK3, "10 10\n# c\n50 ten\n30 40\n", &[]);
    assert_bad(&out, &["b.txt:3:", "'50 ten'"], &dir);
}

#[test]
fn non_finite_values_are_refused() {
    for bad in ["nan 3", "inf 4", "1e999 2"] {
        let (out, dir, _d) = morph_with(&format!("10 10\n50 10\n{bad}\n"), OK3, &[]);
        assert_bad(&out, &["a.txt:3:", "finite"], &dir);
    }
}

#[test]
fn a_repeated_point_names_both_lines() {
    let (out, dir, _d) = morph_with("10 10\n50 10\n10 10\n", OK3, &[]);
    assert_bad(&out, &["a.txt:3:", "line 1"], &dir);
}

#[test]
fn too_few_or_collinear_points_are_refused() {
    let (out, dir, _d) = morph_with("10 10\n50 10\n", "10 10\n50 10\n", &["--no-border"]);
    assert_bad(&out, &["a.txt", "at least 3"], &dir);
    let line = "1 1\n2 2\n3 3\n4 4\n";
    let (out, dir, _d) = morph_with(line, line, &["--no-border"]);
    assert_bad(&out, &["a.txt", "one line"], &dir);
}

#[test]
fn points_outside_the_image_are_accepted_and_the_ends_are_the_inputs() {
    for method in ["triangles", "tps", "mls-rigid"] {
        let (out, dir, d) = morph_with(OK3, "10 10\n170 -30\n30 40\n", &["--method", method]);
        assert!(
            out.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let a = image::open(d.path().join("a.png")).unwrap().to_rgba8();
        let first = image::open(dir.join("frame_0000.png")).unwrap().to_rgba8();
        let last = image::open(dir.join("frame_0002.png")).unwrap().to_rgba8();
        assert!(
            first == a && last == a,
            "{method}: the ends are A and B (both the pattern)"
        );
    }
}

#[test]
fn images_of_different_sizes_need_resize() {
    let d = tmp();
    let (a, b) = (d.path().join("a.png"), d.path().join("b.png"));
    pattern(64, 48, false).save(&a).unwrap();
    pattern(128, 96, false).save(&b).unwrap();
    std::fs::write(d.path().join("a.txt"), OK3).unwrap();
    std::fs::write(d.path().join("b.txt"), "20 20\n100 20\n60 80\n").unwrap();
    let frames = d.path().join("f");
    let args = |extra: &[&str]| morph_args(d.path(), "2", &frames, extra);
    let out = bin().args(args(&[])).output().unwrap();
    assert_bad(&out, &["64x48", "128x96", "--resize"], &frames);
    let out = bin().args(args(&["--resize"])).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(frames.join("frame_0001.png").exists());
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn corrupt_and_huge_images_are_refused_with_a_message() {
    let d = tmp();
    // A valid PNG header claiming 100000 x 100000 pixels, and no pixel data.
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc32(&ihdr).to_be_bytes());
    let huge = d.path().join("huge.png");
    std::fs::write(&huge, &png).unwrap();
    let corrupt = d.path().join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let pts = d.path().join("p.txt");
    std::fs::write(&pts, OK3).unwrap();
    for (img, needle) in [(&huge, "huge.png"), (&corrupt, "corrupt.png")] {
        let out_png = d.path().join("o.png");
        let out = run(&[
            "warp",
            s(img),
            "--from",
            s(&pts),
            "--to",
            s(&pts),
            "-o",
            s(&out_png),
        ]);
        assert_bad(&out, &[needle, "cannot read image"], &out_png);
    }
}

#[test]
fn usage_errors_exit_2_and_help_explains() {
    let out = run(&["morph", "a.png"]);
    assert_eq!(out.status.code(), Some(2));
    let out = run(&[
        "morph",
        "a.png",
        "b.png",
        "--points-a",
        "a",
        "--points-b",
        "b",
        "--frames",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let help = run(&["morph", "--help"]);
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    for needle in [
        "--warp-ease",
        "--dissolve-ease",
        "cubic-bezier",
        "--at",
        "--gif",
        "--linear",
    ] {
        assert!(text.contains(needle), "help lacks {needle}");
    }
    let bad_ease = run(&[
        "morph",
        "a",
        "b",
        "--points-a",
        "a",
        "--points-b",
        "b",
        "--warp-ease",
        "fast",
    ]);
    assert_eq!(bad_ease.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad_ease.stderr).contains("unknown ease 'fast'"));
}

/// Every subcommand's --help examples fit 80 columns, so no terminal wraps a command in the
/// middle (long ones continue on the next line after a backslash).
#[test]
fn help_examples_fit_eighty_columns() {
    for cmd in [
        "morph", "warp", "diff", "overlay", "grid", "deform", "tween", "align",
    ] {
        let out = run(&[cmd, "--help"]);
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        let Some(at) = text.find("Example") else {
            continue;
        };
        for line in text[at..].lines().skip(1) {
            assert!(line.chars().count() <= 80, "{cmd}: {line}");
        }
    }
}

/// With --no-border the ends are the inputs wherever the mesh covers, transparent elsewhere
/// (as --help says).
#[test]
fn without_border_points_the_ends_are_the_inputs_where_the_mesh_covers() {
    let d = tmp();
    let (a, b) = (d.path().join("a.png"), d.path().join("b.png"));
    let (ia, ib) = (pattern(64, 48, false), crate::common::pattern(64, 48, true));
    ia.save(&a).unwrap();
    ib.save(&b).unwrap();
    std::fs::write(d.path().join("a.txt"), "10 10\n50 8\n30 40\n55 40\n").unwrap();
    std::fs::write(d.path().join("b.txt"), "12 9\n48 10\n28 38\n57 42\n").unwrap();
    let frames = d.path().join("f");
    let out = bin()
        .args(morph_args(d.path(), "5", &frames, &["--no-border"]))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (k, want) in [(0, &ia), (4, &ib)] {
        let got = image::open(frames.join(format!("frame_{k:04}.png")))
            .unwrap()
            .to_rgba8();
        let (mut covered, mut bare) = (0, 0);
        for (g, w) in got.pixels().zip(want.pixels()) {
            if g[3] == 0 {
                bare += 1;
            } else {
                assert_eq!(g, w, "frame {k}: a covered pixel differs from the input");
                covered += 1;
            }
        }
        assert!(
            covered > 500 && bare > 500,
            "frame {k}: {covered} covered, {bare} bare"
        );
    }
}

/// README's code fences are balanced (so no command line renders as a heading) and every
/// command in them names a real subcommand.
#[test]
fn readme_fences_are_balanced_and_name_real_subcommands() {
    let text = std::fs::read_to_string(crate::common::root().join("README.md")).unwrap();
    let subs = [
        "morph",
        "warp",
        "diff",
        "overlay",
        "grid",
        "deform",
        "rubber",
        "simulate",
        "flow",
        "suggest",
        "tween",
        "align",
        "animate",
        "graph",
        "check",
        "encode",
        "demo",
        "completions",
        "man",
        "edit",
    ];
    let mut inside = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
            continue;
        }
        if !inside {
            assert!(
                !line.starts_with("# warpmorph ") && !line.starts_with("warpmorph "),
                "README.md:{}: a command outside a code fence: {line}",
                n + 1
            );
            continue;
        }
        let cmd = line
            .strip_prefix("warpmorph ")
            .or_else(|| line.strip_prefix("cargo run --release -- "));
        if let Some(rest) = cmd {
            let sub = rest.split_whitespace().next().unwrap_or("");
            assert!(
                subs.contains(&sub),
                "README.md:{}: unknown subcommand {sub}",
                n + 1
            );
        }
    }
    assert!(!inside, "README.md ends inside a code fence");
}
