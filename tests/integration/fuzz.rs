//! A fuzz-style property test on stable Rust, with its own generator: mutated point files, grid
//! files, SVG documents and path data go through the library's parsers and, when they parse,
//! through the maps and renderers behind them (100 000 cases in-process); then 1 000 mutated
//! inputs go through the binary under a 3 GB address-space limit and a per-run timeout. The
//! property: no panic, no abort, bounded time; in the binary, exit 0 or 2 only.
//!
//! A failing case is written to `tests/output/fuzz/` and named in the panic, so it can be turned
//! into a reproducer. `WARPMORPH_FUZZ_SCALE=N` runs N times as many cases (for a long local run).

use crate::common::{root, Rng};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Duration;
use warpmorph_core::geom::Point;

/// Multiplier of the case counts (default 1).
fn scale() -> usize {
    std::env::var("WARPMORPH_FUZZ_SCALE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

/// The seed corpus: the project's own point, grid and SVG files, and the reproducers.
struct Corpus {
    points: Vec<Vec<u8>>,
    grids: Vec<Vec<u8>>,
    svgs: Vec<Vec<u8>>,
    paths: Vec<Vec<u8>>,
}

fn corpus() -> Corpus {
    let read = |p: PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let samples = root().join("samples");
    let repro = root().join("tests/data/repro");
    let mut c = Corpus {
        points: vec![],
        grids: vec![],
        svgs: vec![],
        paths: vec![
            b"M 10 10 L 50 50".to_vec(),
            b"M0,0 C 10,20 30,40 50,10 S 90,0 60,60 Z".to_vec(),
            b"m 5 5 h 10 v 10 h -10 z M 30 30 q 10 -20 20 0 t 20 0".to_vec(),
            b"M 10 10 A 20 30 45 1 0 50 40".to_vec(),
        ],
    };
    for dir in [samples.clone(), samples.join("keys"), repro] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                continue;
            }
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let bytes = read(p.clone());
            if name.ends_with(".svg") && bytes.len() < 20_000 {
                c.svgs.push(bytes);
            } else if name.ends_with(".txt") {
                if bytes.starts_with(b"grid") {
                    c.grids.push(bytes);
                } else if bytes.len() < 20_000 {
                    c.points.push(bytes);
                }
            }
        }
    }
    assert!(c.points.len() >= 4 && c.grids.len() >= 4 && c.svgs.len() >= 10);
    c
}

/// Tokens worth splicing in: the values and characters that broke parsers before.
const TOKENS: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-45",
    "1e-320",
    "1e38",
    "4e9",
    "-0",
    "0",
    "1e10",
    "9999999999999999999999",
    "-",
    "+",
    ".",
    "e",
    "#",
    ",",
    " ",
    "\t",
    "\n",
    "\r\n",
    "\u{feff}",
    "\u{0}",
    "\u{fffd}",
    "é",
    "grid",
    "grid 3 3",
    "grid 0 0",
    "grid 40 40",
    "grid 300 2",
    "M",
    "L",
    "C",
    "Z",
    "A",
    "Q",
    "\"",
    "'",
    "<",
    ">",
    "/>",
    "</svg>",
    "<g transform=\"scale(1e9)\">",
    "</g>",
    "width=\"1e9\"",
    "height=\"0\"",
    "viewBox=\"0 0 0 0\"",
    "points=\"\"",
    "d=\"M 1e30 1e30 L -1e30 5\"",
    "stroke-width=\"1e20\"",
    "transform=\"rotate(1e15)\"",
    "<rect width=\"1e9\" height=\"1e9\"/>",
    "<!--",
    "-->",
    "&amp;",
    "&#0;",
    "<![CDATA[",
    "]]>",
];

