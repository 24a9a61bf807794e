//! Robustness as a user and a QA engineer meet it: where outputs go (devices, links, FIFOs,
//! standard streams, permissions, signals), the reproducers of `tests/data/repro/` (each must
//! end with exit 0 or 2 in bounded time and memory, and with the behaviour named here), and the
//! one-line messages for bad input.

use crate::cli::{assert_bad, run, s, tmp};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_warpmorph"))
}

/// A file of `tests/data/repro/`.
fn repro(name: &str) -> PathBuf {
    crate::common::root().join("tests/data/repro").join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs the binary under a 3 GB address-space limit (`prlimit`, from util-linux; required when
/// `WARPMORPH_REQUIRE_TOOLS` is set, as CI does) and a wall-clock bound, in `dir`. Panics when it
/// overruns (a hang), panics, aborts or exits with anything but 0 or 2.
pub(crate) fn run_bounded(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let have_prlimit = Path::new("/usr/bin/prlimit").exists();
    assert!(
        have_prlimit || std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_none(),
        "prlimit (util-linux) is missing: the memory-limited runs need it"
    );
    let mut cmd = if have_prlimit {
        let mut c = Command::new("/usr/bin/prlimit");
        c.arg("--as=3000000000")
            .arg(env!("CARGO_BIN_EXE_warpmorph"));
        c
    } else {
        bin()
    };
    let mut child = cmd
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain both pipes while waiting, so a chatty run cannot block on a full pipe.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_t = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out_pipe.read_to_end(&mut v);
        v
    });
    let err_t = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = err_pipe.read_to_end(&mut v);
        v
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("warpmorph {args:?} still ran after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let o = Output {
        status,
        stdout: out_t.join().unwrap(),
        stderr: err_t.join().unwrap(),
    };
    let err = stderr(&o);
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "warpmorph {args:?}: {err}"
    );
    assert!(
        matches!(o.status.code(), Some(0 | 2)),
        "warpmorph {args:?} ended with {:?}: {err}",
        o.status
    );
    o
}

/// The reference warp of the a64 reproducer, written to a regular file.
fn reference_warp(d: &Path) -> Vec<u8> {
    let out = d.join("reference.png");
    let r = run(&refs(&warp_args(s(&out))));
    assert!(r.status.success(), "{}", stderr(&r));
    std::fs::read(out).unwrap()
}

/// `warp a64.png --from p.txt --to q.txt -o OUTPUT`.
fn warp_args(output: &str) -> Vec<String> {
    let (a, p, q) = (repro("a64.png"), repro("p.txt"), repro("q.txt"));
    ["warp", s(&a), "--from", s(&p), "--to", s(&q), "-o", output]
        .map(String::from)
        .to_vec()
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn standard_output_is_written_through_whatever_it_is() {
    let d = tmp();
    let want = reference_warp(d.path());
    // `-o -` and `-o /dev/stdout` into a pipe: the same bytes, and nothing replaced.
    for target in ["-", "/dev/stdout"] {
        let r = bin().args(warp_args(target)).output().unwrap();
        assert!(r.status.success(), "{target}: {}", stderr(&r));
        assert_eq!(r.stdout, want, "{target}");
    }
    // /dev/stdout when it is a regular file: the file gets the image.
    let file = d.path().join("redirected.png");
    let r = bin()
        .args(warp_args("/dev/stdout"))
        .stdout(std::fs::File::create(&file).unwrap())
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(std::fs::read(&file).unwrap(), want);
    // A device that fails on write: one line, exit 2, and the device is still a device.
    let r = bin().args(warp_args("/dev/full")).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("/dev/full: cannot write: no space left"),
        "{}",
        stderr(&r)
    );
    assert_eq!(stderr(&r).lines().count(), 1);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/full")
        .unwrap()
        .file_type()
        .is_char_device());
    // /dev/null swallows it.
    let r = bin().args(warp_args("/dev/null")).output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
}

#[test]
fn links_are_kept_and_their_targets_replaced_whole() {
    let d = tmp();
    let want = reference_warp(d.path());
    // A link to an existing file, a relative link through a chain, a dangling link into
    // another folder: each stays a link; the file it names gets the image.
    let elsewhere = d.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::fs::write(d.path().join("target.png"), b"old").unwrap();
    std::os::unix::fs::symlink("target.png", d.path().join("link.png")).unwrap();
    std::os::unix::fs::symlink("link.png", d.path().join("chain.png")).unwrap();
    std::os::unix::fs::symlink(elsewhere.join("new.png"), d.path().join("dangling.png")).unwrap();
    for (link, target) in [
        ("link.png", d.path().join("target.png")),
        ("chain.png", d.path().join("target.png")),
        ("dangling.png", elsewhere.join("new.png")),
    ] {
        let l = d.path().join(link);
        let r = run(&refs(&warp_args(s(&l))));
        assert!(r.status.success(), "{link}: {}", stderr(&r));
        assert!(
            std::fs::symlink_metadata(&l)
                .unwrap()
                .file_type()
                .is_symlink(),
            "{link}"
        );
        assert_eq!(std::fs::read(&target).unwrap(), want, "{link}");
    }
    // No temporary file is left in either folder.
    for dir in [d.path(), elsewhere.as_path()] {
        for e in std::fs::read_dir(dir).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(
                !n.starts_with(".warpmorph"),
                "{n} left in {}",
                dir.display()
            );
        }
    }
}

