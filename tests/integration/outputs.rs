//! Animated outputs (APNG, video, GIF, contact sheet), `encode`, multi-key morphs, `demo`,
//! completions and the man page, as a user runs them.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::{pattern, sample, write_points};
use image::{AnimationDecoder, RgbaImage};
use std::path::{Path, PathBuf};
use std::process::Command;
use warpmorph_core::geom::Point;

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn run_owned(args: &[String]) -> std::process::Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&a)
}

/// The sample morph's arguments (`--frames n`) with `extra`.
fn sample_morph(n: usize, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "morph",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "--points-a",
        s(&sample("astronaut.txt")),
        "--points-b",
        s(&sample("cat.txt")),
        "-q",
        "--frames",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    v.push(n.to_string());
    v.extend(extra.iter().map(|x| x.to_string()));
    v
}

/// A small morph of two patterns `w` x `h` (four points moved), frames into `dir/f`.
fn small_morph(dir: &Path, w: u32, h: u32, n: usize, extra: &[&str]) -> std::process::Output {
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    pattern(w, h, false).save(&a).unwrap();
    let mut pb = pattern(w, h, false);
    image::imageops::flip_horizontal_in_place(&mut pb);
    pb.save(&b).unwrap();
    let (fw, fh) = (w as f64, h as f64);
    let pa = [(0.3, 0.3), (0.7, 0.3), (0.5, 0.7), (0.4, 0.5)];
    let pts = |d: f64| -> Vec<Point> {
        pa.iter()
            .map(|&(x, y)| Point::new(fw * x + d, fh * y))
            .collect()
    };
    write_points(&dir.join("a.txt"), &pts(0.0));
    write_points(&dir.join("b.txt"), &pts(3.0));
    let mut args: Vec<String> = vec![
        "morph".into(),
        s(&a).into(),
        s(&b).into(),
        "--points-a".into(),
        s(&dir.join("a.txt")).into(),
        "--points-b".into(),
        s(&dir.join("b.txt")).into(),
        "--frames".into(),
        n.to_string(),
        "--out".into(),
        s(&dir.join("f")).into(),
        "-q".into(),
    ];
    args.extend(extra.iter().map(|x| x.to_string()));
    run_owned(&args)
}

fn frame(dir: &Path, k: usize) -> RgbaImage {
    image::open(dir.join(format!("frame_{k:04}.png")))
        .unwrap()
        .to_rgba8()
}

fn apng_frames(path: &Path) -> Vec<image::Frame> {
    let dec = image::codecs::png::PngDecoder::new(std::io::BufReader::new(
        std::fs::File::open(path).unwrap(),
    ))
    .unwrap();
    assert!(dec.is_apng().unwrap(), "{} is not an APNG", path.display());
    dec.apng()
        .unwrap()
        .into_frames()
        .map(|f| f.unwrap())
        .collect()
}

#[test]
fn apng_decodes_to_the_png_frames_at_the_frame_rate() {
    let d = tmp();
    let apng = d.path().join("m.png");
    ok(&small_morph(
        d.path(),
        40,
        30,
        9,
        &["--apng", s(&apng), "--fps", "30"],
    ));
    let frames = apng_frames(&apng);
    assert_eq!(frames.len(), 9);
    for (k, f) in frames.iter().enumerate() {
        assert!(
            *f.buffer() == frame(&d.path().join("f"), k),
            "APNG frame {k} differs from frame_{k:04}.png"
        );
        let (num, den) = f.delay().numer_denom_ms();
        assert!((num as f64 / den as f64 - 1000.0 / 30.0).abs() < 1e-9);
    }
}

fn have_ffmpeg() -> bool {
    let ok = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !ok && std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_some() {
        panic!("ffmpeg is not installed (apt-get install ffmpeg): the video tests need it");
    }
    if !ok {
        eprintln!("ffmpeg is missing: video tests not run");
    }
    ok
}

