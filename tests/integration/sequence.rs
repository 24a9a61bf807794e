//! The one sequence writer, as every frame-writing command uses it: slices equal full renders,
//! --clean, stale frames, names past 10000 frames, output paths checked before the first frame.

use crate::cli::{run, s, tmp};
use crate::common::sample;
use std::path::Path;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn morph_args<'a>(frames: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<String> {
    let f = |n: &str| s(&sample(n)).to_string();
    let mut v: Vec<String> = vec![
        "morph".into(),
        f("astronaut.png"),
        f("cat.png"),
        "--points-a".into(),
        f("astronaut.txt"),
        "--points-b".into(),
        f("cat.txt"),
        "--frames".into(),
        frames.into(),
        "--out".into(),
        out.into(),
        "--quiet".into(),
    ];
    v.extend(extra.iter().map(|x| x.to_string()));
    v
}

fn run_owned(args: &[String]) -> std::process::Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&a)
}

#[test]
fn slices_of_every_frame_command_equal_the_full_render() {
    let d = tmp();
    let (full, part) = (d.path().join("full"), d.path().join("part"));
    let keys = ["keys/circle.svg", "keys/star.svg"].map(sample);
    let lattice = ["astronaut-lattice.txt", "astronaut-lattice-moved.txt"].map(sample);
    let commands: Vec<Vec<String>> = vec![
        morph_args("7", "OUT", &[]),
        vec![
            "tween".into(),
            s(&keys[0]).into(),
            s(&keys[1]).into(),
            "--frames".into(),
            "7".into(),
            "--out".into(),
            "OUT".into(),
            "--svg".into(),
        ],
        vec![
            "deform".into(),
            s(&sample("astronaut.png")).into(),
            "--lattice".into(),
            s(&lattice[0]).into(),
            s(&lattice[1]).into(),
            "--frames".into(),
            "7".into(),
            "--out".into(),
            "OUT".into(),
        ],
        vec![
            "warp".into(),
            s(&sample("astronaut.png")).into(),
            "--from".into(),
            s(&sample("astronaut.txt")).into(),
            "--to".into(),
            s(&sample("cat.txt")).into(),
            "--frames".into(),
            "7".into(),
            "--out".into(),
            "OUT".into(),
        ],
    ];
    for cmd in commands {
        let with = |dir: &Path, extra: &[&str]| -> Vec<String> {
            let mut v: Vec<String> = cmd
                .iter()
                .map(|a| {
                    if a == "OUT" {
                        s(dir).to_string()
                    } else {
                        a.clone()
                    }
                })
                .collect();
            v.extend(extra.iter().map(|x| x.to_string()));
            v
        };
        let r = run_owned(&with(&full, &["--clean"]));
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let r = run_owned(&with(&part, &["--slice", "2..4", "--clean"]));
        assert_eq!(r.status.code(), Some(2), "--clean with --slice is refused");
        let _ = std::fs::remove_dir_all(&part);
        let r = run_owned(&with(&part, &["--slice", "2..4"]));
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let got = names(&part);
        let want_png = ["frame_0002.png", "frame_0003.png", "frame_0004.png"];
        assert!(
            want_png.iter().all(|n| got.contains(&n.to_string())),
            "{got:?}"
        );
        for n in got {
            let (a, b) = (
                std::fs::read(part.join(&n)).unwrap(),
                std::fs::read(full.join(&n)).unwrap(),
            );
            assert!(a == b, "{}: {n} differs from the full render", cmd[0]);
        }
        let r = run_owned(&with(&part, &["--slice", "5..9"]));
        assert_eq!(
            r.status.code(),
            Some(2),
            "a slice beyond the sequence is refused"
        );
        std::fs::remove_dir_all(&part).unwrap();
    }
}

#[test]
fn clean_removes_old_frames_and_stale_ones_are_warned_of() {
    let d = tmp();
    let out = d.path().join("f");
    std::fs::create_dir_all(&out).unwrap();
    for n in ["frame_0009.png", "frame_0010.svg", "notes.txt"] {
        std::fs::write(out.join(n), "x").unwrap();
    }
    let keys = ["keys/circle.svg", "keys/star.svg"].map(sample);
    let base = [
        "tween",
        s(&keys[0]),
        s(&keys[1]),
        "--frames",
        "3",
        "--out",
        s(&out),
    ];
    let r = run(&base);
    assert!(r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("2 frame file(s) numbered 3 or above"), "{err}");
    let mut args = base.to_vec();
    args.push("--clean");
    let r = run(&args);
    assert!(r.status.success() && r.stderr.is_empty());
    assert_eq!(
        names(&out),
        [
            "frame_0000.png",
            "frame_0001.png",
            "frame_0002.png",
            "notes.txt"
        ]
    );
}

#[test]
fn names_widen_past_ten_thousand_frames_and_a_huge_count_is_streamed() {
    let d = tmp();
    let out = d.path().join("f");
    let keys = ["keys/circle.svg", "keys/star.svg"].map(sample);
    let r = run(&[
        "tween",
        s(&keys[0]),
        s(&keys[1]),
        "--frames",
        "10002",
        "--slice",
        "10000..10001",
        "--out",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(names(&out), ["frame_10000.png", "frame_10001.png"]);
    // Four billion frames: the frame list is never built, so the slice is written at once.
    let out2 = d.path().join("g");
    let r = run_owned(&morph_args(
        "4000000000",
        s(&out2),
        &["--slice", "3999999999..3999999999"],
    ));
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(names(&out2), ["frame_3999999999.png"]);
    let last = image::open(out2.join("frame_3999999999.png"))
        .unwrap()
        .to_rgba8();
    assert!(last == image::open(sample("cat.png")).unwrap().to_rgba8());
}

#[test]
fn unwritable_outputs_are_found_before_any_frame_is_written() {
    let d = tmp();
    let out = d.path().join("f");
    let gif = d.path().join("missing").join("m.gif");
    let r = run_owned(&morph_args("4", s(&out), &["--gif", s(&gif)]));
    crate::cli::assert_bad(&r, &["m.gif"], &gif);
    assert!(names(&out).is_empty(), "{:?}", names(&out));
    let file = d.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let r = run_owned(&morph_args("4", s(&file), &[]));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2));
    assert!(err.contains("not a folder"), "{err}");
}

#[test]
fn a_warp_sequence_runs_from_the_input_to_the_whole_warp() {
    let d = tmp();
    let (out, one) = (d.path().join("f"), d.path().join("w.png"));
    let files = ["astronaut.png", "astronaut.txt", "cat.txt"].map(sample);
    let base = [
        "warp",
        s(&files[0]),
        "--from",
        s(&files[1]),
        "--to",
        s(&files[2]),
    ];
    let mut a = base.to_vec();
    a.extend(["--frames", "3", "--out", s(&out)]);
    assert!(run(&a).status.success());
    let mut a = base.to_vec();
    a.extend(["-o", s(&one)]);
    assert!(run(&a).status.success());
    let img = |p: &Path| image::open(p).unwrap().to_rgba8();
    assert!(img(&out.join("frame_0000.png")) == img(&sample("astronaut.png")));
    assert!(img(&out.join("frame_0002.png")) == img(&one));
}