#[test]
fn a_fifo_is_written_into_and_stays_a_fifo() {
    let d = tmp();
    let want = reference_warp(d.path());
    let fifo = d.path().join("pipe.png");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    // The reader opens the FIFO once and reads to its end: the writer must not open and close
    // it early (that would end the reader's input), nor replace it.
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut v = Vec::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_end(&mut v)
                .unwrap();
            v
        })
    };
    let r = run_bounded(
        d.path(),
        &refs(&warp_args(s(&fifo))),
        Duration::from_secs(20),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(reader.join().unwrap(), want);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
}

#[test]
fn standard_input_gives_the_image_or_a_point_file() {
    let d = tmp();
    let want = reference_warp(d.path());
    let feed = |args: Vec<String>, bytes: Vec<u8>| {
        let mut c = bin()
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        c.stdin.take().unwrap().write_all(&bytes).unwrap();
        c.wait_with_output().unwrap()
    };
    let mut args = warp_args("-");
    args[1] = "-".into();
    let r = feed(args, std::fs::read(repro("a64.png")).unwrap());
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(r.stdout, want);
    let mut args = warp_args("-");
    args[3] = "-".into();
    let r = feed(args, std::fs::read(repro("p.txt")).unwrap());
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(r.stdout, want);
    // Messages name standard input as such.
    let mut args = warp_args("-");
    args[3] = "-".into();
    let r = feed(args, b"10 10\nnot a point\n".to_vec());
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("standard input") || stderr(&r).contains("<stdin>"),
        "{}",
        stderr(&r)
    );
}

/// Runs the binary under `umask` (through the shell, which sets it for the child).
fn with_umask(mask: &str, args: &[&str]) -> Output {
    let mut line = format!("umask {mask} && exec '{}'", env!("CARGO_BIN_EXE_warpmorph"));
    for a in args {
        line.push_str(&format!(" '{a}'"));
    }
    Command::new("sh").arg("-c").arg(line).output().unwrap()
}

fn mode(p: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).unwrap().permissions().mode() & 0o777
}

#[test]
fn new_files_get_the_umask_permissions_and_old_ones_keep_theirs() {
    let d = tmp();
    let img = d.path().join("o.png");
    let grid = d.path().join("g.txt");
    let frames = d.path().join("frames");
    let gif = d.path().join("a.gif");
    let keys = ["keys/circle.svg", "keys/star.svg"].map(crate::common::sample);
    for mask in ["022", "027"] {
        for p in [&img, &grid, &gif] {
            let _ = std::fs::remove_file(p);
        }
        let _ = std::fs::remove_dir_all(&frames);
        let want = 0o666 & !u32::from_str_radix(mask, 8).unwrap();
        let r = with_umask(mask, &refs(&warp_args(s(&img))));
        assert!(r.status.success(), "{}", stderr(&r));
        let r = with_umask(
            mask,
            &[
                "grid",
                s(&repro("a64.png")),
                "--cols",
                "3",
                "--rows",
                "3",
                "-o",
                s(&grid),
            ],
        );
        assert!(r.status.success(), "{}", stderr(&r));
        let r = with_umask(
            mask,
            &[
                "tween",
                s(&keys[0]),
                s(&keys[1]),
                "--frames",
                "2",
                "--out",
                s(&frames),
                "--svg",
                "--gif",
                s(&gif),
                "-q",
            ],
        );
        assert!(r.status.success(), "{}", stderr(&r));
        for p in [
            img.clone(),
            grid.clone(),
            gif.clone(),
            frames.join("frame_0000.png"),
            frames.join("frame_0001.svg"),
        ] {
            assert_eq!(mode(&p), want, "{} under umask {mask}", p.display());
        }
    }
    // A file that exists keeps its mode when it is replaced.
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&img, std::fs::Permissions::from_mode(0o600)).unwrap();
    let r = with_umask("022", &refs(&warp_args(s(&img))));
    assert!(r.status.success());
    assert_eq!(mode(&img), 0o600);
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(".warpmorph"))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn interrupts_remove_temporary_files_and_exit_128_plus_the_signal() {
    let d = tmp();
    // A long run: 2000 frames of a 512² morph (minutes), stopped once its first frame exists.
    let big = d.path().join("big.png");
    crate::common::pattern(512, 512, true).save(&big).unwrap();
    let pts = d.path().join("p.txt");
    std::fs::write(&pts, "100 100\n400 120\n250 420\n").unwrap();
    let qts = d.path().join("q.txt");
    std::fs::write(&qts, "110 90\n380 140\n260 400\n").unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let out = d.path().join(format!("frames-{signal}"));
        let child = bin()
            .args([
                "morph",
                s(&big),
                s(&big),
                "--points-a",
                s(&pts),
                "--points-b",
                s(&qts),
                "--frames",
                "2000",
                "--out",
                s(&out),
                "--quiet",
            ])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while !out.join("frame_0000.png").exists() {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no frame after a minute"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        // The shell's own `kill`: no procps needed.
        let k = Command::new("sh")
            .arg("-c")
            .arg(format!("kill -{signal} {}", child.id()))
            .status()
            .unwrap();
        assert!(k.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "SIG{signal}: {}", stderr(&o));
        assert!(
            temporaries(&out).is_empty(),
            "SIG{signal} left {:?}",
            temporaries(&out)
        );
        // Every frame that is there is whole.
        for e in std::fs::read_dir(&out).unwrap() {
            let p = e.unwrap().path();
            assert!(
                image::open(&p).is_ok(),
                "{} is not a whole PNG",
                p.display()
            );
        }
    }
}