/// `seed` mutated by 1 to 8 random edits: byte flips, token splices, deletions, duplications.
fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    let edits = 1 + (rng.next_u64() % 8) as usize;
    for _ in 0..edits {
        let at = if v.is_empty() {
            0
        } else {
            (rng.next_u64() as usize) % (v.len() + 1)
        };
        match rng.next_u64() % 7 {
            0 if !v.is_empty() => {
                let i = at.min(v.len() - 1);
                v[i] ^= 1 << (rng.next_u64() % 8);
            }
            1 | 2 => {
                let t = TOKENS[(rng.next_u64() as usize) % TOKENS.len()];
                v.splice(at..at, t.bytes());
            }
            3 if !v.is_empty() => {
                let n = 1 + (rng.next_u64() as usize) % 16;
                let end = (at + n).min(v.len());
                v.drain(at.min(end)..end);
            }
            4 if !v.is_empty() => {
                // Duplicate a span (lines repeated, elements repeated).
                let n = 1 + (rng.next_u64() as usize) % 64;
                let end = (at + n).min(v.len());
                let span: Vec<u8> = v[at.min(end)..end].to_vec();
                v.splice(end..end, span);
            }
            5 => {
                // A digit string scaled up: numbers made huge or long.
                let digits = 1 + (rng.next_u64() % 40) as usize;
                let s: String = (0..digits)
                    .map(|_| char::from(b'0' + (rng.next_u64() % 10) as u8))
                    .collect();
                v.splice(at..at, s.bytes());
            }
            _ => {
                let b = (rng.next_u64() & 0xff) as u8;
                v.insert(at, b);
            }
        }
    }
    v
}

/// One in-process case: parse, and on success run what the parsed value feeds.
fn case(kind: usize, input: &[u8]) {
    let text = String::from_utf8_lossy(input);
    match kind {
        0 => {
            if let Ok(f) = warpmorph_core::records::points::PointFile::parse(&text, "fuzz.txt") {
                // Points feed triangulation and the warps: small sets only, to stay fast.
                if f.points.len() <= 200 {
                    let _ = warpmorph_core::mesh::delaunay(&f.points);
                    let moved: Vec<Point> = f
                        .points
                        .iter()
                        .map(|p| Point::new(p.x + 1.0, p.y * 0.9))
                        .collect();
                    if let Ok(w) = warpmorph_core::warp::ScatteredWarp::new(
                        f.points.clone(),
                        moved,
                        warpmorph_core::warp::Scattered::Tps { smooth: 0.0 },
                    ) {
                        use warpmorph_core::Map;
                        let _ = w.apply(Point::new(10.0, 10.0));
                    }
                }
            }
        }
        1 => {
            if let Ok(g) = warpmorph_core::records::grid::GridFile::parse(&text, "fuzz-grid.txt") {
                use warpmorph_core::Map;
                let rest =
                    warpmorph_core::geom::Grid::regular(64, 64, g.grid.cols(), g.grid.rows())
                        .unwrap();
                if g.grid.cols() * g.grid.rows() <= 1024 {
                    let l =
                        warpmorph_core::deform::Lattice::new(rest.clone(), g.grid.clone()).unwrap();
                    let _ = l.apply(Point::new(31.5, 20.0));
                    if let Ok(w) = warpmorph_core::warp::SplineWarp::new(rest, g.grid) {
                        let req = warpmorph_core::map::PlanRequest {
                            source: (64, 64),
                            target: (64, 64),
                            tolerance: 0.25,
                            // A fixed spacing: the adaptive one may refine a far-flung grid
                            // up to its vertex budget (bounded, but seconds a case).
                            step: Some(8),
                        };
                        if let Ok(plan) = w.plan(&req) {
                            let src = image::RgbaImage::new(64, 64);
                            let mut out = image::RgbaImage::new(64, 64);
                            warpmorph_core::raster::draw(
                                &warpmorph_core::Source::known_opaque(&src),
                                &plan,
                                warpmorph_core::Sampling::default(),
                                &mut out,
                            );
                        }
                    }
                }
            }
        }
        2 => {
            // Canvases of at most 2^16 pixels keep each case cheap; larger ones are refused.
            if let Ok(d) = warpmorph_vector::svg::parse_svg(input, "fuzz.svg", 1 << 16) {
                let _ = warpmorph_vector::render::render(&d, None);
                let pull = warpmorph_core::deform::Pull::new(
                    Point::new(d.width as f64 / 2.0, d.height as f64 / 2.0),
                    warpmorph_core::geom::Vec2::new(3.0, -4.0),
                    2.0,
                    1.0,
                    false,
                )
                .unwrap();
                if let Ok(moved) = warpmorph_vector::deform::deform_drawing(&d, &pull, 0.25) {
                    let _ = warpmorph_vector::render::render(&moved, None);
                }
                let _ = warpmorph_vector::tween::pair_shapes(&d, &d, Default::default());
            }
        }
        _ => {
            if let Ok(sp) = warpmorph_vector::svg::parse_path_data(&text) {
                if let Some(first) = sp.first() {
                    let _ = warpmorph_vector::correspond::dense(first);
                }
            }
        }
    }
}