/// ffprobe's `key=value` answers about the first video stream.
fn probe(path: &Path) -> std::collections::HashMap<String, String> {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,width,height,pix_fmt,color_space,color_transfer,color_primaries,codec_name:format=duration",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(path)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// Frame `k` of a video decoded to RGB by ffmpeg, cropped to `w` x `h`.
fn decoded(path: &Path, k: usize, w: u32, h: u32) -> Vec<u8> {
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(path)
        .args([
            "-vf",
            &format!("select=eq(n\\,{k}),format=rgb24,crop={w}:{h}:0:0"),
        ])
        .args(["-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .unwrap();
    assert_eq!(out.stdout.len(), (w * h * 3) as usize, "decoded frame size");
    out.stdout
}

fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let mse = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64;
    10.0 * (255.0f64 * 255.0 / mse.max(1e-12)).log10()
}

fn rgb(img: &RgbaImage) -> Vec<u8> {
    img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

#[test]
fn mp4_holds_every_frame_for_the_right_time_and_a_mid_frame_matches_its_png() {
    if !have_ffmpeg() {
        return;
    }
    let d = tmp();
    let (dir, mp4) = (d.path().join("f"), d.path().join("m.mp4"));
    let mut args = sample_morph(30, &["--out", s(&dir), "--video", s(&mp4)]);
    args.extend(["--fps".into(), "24".into()]);
    ok(&run_owned(&args));
    let p = probe(&mp4);
    assert_eq!(p["codec_name"], "h264");
    assert_eq!(p["nb_read_frames"], "30");
    assert_eq!(p["pix_fmt"], "yuv420p");
    assert_eq!(p["color_space"], "bt709");
    assert_eq!(p["color_primaries"], "bt709");
    assert_eq!(p["color_transfer"], "bt709");
    let duration: f64 = p["duration"].parse().unwrap();
    assert!((duration - 30.0 / 24.0).abs() < 0.01, "duration {duration}");
    let mid = frame(&dir, 15);
    let q = psnr(&decoded(&mp4, 15, 512, 512), &rgb(&mid));
    assert!(q >= 30.0, "mid frame PSNR {q:.1} dB");
}

#[test]
fn odd_sizes_are_padded_to_even_and_webm_is_vp9() {
    if !have_ffmpeg() {
        return;
    }
    let d = tmp();
    let (mp4, webm) = (d.path().join("m.mp4"), d.path().join("m.webm"));
    ok(&small_morph(
        d.path(),
        65,
        49,
        5,
        &["--video", s(&mp4), "--no-frames"],
    ));
    assert!(!d.path().join("f").exists(), "--no-frames wrote frames");
    let p = probe(&mp4);
    assert_eq!((p["width"].as_str(), p["height"].as_str()), ("66", "50"));
    assert_eq!(p["nb_read_frames"], "5");
    let dir = d.path().join("photo");
    ok(&run_owned(&sample_morph(
        5,
        &["--out", s(&dir), "--video", s(&webm)],
    )));
    let p = probe(&webm);
    assert_eq!(p["codec_name"], "vp9");
    assert_eq!(p["nb_read_frames"], "5");
    let q = psnr(&decoded(&webm, 2, 512, 512), &rgb(&frame(&dir, 2)));
    assert!(q >= 30.0, "webm frame PSNR {q:.1} dB");
}

#[test]
fn a_video_without_ffmpeg_is_refused_before_any_work() {
    let d = tmp();
    let dir = d.path().join("f");
    let mp4 = d.path().join("m.mp4");
    let out = Command::new(env!("CARGO_BIN_EXE_warpmorph"))
        .args(sample_morph(10, &["--out", s(&dir), "--video", s(&mp4)]))
        .env("WARPMORPH_FFMPEG", d.path().join("no-ffmpeg-here"))
        .output()
        .unwrap();
    assert_bad(&out, &["m.mp4", "ffmpeg", "install"], &mp4);
    assert!(!dir.exists(), "frames were written");
}

#[test]
fn gif_timing_is_exact_over_the_sequence_and_a_global_palette_is_one_table() {
    let d = tmp();
    let (g1, g2) = (d.path().join("frame.gif"), d.path().join("global.gif"));
    ok(&small_morph(
        d.path(),
        40,
        30,
        30,
        &["--gif", s(&g1), "--fps", "30", "--no-frames"],
    ));
    ok(&small_morph(
        d.path(),
        40,
        30,
        30,
        &[
            "--gif",
            s(&g2),
            "--fps",
            "30",
            "--gif-palette",
            "global",
            "--gif-dither",
            "--no-frames",
        ],
    ));
    for (path, global) in [(&g1, false), (&g2, true)] {
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
        if global {
            assert!(dec.global_palette().is_some_and(|p| p.len() >= 3));
        }
        let (mut total, mut n) = (0u32, 0);
        while let Some(f) = dec.read_next_frame().unwrap() {
            assert_eq!(f.palette.is_some(), !global);
            total += f.delay as u32;
            n += 1;
        }
        assert_eq!(n, 30);
        assert_eq!(total, 100, "30 frames at 30 fps last 100 cs");
    }
}

/// PSNR of a GIF's frames against the PNG frames in `dir`, over all pixels.
fn gif_psnr(gif: &Path, dir: &Path) -> f64 {
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(gif).unwrap(),
    ))
    .unwrap();
    let frames: Vec<image::Frame> = dec.into_frames().map(|f| f.unwrap()).collect();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (k, f) in frames.iter().enumerate() {
        a.extend(rgb(f.buffer()));
        b.extend(rgb(&frame(dir, k)));
    }
    psnr(&a, &b)
}

#[test]
fn gif_of_the_sample_morph_is_no_worse_than_imagemagicks() {
    let im = Path::new("/usr/bin/convert");
    let real = im.exists()
        && Command::new(im)
            .arg("-version")
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("ImageMagick"));
    if !real {
        assert!(
            std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_none(),
            "ImageMagick is not installed (apt-get install imagemagick): the GIF comparison needs it"
        );
        eprintln!("ImageMagick is missing: GIF comparison not run");
        return;
    }
    let d = tmp();
    let (dir, ours, theirs) = (
        d.path().join("f"),
        d.path().join("ours.gif"),
        d.path().join("im.gif"),
    );
    ok(&run_owned(&sample_morph(
        12,
        &["--out", s(&dir), "--gif", s(&ours)],
    )));
    let mut frames: Vec<PathBuf> = (0..12)
        .map(|k| dir.join(format!("frame_{k:04}.png")))
        .collect();
    frames.sort();
    let out = Command::new(im)
        .args(&frames)
        .arg(&theirs)
        .output()
        .unwrap();
    assert!(out.status.success());
    let (q_ours, q_im) = (gif_psnr(&ours, &dir), gif_psnr(&theirs, &dir));
    assert!(
        q_ours >= q_im,
        "our GIF {q_ours:.2} dB, ImageMagick's {q_im:.2} dB"
    );
}