#[test]
fn slices_never_warn_about_their_siblings_frames() {
    let d = tmp();
    let out = d.path().join("f");
    let keys = ["keys/circle.svg", "keys/star.svg"].map(crate::common::sample);
    for slice in ["4..5", "0..3"] {
        let r = run(&[
            "tween",
            s(&keys[0]),
            s(&keys[1]),
            "--frames",
            "6",
            "--out",
            s(&out),
            "--slice",
            slice,
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(r.stderr.is_empty(), "slice {slice}: {}", stderr(&r));
    }
    // A shorter full run over them does warn.
    let r = run(&[
        "tween",
        s(&keys[0]),
        s(&keys[1]),
        "--frames",
        "4",
        "--out",
        s(&out),
    ]);
    assert!(
        stderr(&r).contains("2 frame file(s) numbered 4 or above"),
        "{}",
        stderr(&r)
    );
}

/// A grid file of `cols` x `rows` nodes spread evenly over [0, 63]².
fn even_grid(cols: usize, rows: usize) -> String {
    let mut t = format!("grid {cols} {rows}\n");
    for j in 0..rows {
        for i in 0..cols {
            t += &format!(
                "{} {}\n",
                i as f64 * 63.0 / (cols - 1) as f64,
                j as f64 * 63.0 / (rows - 1) as f64
            );
        }
    }
    t
}

#[test]
fn ffd_lattices_of_any_degree_to_256_work_and_larger_are_refused() {
    let d = tmp();
    let a = repro("a64.png");
    let frame = "0,0,63,0,0,63";
    // The reproducer (33 x 2, degree 32, a lattice reaching past the frame): drawn.
    let o = d.path().join("g33.png");
    let r = run_bounded(
        d.path(),
        &[
            "deform",
            s(&a),
            "--ffd",
            s(&repro("g33.txt")),
            "--frame",
            frame,
            "-o",
            s(&o),
        ],
        Duration::from_secs(60),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(image::open(&o).unwrap().width(), 64);
    // Degrees 32 and 256 at rest: an identity FFD returns the input.
    std::fs::write(d.path().join("g33.txt"), even_grid(33, 2)).unwrap();
    std::fs::write(d.path().join("g257.txt"), even_grid(257, 3)).unwrap();
    for g in [d.path().join("g33.txt"), d.path().join("g257.txt")] {
        let o = d.path().join("o.png");
        let r = run_bounded(
            d.path(),
            &[
                "deform",
                s(&a),
                "--ffd",
                s(&g),
                "--frame",
                frame,
                "-o",
                s(&o),
            ],
            Duration::from_secs(60),
        );
        assert!(r.status.success(), "{}: {}", g.display(), stderr(&r));
        let diff = run(&["diff", s(&o), s(&a)]);
        assert!(
            diff.status.success(),
            "{}: {}",
            g.display(),
            String::from_utf8_lossy(&diff.stdout)
        );
    }
    std::fs::write(d.path().join("g258.txt"), even_grid(258, 2)).unwrap();
    let o = d.path().join("refused.png");
    let r = run(&[
        "deform",
        s(&a),
        "--ffd",
        s(&d.path().join("g258.txt")),
        "--frame",
        frame,
        "-o",
        s(&o),
    ]);
    assert_bad(&r, &["g258.txt", "258x2", "1 to 256"], &o);
}

#[test]
fn canvases_beyond_the_pixel_limit_are_refused_before_drawing() {
    let d = tmp();
    let o = d.path().join("o.png");
    let r = run(&[
        "deform",
        s(&repro("widecanvas.svg")),
        "--pull",
        "5,5",
        "--by",
        "1,1",
        "--range",
        "2",
        "--power",
        "1",
        "-o",
        s(&o),
    ]);
    assert_bad(
        &r,
        &[
            "widecanvas.svg",
            "over the limit of 268435456 pixels",
            "--max-pixels",
        ],
        &o,
    );
    let f = d.path().join("f");
    let r = run(&[
        "tween",
        s(&repro("hugecanvas.svg")),
        s(&repro("hugecanvas.svg")),
        "--frames",
        "3",
        "--out",
        s(&f),
    ]);
    assert_bad(
        &r,
        &["hugecanvas.svg", "100000 x 100000"],
        &f.join("frame_0000.png"),
    );
    let r = run(&[
        "align",
        s(&repro("hugecanvas.svg")),
        s(&repro("hugecanvas.svg")),
        "-o",
        s(&f),
    ]);
    assert_bad(
        &r,
        &["hugecanvas.svg", "over the limit"],
        &f.join("pair.png"),
    );
    // The limit is the user's: raised, the canvas is read, and memory that cannot be had is an
    // error, not an abort.
    let r = run_bounded(
        d.path(),
        &[
            "tween",
            s(&repro("hugecanvas.svg")),
            s(&repro("hugecanvas.svg")),
            "--frames",
            "3",
            "--out",
            s(&f),
            "--max-pixels",
            "20000000000",
        ],
        Duration::from_secs(60),
    );
    assert_bad(&r, &["hugecanvas.svg", "memory"], &f.join("frame_0000.png"));
    // Lowered, a small canvas is refused too.
    let r = run(&[
        "tween",
        s(&repro("key64.svg")),
        s(&repro("key64.svg")),
        "--frames",
        "2",
        "--out",
        s(&f),
        "--max-pixels",
        "4000",
    ]);
    assert_bad(
        &r,
        &["key64.svg", "64 x 64", "4096 pixels", "4000"],
        &f.join("frame_0000.png"),
    );
}

#[test]
fn geometry_far_off_the_canvas_is_culled_or_refused() {
    let d = tmp();
    // A rect at y = -2e9 (tiny-skia and resvg panic on it): culled, every frame written.
    let f = d.path().join("f");
    let r = run_bounded(
        d.path(),
        &[
            "tween",
            s(&repro("tinyskia_panic.svg")),
            s(&repro("tinyskia_panic.svg")),
            "--frames",
            "3",
            "--out",
            s(&f),
            "-q",
        ],
        Duration::from_secs(30),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    // The rect covers the whole 4 x 4 canvas: every pixel opaque black, as drawn exactly.
    for k in 0..3 {
        let img = image::open(f.join(format!("frame_{k:04}.png")))
            .unwrap()
            .to_rgba8();
        assert_eq!(img.dimensions(), (4, 4));
        assert!(
            img.pixels().all(|p| p.0 == [0, 0, 0, 255]),
            "frame {k}: {:?}",
            img.pixels().next()
        );
    }
    // Vertices at 1e9..1e38 pulled: the subdivision budget is reached, and said so.
    let o = d.path().join("o.png");
    let r = run_bounded(
        d.path(),
        &[
            "deform",
            s(&repro("hugecoord.svg")),
            "--pull",
            "32,32",
            "--by",
            "3,3",
            "-o",
            s(&o),
        ],
        Duration::from_secs(30),
    );
    assert_bad(&r, &["hugecoord.svg", "4194304 vertices"], &o);
}

#[test]
fn frame_counts_beyond_a_run_are_sliced_never_allocated() {
    let d = tmp();
    let (a, p) = (repro("a64.png"), repro("p.txt"));
    let f = d.path().join("f");
    let base = [
        "morph",
        s(&a),
        s(&a),
        "--points-a",
        s(&p),
        "--points-b",
        s(&p),
        "--frames",
        "4000000000",
        "--out",
        s(&f),
        "-q",
    ];
    let r = run_bounded(d.path(), &base, Duration::from_secs(20));
    assert_bad(
        &r,
        &["4000000000 frames", "slices"],
        &f.join("frame_0000000000.png"),
    );
    let mut args = base.to_vec();
    args.extend(["--slice", "3999999998..3999999999"]);
    let r = run_bounded(d.path(), &args, Duration::from_secs(20));
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(f.join("frame_3999999999.png").exists());
    // The last frame of a morph of an image with itself is the image.
    let diff = run(&["diff", s(&f.join("frame_3999999999.png")), s(&a)]);
    assert!(diff.status.success());
    let k = repro("key64.svg");
    let t = d.path().join("t");
    let keys = [
        "tween",
        s(&k),
        s(&k),
        "--keys",
        "0,4000000000",
        "--out",
        s(&t),
        "-q",
    ];
    let r = run_bounded(d.path(), &keys, Duration::from_secs(20));
    assert_bad(
        &r,
        &["4000000001 frames", "slices"],
        &t.join("frame_0000000000.png"),
    );
    let mut args = keys.to_vec();
    args.extend(["--slice", "0..1"]);
    let r = run_bounded(d.path(), &args, Duration::from_secs(20));
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(t.join("frame_0000000001.png").exists());
}

#[test]
fn far_grid_nodes_take_milliseconds_not_seconds() {
    let d = tmp();
    let a = repro("a64.png");
    let g = repro("grid3x3_64.txt");
    // Bounded to a few seconds on any machine (22 s before the rasteriser clipped to the image).
    for moved in [
        "grid_far_node.txt",
        "01200_timeout.txt",
        "01554_timeout.txt",
    ] {
        let o = d.path().join("o.png");
        let r = run_bounded(
            d.path(),
            &[
                "warp",
                s(&a),
                "--from-grid",
                s(&g),
                "--to-grid",
                s(&repro(moved)),
                "-o",
                s(&o),
            ],
            Duration::from_secs(5),
        );
        if r.status.success() {
            assert!(image::open(&o).is_ok());
        }
        let r = run_bounded(
            d.path(),
            &[
                "deform",
                s(&a),
                "--lattice",
                s(&g),
                s(&repro(moved)),
                "-o",
                s(&o),
            ],
            Duration::from_secs(5),
        );
        let _ = r;
    }
}

#[test]
fn every_fuzz_reproducer_ends_with_exit_0_or_2_in_bounded_time() {
    let d = tmp();
    let names: Vec<String> = std::fs::read_dir(repro(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('0'))
        .collect();
    assert!(names.len() >= 12, "{names:?}");
    let (a, g, key) = (
        repro("a64.png"),
        repro("grid3x3_64.txt"),
        repro("key64.svg"),
    );
    for n in &names {
        let f = repro(n);
        let o = d.path().join("o.png");
        let limit = Duration::from_secs(20);
        if n.ends_with(".svg") {
            run_bounded(
                d.path(),
                &[
                    "deform",
                    s(&f),
                    "--pull",
                    "32,32",
                    "--by",
                    "3,-4",
                    "-o",
                    s(&o),
                ],
                limit,
            );
            run_bounded(
                d.path(),
                &[
                    "tween",
                    s(&key),
                    s(&f),
                    "--frames",
                    "3",
                    "--out",
                    s(&d.path().join(n)),
                    "-q",
                ],
                limit,
            );
            run_bounded(
                d.path(),
                &[
                    "align",
                    s(&key),
                    s(&f),
                    "-o",
                    s(&d.path().join(format!("al-{n}"))),
                ],
                limit,
            );
        } else {
            run_bounded(
                d.path(),
                &[
                    "warp",
                    s(&a),
                    "--from-grid",
                    s(&g),
                    "--to-grid",
                    s(&f),
                    "-o",
                    s(&o),
                ],
                limit,
            );
            run_bounded(
                d.path(),
                &["deform", s(&a), "--lattice", s(&g), s(&f), "-o", s(&o)],
                limit,
            );
        }
    }
}

#[test]
fn exif_orientation_is_applied() {
    let d = tmp();
    let o = d.path().join("g.txt");
    let r = run(&[
        "grid",
        s(&repro("exif6.jpg")),
        "--cols",
        "2",
        "--rows",
        "2",
        "-o",
        s(&o),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    // Orientation 6 turns the stored landscape picture into a portrait one: the last node is at
    // (w - 1, h - 1) of the turned picture, so its y exceeds its x.
    let text = std::fs::read_to_string(&o).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(last[1] > last[0], "{text}");
}

// ----- messages -----------------------------------------------------------------------------

#[test]
fn read_failures_say_what_once() {
    let d = tmp();
    let o = d.path().join("o.png");
    let a = repro("a64.png");
    let q = repro("q.txt");
    std::fs::write(d.path().join("latin1.txt"), b"10 10\n\xe9t\xe9 20\n").unwrap();
    for (from, needle) in [
        (
            d.path().join("missing.txt"),
            "missing.txt: cannot read: no such file",
        ),
        (d.path().to_path_buf(), "cannot read: it is a directory"),
        (d.path().join("latin1.txt"), "not UTF-8"),
    ] {
        let r = run(&[
            "warp",
            s(&a),
            "--from",
            s(&from),
            "--to",
            s(&q),
            "-o",
            s(&o),
        ]);
        assert_bad(&r, &[needle], &o);
        let err = stderr(&r);
        assert!(!err.contains("os error"), "{err}");
        // The reason comes once.
        let reason = needle.rsplit(": ").next().unwrap();
        assert_eq!(err.matches(reason).count(), 1, "{err}");
    }
    let r = run(&[
        "tween",
        s(&d.path().join("none.svg")),
        s(&repro("key64.svg")),
        "--out",
        s(&d.path().join("f")),
    ]);
    assert_bad(&r, &["none.svg", "no such file"], &d.path().join("f"));
}

#[test]
fn offending_text_is_echoed_short() {
    let d = tmp();
    let o = d.path().join("o.png");
    let a = repro("a64.png");
    let q = repro("q.txt");
    // A 10 MB line, and a 309-digit number.
    let long = format!("1 {}\n", "9".repeat(10_000_000));
    std::fs::write(d.path().join("long.txt"), long).unwrap();
    std::fs::write(
        d.path().join("wide.txt"),
        format!("{} 1\n2 2\n3 1\n4 4\n", "9".repeat(309)),
    )
    .unwrap();
    for (f, needle) in [("long.txt", "long.txt:1"), ("wide.txt", "wide.txt:1")] {
        let r = run(&[
            "warp",
            s(&a),
            "--from",
            s(&d.path().join(f)),
            "--to",
            s(&q),
            "-o",
            s(&o),
        ]);
        assert_bad(&r, &[needle], &o);
        assert!(
            r.stderr.len() < 300,
            "{} bytes: {}",
            r.stderr.len(),
            stderr(&r)
        );
    }
}

#[test]
fn tiny_values_and_huge_smoothing_work() {
    let d = tmp();
    let o = d.path().join("o.png");
    let a = repro("a64.png");
    // 1e-45 is a finite coordinate (next to 0): taken as it is.
    std::fs::write(d.path().join("t.txt"), "20 1e-45\n30 30\n40 10\n").unwrap();
    let t = d.path().join("t.txt");
    let r = run(&["warp", s(&a), "--from", s(&t), "--to", s(&t), "-o", s(&o)]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(run(&["diff", s(&o), s(&a)]).status.success());
    // Infinite smoothing is the least-squares affine map, not "collinear".
    let r = run(&[
        "warp",
        s(&a),
        "--from",
        s(&repro("p.txt")),
        "--to",
        s(&repro("q.txt")),
        "--method",
        "tps",
        "--smooth",
        "1e300",
        "-o",
        s(&o),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
}

#[test]
fn motion_paths_and_svg_paths_report_the_parse_error_and_where() {
    let d = tmp();
    let k = repro("key64.svg");
    let f = d.path().join("f");
    for (path, needles) in [
        ("M 10 garbage", &["cannot be read", "character 6"][..]),
        ("M 10 10 L NaN 3", &["cannot be read", "character 11"][..]),
        (
            "M 10 10 L 1e300 3",
            &["1e300 is too large", "character 11"][..],
        ),
        (
            "M 10 10 L 1e20 3",
            &["1e20 is too large", "character 11"][..],
        ),
        (
            "M 900000000 0 l 900000000 0",
            &["goes to (1.8e9, 0e0), beyond ±1e9"][..],
        ),
        (
            "M 10 10 A 1e29 30 45 1 0 50 40",
            &["arc radius of 1e29", "character 11"][..],
        ),
        ("M 10 10 L 10 10", &["has no length"][..]),
    ] {
        let r = run(&[
            "tween",
            s(&k),
            s(&k),
            "--frames",
            "3",
            "--out",
            s(&f),
            "--path",
            path,
        ]);
        assert_bad(&r, needles, &f);
    }
    let r = run(&[
        "tween",
        s(&repro("s_nanpath.svg")),
        s(&repro("s_nanpath.svg")),
        "--frames",
        "2",
        "--out",
        s(&f),
    ]);
    assert_bad(
        &r,
        &["s_nanpath.svg:1:", "path data", "<path id=\"p\">"],
        &f,
    );
}

#[test]
fn output_folders_image_limits_and_corrupt_files_are_named_plainly() {
    let d = tmp();
    let a = repro("a64.png");
    let p = repro("p.txt");
    let file = d.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let r = run(&[
        "morph",
        s(&a),
        s(&a),
        "--points-a",
        s(&p),
        "--points-b",
        s(&p),
        "--frames",
        "2",
        "--out",
        s(&file),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("a-file: cannot write: it exists and is not a folder"),
        "{}",
        stderr(&r)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    // The limit in the message, and a PNG whose IDAT is damaged: no debug dump.
    let o = d.path().join("o.png");
    let r = run(&[
        "warp",
        s(&a),
        "--from",
        s(&p),
        "--to",
        s(&p),
        "-o",
        s(&o),
        "--max-pixels",
        "100",
    ]);
    assert_bad(
        &r,
        &["64x64 = 4096 pixels", "limit of 100 pixels", "--max-pixels"],
        &o,
    );
    let mut png = std::fs::read(&a).unwrap();
    let idat = png.windows(4).position(|w| w == b"IDAT").unwrap();
    for b in &mut png[idat + 4..idat + 12] {
        *b ^= 0x5a;
    }
    std::fs::write(d.path().join("bad.png"), &png).unwrap();
    let r = run(&[
        "warp",
        s(&d.path().join("bad.png")),
        "--from",
        s(&p),
        "--to",
        s(&p),
        "-o",
        s(&o),
    ]);
    assert_bad(&r, &["bad.png", "cannot read image"], &o);
    let err = stderr(&r);
    assert!(!err.contains('{') && !err.contains("ChunkType"), "{err}");
}

#[test]
fn a_25000_squared_grey_png_is_refused_from_its_header() {
    // 625 million pixels claimed by a few bytes: the count is of pixels (RGBA buffers), not of
    // the grey bytes the file would decode to.
    let d = tmp();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(25_000u32.to_be_bytes());
    ihdr.extend(25_000u32.to_be_bytes());
    ihdr.extend([8, 0, 0, 0, 0]);
    let crc = crc32fast_like(&ihdr);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc.to_be_bytes());
    // The start of a pixel stream, so the decoder reaches the image data.
    let mut idat = b"IDAT".to_vec();
    idat.extend([0x78, 0x9c, 0x63, 0x00, 0x00]);
    png.extend(5u32.to_be_bytes());
    png.extend(&idat);
    png.extend(crc32fast_like(&idat).to_be_bytes());
    let f = d.path().join("grey.png");
    std::fs::write(&f, &png).unwrap();
    let p = repro("p.txt");
    let out = d.path().join("o.png");
    let r = run(&["warp", s(&f), "--from", s(&p), "--to", s(&p), "-o", s(&out)]);
    assert_bad(&r, &["25000x25000 = 625000000 pixels", "268435456"], &out);
    // Raised past what memory allows (3 GB address space): an error, not an abort.
    let r = run_bounded(
        d.path(),
        &[
            "warp",
            s(&f),
            "--from",
            s(&p),
            "--to",
            s(&p),
            "-o",
            s(&out),
            "--max-pixels",
            "1000000000",
        ],
        Duration::from_secs(30),
    );
    assert_eq!(r.status.code(), Some(2));
}

fn crc32fast_like(bytes: &[u8]) -> u32 {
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
fn a_byte_order_mark_is_accepted_and_never_echoed() {
    let d = tmp();
    let a = repro("a64.png");
    let o = d.path().join("o.png");
    std::fs::write(d.path().join("bom.txt"), "\u{feff}10 10\n20 30\n40 10\n").unwrap();
    let b = d.path().join("bom.txt");
    let r = run(&["warp", s(&a), "--from", s(&b), "--to", s(&b), "-o", s(&o)]);
    assert!(r.status.success(), "{}", stderr(&r));
    std::fs::write(d.path().join("bad.txt"), "\u{feff}10 10 x\n").unwrap();
    let r = run(&[
        "warp",
        s(&a),
        "--from",
        s(&d.path().join("bad.txt")),
        "--to",
        s(&b),
        "-o",
        s(&d.path().join("n.png")),
    ]);
    assert_bad(&r, &["bad.txt:1", "'10 10 x'"], &d.path().join("n.png"));
    assert!(!stderr(&r).contains('\u{feff}'));
}

#[test]
fn empty_point_files_are_refused_by_every_command() {
    let d = tmp();
    let a = repro("a64.png");
    let o = d.path().join("o.png");
    std::fs::write(d.path().join("empty.txt"), "").unwrap();
    std::fs::write(d.path().join("comments.txt"), "# nothing\n\n   # here\n").unwrap();
    for f in [
        d.path().join("empty.txt"),
        d.path().join("comments.txt"),
        PathBuf::from("/dev/null"),
    ] {
        let name = f.file_name().unwrap().to_str().unwrap().to_string();
        let msg = format!("{name} has no points");
        let r = run(&["warp", s(&a), "--from", s(&f), "--to", s(&f), "-o", s(&o)]);
        assert_bad(&r, &[&msg], &o);
        let r = run(&[
            "morph",
            s(&a),
            s(&a),
            "--points-a",
            s(&f),
            "--points-b",
            s(&f),
            "--at",
            "0.5",
            "-o",
            s(&o),
        ]);
        assert_bad(&r, &[&msg], &o);
        let r = run(&["overlay", s(&a), "--points", s(&f), "-o", s(&o)]);
        assert_bad(&r, &[&msg], &o);
    }
}

#[test]
fn options_that_do_nothing_are_warned_of() {
    let d = tmp();
    let a = repro("a64.png");
    let (p, q) = (repro("p.txt"), repro("q.txt"));
    let o = d.path().join("o.png");
    let warp = |extra: &[&str]| {
        let mut args = vec!["warp", s(&a), "--from", s(&p), "--to", s(&q), "-o", s(&o)];
        args.extend(extra);
        run(&args)
    };
    for (extra, needle) in [
        (
            &["--method", "mls-rigid", "--smooth", "3"][..],
            "--smooth applies to --method tps only",
        ),
        (
            &["--method", "tps", "--alpha", "2"][..],
            "--alpha applies to the mls methods only",
        ),
        (
            &["--grid-step", "3"][..],
            "--grid-step applies to --method tps, mls and lines",
        ),
        (
            &["--line-b", "1.5"][..],
            "--line-a, --line-b and --line-p apply to --method lines only",
        ),
    ] {
        let r = warp(extra);
        assert!(r.status.success(), "{}", stderr(&r));
        let err = stderr(&r);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("warning") && err.contains(needle), "{err}");
    }
    let deform = |extra: &[&str]| {
        let mut args = vec!["deform", s(&a), "-o", s(&o)];
        args.extend(extra);
        run(&args)
    };
    for (extra, needle) in [
        (
            &["--pull", "32,32", "--by", "3,3", "--background", "#ff0000"][..],
            "--background applies to SVG input",
        ),
        (
            &["--pull", "32,32", "--by", "3,3", "--tolerance", "0.5"][..],
            "--tolerance applies to SVG input",
        ),
        (
            &["--pull", "300,32", "--by", "3,3"][..],
            "--pull (300, 32) lies outside the image",
        ),
    ] {
        let r = deform(extra);
        assert!(r.status.success(), "{}", stderr(&r));
        let err = stderr(&r);
        assert!(err.contains("warning") && err.contains(needle), "{err}");
    }
    // -o without --at: a morph of one image needs its time.
    let r = run(&[
        "morph",
        s(&a),
        s(&a),
        "--points-a",
        s(&p),
        "--points-b",
        s(&q),
        "-o",
        s(&o),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("--at"), "{}", stderr(&r));
}

#[test]
fn negative_values_are_taken_as_values() {
    let d = tmp();
    let a = repro("a64.png");
    let (p, q) = (repro("p.txt"), repro("q.txt"));
    let o = d.path().join("o.png");
    let r = run(&[
        "morph",
        s(&a),
        s(&a),
        "--points-a",
        s(&p),
        "--points-b",
        s(&q),
        "--at",
        "-0.5",
        "-o",
        s(&o),
    ]);
    assert_bad(&r, &["--at -0.5", "[0, 1]"], &o);
    let r = run(&[
        "deform",
        s(&a),
        "--pull",
        "-3,32",
        "--by",
        "-3,-4",
        "-o",
        s(&o),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("outside the image"));
    let r = run(&[
        "deform",
        s(&a),
        "--pull",
        "30,32",
        "--by",
        "-3,-4",
        "--range",
        "-2",
        "-o",
        s(&d.path().join("n.png")),
    ]);
    assert_bad(
        &r,
        &["range must be 0 or more", "-2"],
        &d.path().join("n.png"),
    );
    let k = repro("key64.svg");
    let f = d.path().join("f");
    let r = run(&["tween", s(&k), s(&k), "--max-segment", "-3", "--out", s(&f)]);
    assert_bad(&r, &["-3", "positive"], &f);
    let r = run(&[
        "tween",
        s(&k),
        s(&k),
        "--fps",
        "-3",
        "--gif",
        s(&d.path().join("a.gif")),
        "--out",
        s(&f),
    ]);
    assert_bad(&r, &["-3", "positive"], &f);
}

/// Outputs are what their names say: an image deformed to `.svg` is refused (nothing written),
/// an SVG deformed to `.jpg` is rendered as JPEG, a morph frame `-o x.jpg` is JPEG bytes.
#[test]
fn outputs_are_of_the_kind_their_extension_names() {
    let d = tmp();
    let snake = crate::common::sample("snake.svg");
    let astro = crate::common::sample("astronaut.png");
    let svg_out = d.path().join("d.svg");
    let r = run(&[
        "deform",
        s(&astro),
        "--pull",
        "200,200",
        "--by",
        "10,0",
        "-o",
        s(&svg_out),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("only an SVG drawing can be written as SVG"),
        "{}",
        stderr(&r)
    );
    assert!(!svg_out.exists());
    let jpg = d.path().join("d.jpg");
    let r = run(&[
        "deform",
        s(&snake),
        "--pull",
        "415,98",
        "--by",
        "0,-40",
        "-o",
        s(&jpg),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let bytes = std::fs::read(&jpg).unwrap();
    assert_eq!(&bytes[..3], &[0xff, 0xd8, 0xff], "JPEG magic");
    assert_eq!(
        image::guess_format(&bytes).unwrap(),
        image::ImageFormat::Jpeg
    );
}

/// `--resize` scales B in premultiplied alpha: halo.png beside halo32.png shows no green fringe
/// (the transparent pixels' hidden green lends nothing to the opaque ones).
#[test]
fn resize_leaves_no_fringe_from_hidden_colour() {
    let d = tmp();
    let out = d.path().join("mid.png");
    let pts = d.path().join("p.txt");
    std::fs::write(&pts, "10 10\n50 12\n30 50\n").unwrap();
    let pts32 = d.path().join("q.txt");
    std::fs::write(&pts32, "5 5\n25 6\n15 25\n").unwrap();
    let r = run(&[
        "morph",
        s(&repro("halo.png")),
        s(&repro("halo32.png")),
        "--points-a",
        s(&pts),
        "--points-b",
        s(&pts32),
        "--resize",
        "--at",
        "1",
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let img = image::open(&out).unwrap().to_rgba8();
    let src = image::open(repro("halo32.png")).unwrap().to_rgba8();
    // Whatever colour B's visible pixels have, the scaled ones have no more green than the
    // greenest of them.
    let max_green = src
        .pixels()
        .filter(|p| p[3] > 0)
        .map(|p| p[1])
        .max()
        .unwrap_or(0);
    for p in img.pixels().filter(|p| p[3] > 16) {
        assert!(
            p[1] <= max_green.saturating_add(2),
            "{p:?} greener than B's {max_green}"
        );
    }
}