fn failure_file(name: &str, input: &[u8]) -> PathBuf {
    let dir = root().join("tests/output/fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, input).unwrap();
    p
}

#[test]
fn a_hundred_thousand_mutated_inputs_never_panic_the_library() {
    let c = corpus();
    let per_thread = 50_000 * scale();
    // Two workers (the CI machine's cores), each its own seeded generator: the run is the same
    // every time.
    std::thread::scope(|sc| {
        for worker in 0..2u64 {
            let c = &c;
            sc.spawn(move || {
                let mut rng = Rng::new(0xF022 + worker);
                for n in 0..per_thread {
                    let kind = n % 4;
                    let seeds = [&c.points, &c.grids, &c.svgs, &c.paths][kind];
                    let seed = &seeds[(rng.next_u64() as usize) % seeds.len()];
                    let input = mutate(&mut rng, seed);
                    if catch_unwind(AssertUnwindSafe(|| case(kind, &input))).is_err() {
                        let p = failure_file(&format!("case-{worker}-{n}-kind{kind}"), &input);
                        panic!(
                            "case {n} of worker {worker} panicked; input in {}",
                            p.display()
                        );
                    }
                }
            });
        }
    });
}

#[test]
fn a_thousand_mutated_inputs_give_the_binary_exit_0_or_2() {
    let c = corpus();
    let d = tempfile::tempdir().unwrap();
    let repro = root().join("tests/data/repro");
    let a64 = repro.join("a64.png");
    let grid = repro.join("grid3x3_64.txt");
    let key = repro.join("key64.svg");
    let p = repro.join("p.txt");
    let runs = 1000 * scale();
    std::thread::scope(|sc| {
        for worker in 0..2usize {
            let (c, dir) = (&c, d.path().join(format!("w{worker}")));
            let (a64, grid, key, p) = (&a64, &grid, &key, &p);
            sc.spawn(move || {
                std::fs::create_dir_all(&dir).unwrap();
                let mut rng = Rng::new(0xB1_0000 + worker as u64);
                for n in (worker..runs).step_by(2) {
                    let kind = n % 5;
                    let seeds = [&c.points, &c.grids, &c.svgs, &c.svgs, &c.points][kind];
                    let seed = &seeds[(rng.next_u64() as usize) % seeds.len()];
                    let input = mutate(&mut rng, seed);
                    let ext = if kind == 2 || kind == 3 { "svg" } else { "txt" };
                    let f = dir.join(format!("in.{ext}"));
                    std::fs::write(&f, &input).unwrap();
                    let s = |p: &Path| p.to_str().unwrap().to_string();
                    let out = s(&dir.join("o.png"));
                    let frames = s(&dir.join("frames"));
                    let args: Vec<String> = match kind {
                        0 => vec![
                            "warp".into(),
                            s(a64),
                            "--from".into(),
                            s(&f),
                            "--to".into(),
                            s(p),
                            "-o".into(),
                            out,
                        ],
                        1 => vec![
                            "warp".into(),
                            s(a64),
                            "--from-grid".into(),
                            s(grid),
                            "--to-grid".into(),
                            s(&f),
                            "-o".into(),
                            out,
                        ],
                        2 => vec![
                            "deform".into(),
                            s(&f),
                            "--pull".into(),
                            "32,32".into(),
                            "--by".into(),
                            "3,-4".into(),
                            "-o".into(),
                            out,
                        ],
                        3 => vec![
                            "tween".into(),
                            s(key),
                            s(&f),
                            "--frames".into(),
                            "2".into(),
                            "--out".into(),
                            frames,
                            "-q".into(),
                        ],
                        _ => vec![
                            "morph".into(),
                            s(a64),
                            s(a64),
                            "--points-a".into(),
                            s(&f),
                            "--points-b".into(),
                            s(p),
                            "--at".into(),
                            "0.5".into(),
                            "-o".into(),
                            out,
                        ],
                    };
                    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
                    let ok = catch_unwind(AssertUnwindSafe(|| {
                        crate::robust::run_bounded(&dir, &refs, Duration::from_secs(20))
                    }));
                    if ok.is_err() {
                        let p = failure_file(&format!("run-{n}.{ext}"), &input);
                        panic!("run {n} ({}) misbehaved; input in {}", args[0], p.display());
                    }
                }
            });
        }
    });
}