#[test]
fn sheet_shows_evenly_spaced_frames_in_their_places() {
    // Flat red to flat blue: every frame is one colour, so each tile's colour names its frame.
    let d = tmp();
    let (a, b) = (d.path().join("a.png"), d.path().join("b.png"));
    RgbaImage::from_pixel(60, 40, image::Rgba([255, 0, 0, 255]))
        .save(&a)
        .unwrap();
    RgbaImage::from_pixel(60, 40, image::Rgba([0, 0, 255, 255]))
        .save(&b)
        .unwrap();
    let pts = [
        Point::new(20.0, 20.0),
        Point::new(40.0, 20.0),
        Point::new(30.0, 30.0),
    ];
    write_points(&d.path().join("a.txt"), &pts);
    write_points(&d.path().join("b.txt"), &pts);
    let (dir, sheet) = (d.path().join("f"), d.path().join("sheet.png"));
    let args: Vec<String> = [
        "morph",
        s(&a),
        s(&b),
        "--points",
        s(&d.path().join("a.txt")),
        s(&d.path().join("b.txt")),
        "--frames",
        "21",
        "--out",
        s(&dir),
        "--sheet",
        s(&sheet),
        "--sheet-cols",
        "3",
        "--sheet-count",
        "5",
        "-q",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    ok(&run_owned(&args));
    let img = image::open(&sheet).unwrap().to_rgba8();
    // 3 columns, 2 rows of 60 x 40 tiles with a 6 px gap and a label strip of 7 + 2 px.
    assert_eq!(img.dimensions(), (6 + 3 * 66, 6 + 2 * (40 + 9 + 6)));
    for (j, k) in [0usize, 5, 10, 15, 20].iter().enumerate() {
        let (x, y) = (6 + (j as u32 % 3) * 66, 6 + (j as u32 / 3) * 55);
        let want = frame(&dir, *k).get_pixel(30, 20).0;
        assert_eq!(
            img.get_pixel(x + 30, y + 20).0,
            want,
            "tile {j} is frame {k}"
        );
        // Its label strip holds ink (the frame number), the gap beside it does not.
        let strip = (0..12).any(|dx| img.get_pixel(x + dx, y + 42).0 == [0, 0, 0, 255]);
        assert!(strip, "tile {j} has no frame number");
    }
    assert_eq!(img.get_pixel(2, 2).0, [255, 255, 255, 255]);
}

#[test]
fn slices_hold_their_frames_in_every_output_and_encode_joins_slices() {
    let d = tmp();
    let full = d.path().join("full.png");
    ok(&small_morph(d.path(), 40, 30, 12, &["--apng", s(&full)]));
    let whole = apng_frames(&full);
    // A slice's APNG holds exactly the slice's frames of the full render.
    let part = d.path().join("part.png");
    let out = small_morph(
        d.path(),
        40,
        30,
        12,
        &["--slice", "3..7", "--apng", s(&part), "--no-frames"],
    );
    ok(&out);
    let p = apng_frames(&part);
    assert_eq!(p.len(), 5);
    for (i, f) in p.iter().enumerate() {
        assert!(f.buffer() == whole[3 + i].buffer(), "slice frame {i}");
    }
    // Two slices rendered apart into one folder, joined by encode, give the full APNG.
    let joined_dir = d.path().join("f");
    std::fs::remove_dir_all(&joined_dir).unwrap();
    for slice in ["0..5", "6..11"] {
        let mut args = vec!["--slice".to_string(), slice.to_string()];
        args.push("--threads".into());
        args.push(if slice == "0..5" { "1" } else { "2" }.into());
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&small_morph(d.path(), 40, 30, 12, &a));
    }
    let joined = d.path().join("joined.png");
    ok(&run(&[
        "encode",
        s(&joined_dir),
        "--apng",
        s(&joined),
        "-q",
    ]));
    let j = apng_frames(&joined);
    assert_eq!(j.len(), 12);
    for (a, b) in j.iter().zip(&whole) {
        assert!(a.buffer() == b.buffer());
    }
    // A gap is refused, naming the missing frame; nothing is written.
    std::fs::remove_file(joined_dir.join("frame_0004.png")).unwrap();
    let again = d.path().join("again.png");
    let out = run(&["encode", s(&joined_dir), "--apng", s(&again)]);
    assert_bad(&out, &["frame 4 is missing"], &again);
}

/// Three keys: the pattern, the pattern flipped, the pattern again; their points moved apart.
fn three_keys(dir: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let mut imgs = Vec::new();
    let mut pts = Vec::new();
    for i in 0..3 {
        let mut p = pattern(48, 36, false);
        if i == 1 {
            image::imageops::flip_vertical_in_place(&mut p);
        }
        if i == 2 {
            image::imageops::invert(&mut p);
        }
        let path = dir.join(format!("k{i}.png"));
        p.save(&path).unwrap();
        imgs.push(path);
        let d = 2.0 * i as f64;
        let set = [
            Point::new(12.0 + d, 10.0),
            Point::new(36.0, 10.0 + d),
            Point::new(24.0 - d, 26.0),
            Point::new(20.0, 18.0 + d),
        ];
        let path = dir.join(format!("k{i}.txt"));
        write_points(&path, &set);
        pts.push(path);
    }
    (imgs, pts)
}

#[test]
fn multi_key_morphs_give_the_keys_exactly_at_their_frames() {
    let d = tmp();
    let (imgs, pts) = three_keys(d.path());
    let dir = d.path().join("f");
    let mut args = vec!["morph".to_string()];
    args.extend(imgs.iter().map(|p| s(p).to_string()));
    args.push("--points".into());
    args.extend(pts.iter().map(|p| s(p).to_string()));
    args.extend(
        [
            "--keys",
            "0,7,20",
            "--warp-ease",
            "smooth,linear",
            "--out",
            s(&dir),
            "-q",
        ]
        .iter()
        .map(|x| x.to_string()),
    );
    ok(&run_owned(&args));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 21);
    for (k, img) in [(0usize, &imgs[0]), (7, &imgs[1]), (20, &imgs[2])] {
        assert!(
            frame(&dir, k) == image::open(img).unwrap().to_rgba8(),
            "frame {k} is not its key"
        );
    }
    // In between, neither neighbour.
    assert!(frame(&dir, 3) != frame(&dir, 0) && frame(&dir, 3) != frame(&dir, 7));
    // Default keys: evenly spread (0, 15, 30 of 31).
    let even = d.path().join("even");
    let mut args2: Vec<String> = args[..8].to_vec();
    args2.extend(
        ["--frames", "31", "--out", s(&even), "-q"]
            .iter()
            .map(|x| x.to_string()),
    );
    ok(&run_owned(&args2));
    assert!(frame(&even, 15) == image::open(&imgs[1]).unwrap().to_rgba8());
}

#[test]
fn multi_key_errors_name_what_is_wrong() {
    let d = tmp();
    let (imgs, pts) = three_keys(d.path());
    let dir = d.path().join("f");
    let base = |extra: &[&str], points: &[&PathBuf]| {
        let mut v: Vec<String> = vec!["morph".into()];
        v.extend(imgs.iter().map(|p| s(p).to_string()));
        v.push("--points".into());
        v.extend(points.iter().map(|p| s(p).to_string()));
        v.extend(["--out".to_string(), s(&dir).to_string()]);
        v.extend(extra.iter().map(|x| x.to_string()));
        v
    };
    // A point file with another count names itself.
    std::fs::write(d.path().join("short.txt"), "1 1\n5 5\n9 1\n").unwrap();
    let short = d.path().join("short.txt");
    let out = run_owned(&base(&[], &[&pts[0], &short, &pts[2]]));
    assert_bad(&out, &["short.txt", "3 points", "4"], &dir);
    let out = run_owned(&base(&[], &[&pts[0], &pts[1]]));
    assert_bad(&out, &["3 images", "2 point files"], &dir);
    let out = run_owned(&base(&["--keys", "0,5"], &[&pts[0], &pts[1], &pts[2]]));
    assert_bad(&out, &["2 key frames", "3 keys"], &dir);
    let out = run_owned(&base(&["--keys", "0,9,5"], &[&pts[0], &pts[1], &pts[2]]));
    assert_bad(&out, &["increase"], &dir);
    let out = run_owned(&base(
        &["--warp-ease", "linear,smooth,linear"],
        &[&pts[0], &pts[1], &pts[2]],
    ));
    assert_bad(&out, &["--warp-ease", "3 eases", "2 segments"], &dir);
    let mut no_points: Vec<String> = vec!["morph".into()];
    no_points.extend(imgs.iter().map(|p| s(p).to_string()));
    no_points.extend(["--out".to_string(), s(&dir).to_string()]);
    assert_bad(&run_owned(&no_points), &["--points"], &dir);
}

#[test]
fn bad_output_flags_are_one_line_and_exit_2() {
    let d = tmp();
    let dir = d.path().join("f");
    let cases: Vec<(Vec<&str>, Vec<&str>, PathBuf)> = vec![
        (
            vec!["--no-frames"],
            vec!["--no-frames", "--gif"],
            dir.clone(),
        ),
        (
            vec!["--video", "x.avi"],
            vec!["x.avi", ".mp4"],
            PathBuf::from("x.avi"),
        ),
        (
            vec!["--sheet", "s.png", "--sheet-cols", "0"],
            vec!["--sheet-cols"],
            PathBuf::from("s.png"),
        ),
        (
            vec!["--gif", "g.gif", "--gif-palette", "octree"],
            vec!["octree"],
            PathBuf::from("g.gif"),
        ),
        (
            vec!["--apng", "/nonexistent-dir/a.png"],
            vec!["a.png"],
            PathBuf::from("/nonexistent-dir/a.png"),
        ),
    ];
    for (extra, needles, written) in cases {
        let mut e: Vec<&str> = vec!["--out", s(&dir)];
        e.extend(&extra);
        let out = run_owned(&sample_morph(10, &e));
        let written = if written.is_relative() && written != dir {
            d.path().join(written)
        } else {
            written
        };
        assert_bad(&out, &needles, &written);
        assert!(!dir.exists(), "{extra:?}: frames were written");
    }
    if have_ffmpeg() {
        let out = run_owned(&sample_morph(
            10,
            &["--out", s(&dir), "--video", "v.mp4", "--crf", "70"],
        ));
        assert_bad(&out, &["--crf 70"], &dir);
    }
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let out = run(&["encode", s(&empty), "--apng", s(&d.path().join("e.png"))]);
    assert_bad(&out, &["no frame_*.png"], &d.path().join("e.png"));
    let out = run(&["encode", s(&empty)]);
    assert_bad(&out, &["nothing to write"], &d.path().join("e.png"));
}

#[test]
fn demo_writes_what_it_says() {
    let d = tmp();
    let out_dir = d.path().join("demo");
    let out = run(&["demo", "--out", s(&out_dir)]);
    ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    let listed: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("  ")).collect();
    assert_eq!(listed.len(), 7, "{text}");
    for p in &listed {
        assert!(Path::new(p).exists(), "{p} is said but not written");
    }
    assert_eq!(
        std::fs::read_dir(out_dir.join("morph")).unwrap().count(),
        30
    );
    assert!(
        frame(&out_dir.join("morph"), 0)
            == image::open(sample("astronaut.png")).unwrap().to_rgba8()
    );
    assert!(
        frame(&out_dir.join("morph"), 29) == image::open(sample("cat.png")).unwrap().to_rgba8()
    );
    let g = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(out_dir.join("morph.gif")).unwrap(),
    ))
    .unwrap();
    assert_eq!(g.into_frames().count(), 30);
    assert!(text.contains(" s:"), "no timings: {text}");
}

#[test]
fn version_completions_and_man_page() {
    let v = run(&["--version"]);
    ok(&v);
    assert_eq!(
        String::from_utf8_lossy(&v.stdout).trim(),
        format!("warpmorph {}", env!("CARGO_PKG_VERSION"))
    );
    for (shell, needle) in [
        ("bash", "_warpmorph()"),
        ("zsh", "#compdef warpmorph"),
        ("fish", "complete -c warpmorph"),
    ] {
        let out = run(&["completions", shell]);
        ok(&out);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains(needle), "{shell}: {needle} missing");
        assert!(text.contains("sheet-cols"), "{shell}: flags missing");
    }
    let man = run(&["man"]);
    ok(&man);
    let page = String::from_utf8_lossy(&man.stdout);
    assert!(page.contains(".TH warpmorph 1"));
    assert!(page.contains("morph"));
    let d = tmp();
    ok(&run(&["man", "--dir", s(d.path())]));
    let morph_page = std::fs::read_to_string(d.path().join("warpmorph-morph.1")).unwrap();
    assert!(
        morph_page.contains("\\-\\-video"),
        "the morph page lacks --video"
    );
}
