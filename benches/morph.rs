//! Morph-frame and PNG benchmarks on the samples scaled to 1024² and 2048², on 1 and 2 threads.
//!
//! `cargo bench --bench morph`; compare with `../shared/bench/opencv_side_by_side.py` run in the
//! same session (figures move between runs on a shared machine: compare ratios).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use warpmorph_io::ReadRecord;

#[path = "support/fields.rs"]
mod fields;
use image::imageops::FilterType;
use std::path::Path;
use std::time::Duration;
use warpmorph_core::mesh::{border_points, Mesh};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::{warp_image_into, Morph, MorphSettings, Source, Timed, WarpSettings};
use warpmorph_io::image::{encode_png, load};

fn scaled(name: &str, size: u32) -> (image::RgbaImage, Vec<warpmorph_core::geom::Point>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let img = load(&root.join(format!("{name}.png"))).unwrap().image;
    let mut pts = PointFile::read(&root.join(format!("{name}.txt"))).unwrap();
    pts.rescale(img.dimensions(), (size, size));
    let img = image::imageops::resize(&img, size, size, FilterType::Triangle);
    let mut p = pts.points;
    p.extend(border_points(size, size));
    (img, p)
}

fn morph_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("morph_frame");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    for size in [1024u32, 2048] {
        let (a, pa) = scaled("astronaut", size);
        let (b, pb) = scaled("cat", size);
        let mesh = Mesh::for_morph(pa, pb).unwrap();
        let m = Morph::new(a, b, mesh, MorphSettings::default()).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_with_input(
                BenchmarkId::new(format!("{size}px"), format!("{threads}t")),
                &threads,
                |bench, _| bench.iter(|| pool.install(|| m.at(0.5).unwrap())),
            );
        }
        if size == 1024 {
            let frame = m.at(0.5).unwrap();
            g.bench_function("png_encode_1024px_rgb", |bench| {
                bench.iter(|| encode_png(&frame, false).unwrap())
            });
        }
    }
    g.finish();
}

/// One warp of a 1024² image on one thread, map building included: a 9x9 spline grid, and TPS /
/// MLS through 70 points (62 random + 8 border) at their default node spacing.
fn dense_warps(c: &mut Criterion) {
    use warpmorph_core::geom::{Grid, Point};
    use warpmorph_core::warp::mls::MlsKind;
    use warpmorph_core::warp::{Scattered, ScatteredWarp, SplineWarp};
    let size = 1024u32;
    let (img, _) = scaled("astronaut", size);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("warp_1024px_1t");
    g.sample_size(10).measurement_time(Duration::from_secs(4));

    let rest = Grid::regular(size, size, 9, 9).unwrap();
    let mut points = rest.points().to_vec();
    for j in 1..8 {
        for i in 1..8 {
            let p = points[j * 9 + i];
            points[j * 9 + i] =
                Point::new(p.x + 20.0 * (j as f64).sin(), p.y + 15.0 * (i as f64).cos());
        }
    }
    let moved = Grid::new(9, 9, points).unwrap();
    // The image is decoded from a file without alpha, as `warpmorph warp` knows: the engine
    // need not scan it.
    let settings = WarpSettings::default();
    let source = Source::known_opaque(&img);
    let warp_into = |map: &dyn warpmorph_core::Map, settings: &WarpSettings| {
        let mut out = image::RgbaImage::new(size, size);
        warp_image_into(&source, map, settings, &mut out).unwrap();
        out
    };
    g.bench_function("mesh_9x9", |b| {
        b.iter(|| {
            pool.install(|| {
                let warp = SplineWarp::new(moved.clone(), rest.clone()).unwrap();
                warp_into(&warp, &settings)
            })
        })
    });

    let mut lcg = fields::Lcg::new(99);
    let (src, dst) = fields::random_70(size, &mut lcg);
    let mut rnd = || lcg.unit();
    let tps = Scattered::Tps { smooth: 0.0 };
    let rigid = Scattered::Mls {
        kind: MlsKind::Rigid,
        alpha: 1.0,
    };
    let affine = Scattered::Mls {
        kind: MlsKind::Affine,
        alpha: 1.0,
    };
    // The default (adaptive, within 0.1 px) and, for comparison, the regular steps of before.
    for (name, method, step) in [
        ("tps_70pts_adaptive", tps, None),
        ("mls_rigid_70pts_adaptive", rigid, None),
        ("mls_affine_70pts_adaptive", affine, None),
        ("tps_70pts_step4", tps, Some(4)),
        ("mls_rigid_70pts_step2", rigid, Some(2)),
    ] {
        let settings = WarpSettings {
            step,
            ..WarpSettings::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                pool.install(|| {
                    let warp = ScatteredWarp::new(src.clone(), dst.clone(), method).unwrap();
                    warp_into(&warp, &settings)
                })
            })
        });
    }

    // 20 feature-line pairs (Beier–Neely), each end moved up to ±15 px.
    let lines_from: Vec<warpmorph_core::geom::Segment> = (0..20)
        .map(|_| {
            let p = Point::new(60.0 + rnd() * 900.0, 60.0 + rnd() * 900.0);
            let a = rnd() * std::f64::consts::TAU;
            let l = 40.0 + rnd() * 160.0;
            warpmorph_core::geom::Segment::new(p, Point::new(p.x + a.cos() * l, p.y + a.sin() * l))
        })
        .collect();
    let lines_to: Vec<warpmorph_core::geom::Segment> = lines_from
        .iter()
        .map(|s| {
            let mut j =
                |p: Point| Point::new(p.x + (rnd() - 0.5) * 30.0, p.y + (rnd() - 0.5) * 30.0);
            warpmorph_core::geom::Segment::new(j(s.p), j(s.q))
        })
        .collect();
    g.bench_function("lines_20_adaptive", |b| {
        b.iter(|| {
            pool.install(|| {
                let warp = warpmorph_core::warp::lines::LinesWarp::new(
                    lines_from.clone(),
                    lines_to.clone(),
                    Default::default(),
                )
                .unwrap();
                warp_into(&warp, &settings)
            })
        })
    });
    // Optical flow both ways (what `morph --auto` computes first).
    let moved_img = {
        let m = warpmorph_core::warp::lines::LinesWarp::new(
            lines_from.clone(),
            lines_to.clone(),
            Default::default(),
        )
        .unwrap();
        warp_into(&m, &settings)
    };
    g.bench_function("flow_both_ways", |b| {
        b.iter(|| {
            pool.install(|| {
                let s = warpmorph_core::flow::FlowSettings::default();
                warpmorph_core::flow::optical_flow_both(&img, &moved_img, &s).unwrap()
            })
        })
    });

    g.bench_function("suggest", |b| {
        b.iter(|| {
            pool.install(|| {
                warpmorph_core::suggest::suggest(&img, &moved_img, &Default::default()).unwrap()
            })
        })
    });

    // The sample morph's midpoint field (astronaut points -> half way to the cat's), 1024².
    let (_, pa) = scaled("astronaut", size);
    let (_, pb) = scaled("cat", size);
    let mid: Vec<Point> = pa.iter().zip(&pb).map(|(p, q)| p.midpoint(*q)).collect();
    for (name, method) in [
        ("tps_sample_midpoint_adaptive", tps),
        ("mls_rigid_sample_midpoint_adaptive", rigid),
    ] {
        let settings = WarpSettings::default();
        g.bench_function(name, |b| {
            b.iter(|| {
                pool.install(|| {
                    let warp = ScatteredWarp::new(pa.clone(), mid.clone(), method).unwrap();
                    warp_into(&warp, &settings)
                })
            })
        });
    }

    // A 5x5 control-point FFD (degree 4) over the whole image, inner control points moved,
    // end to end: the mesh step choice, the vertex map and the render.
    use warpmorph_core::deform::{Ffd, Frame};
    let frame = Frame::new(
        Point::new(0.0, 0.0),
        warpmorph_core::geom::Vec2::new(1023.0, 0.0),
        warpmorph_core::geom::Vec2::new(0.0, 1023.0),
    )
    .unwrap();
    let mut control = Ffd::rest_lattice(&frame, 4, 4);
    for (k, p) in control.iter_mut().enumerate() {
        let (i, j) = (k % 5, k / 5);
        if (1..4).contains(&i) && (1..4).contains(&j) {
            *p = Point::new(
                p.x + 60.0 * ((k % 3) as f64 - 1.0),
                p.y + 50.0 * ((k % 2) as f64 - 0.5),
            );
        }
    }
    let ffd = Ffd::new(frame, 4, 4, control).unwrap();
    let plan = warpmorph_core::Map::plan(
        &ffd,
        &warpmorph_core::map::PlanRequest::same_size(size, size),
    )
    .unwrap();
    eprintln!("ffd bench: mesh of {} nodes", plan.dst().len());
    g.bench_function("ffd_5x5_end_to_end", |b| {
        b.iter(|| pool.install(|| warp_into(&ffd, &settings)))
    });
    g.finish();
}

/// Shapes: matching two 2000-vertex outlines (resampling + every cyclic start and direction), and
/// rendering a 1024² tween frame of a few shapes.
fn shapes(c: &mut Criterion) {
    use warpmorph_core::geom::Point;
    use warpmorph_vector::correspond::match_outlines;
    use warpmorph_vector::{render::render, Seg, Subpath};
    let outline = |n: usize, wobble: f64, phase: f64| {
        let pts: Vec<Point> = (0..n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                let r = 400.0 + wobble * (7.0 * a + phase).sin();
                Point::new(512.0 + r * a.cos(), 512.0 + r * a.sin())
            })
            .collect();
        Subpath {
            start: pts[0],
            segs: pts[1..].iter().map(|&p| Seg::Line(p)).collect(),
            closed: true,
        }
    };
    let (a, b) = (outline(2000, 40.0, 0.0), outline(1900, 90.0, 1.0));
    let mut g = c.benchmark_group("shapes");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    // max_segment 1.3 gives ~2000 resampled vertices on these ~2600-unit outlines.
    g.bench_function("match_2000_vertices", |bench| {
        bench.iter(|| match_outlines(&a, &b, 1.3, true))
    });
    // Two 100 000-vertex outlines: the FFT cross-correlation (issue: under 1 s).
    let (big_a, big_b) = (outline(100_000, 40.0, 0.0), outline(100_000, 90.0, 1.0));
    g.bench_function("match_100000_vertices", |bench| {
        bench.iter(|| match_outlines(&big_a, &big_b, 0.025, true))
    });
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/keys");
    let keys: Vec<_> = ["circle.svg", "star.svg"]
        .iter()
        .map(|n| warpmorph_vector::svg::read_svg(&root.join(n)).unwrap())
        .collect();
    let scaled: Vec<_> = keys
        .into_iter()
        .map(|d| {
            let mut d =
                warpmorph_vector::tween::map_drawing(&d, |p| Point::new(p.x * 2.56, p.y * 2.56));
            d.width = 1024.0;
            d.height = 1024.0;
            d
        })
        .collect();
    let tw = warpmorph_vector::tween::Tween::new(
        scaled,
        vec![0.0, 1.0],
        vec![warpmorph_core::ease::Ease::Linear],
        Default::default(),
    )
    .unwrap();
    g.bench_function("tween_frame_1024px", |bench| {
        bench.iter(|| render(&tw.at(0.5), Some([1.0, 1.0, 1.0, 1.0])))
    });
    g.finish();
}

/// Scenes: every sample scene rendered whole at 1280x720 (scale 2) on 2 threads, PNG encoding
/// excluded (frames/s = frames / time); the demo and photo-panel scenes with and without the
/// cache; compiling a script of 1000 literal lines and one whose repeat expands to 10 000
/// commands.
fn scenes(c: &mut Criterion) {
    use rayon::prelude::*;
    use warpmorph_anim::{compile_file, compile_str, Renderer, SceneGraph};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("scene_1280x720_2t");
    g.sample_size(10).measurement_time(Duration::from_secs(6));
    for name in ["ball", "face", "logo", "demo", "panel", "snake", "flag"] {
        let compiled = compile_file(&root.join(format!("samples/scenes/{name}.wm"))).unwrap();
        let graph = SceneGraph::build(&compiled.scene, &compiled.lines);
        let n = compiled.scene.frames;
        for cache in [true, false] {
            if !cache && !matches!(name, "demo" | "panel") {
                continue;
            }
            let id = format!("{name}_{n}_frames{}", if cache { "" } else { "_no_cache" });
            g.bench_function(&id, |b| {
                b.iter(|| {
                    pool.install(|| {
                        let r = Renderer::new(&compiled.scene, &graph, 2.0, cache);
                        (0..n)
                            .into_par_iter()
                            .map(|k| r.frame(k).unwrap().len())
                            .sum::<usize>()
                    })
                })
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("scene_compile");
    let literal: String = (0..1000)
        .map(|i| match i % 4 {
            0 => format!("shape s{i} circle {} 50 r 5 fill #2040d0\n", i % 600),
            1 => format!(
                "set position s{} {} 60 at frame {}\n",
                i - 1,
                i % 300,
                i % 100
            ),
            2 => format!(
                "change rotation s{} to {} from frame 0 to frame 99 ease bounce-out\n",
                i - 2,
                i
            ),
            _ => format!("set opacity s{} 0.5 at frame {}\n", i - 3, i % 50),
        })
        .collect();
    let literal = format!("canvas 640 360\nframes 100\n{literal}");
    let repeated = "canvas 640 360\nframes 100\nrepeat i from 0 to 2499 {\n  shape d{i} circle 10 + i * 0.2 60 r 4 fill #2040d0\n  set opacity d{i} 0 at frame floor(i / 50)\n  change opacity d{i} to 1 from frame floor(i / 50) to frame floor(i / 50) + 40 ease smooth\n  drive rotation d{i} sin(frame * pi / 30 + i) * 90\n}\n";
    let dir = root.join("samples/scenes");
    g.bench_function("literal_1000_lines", |b| {
        b.iter(|| compile_str("l.wm", &literal, &dir).unwrap().commands)
    });
    g.bench_function("repeat_10000_commands", |b| {
        b.iter(|| compile_str("r.wm", repeated, &dir).unwrap().commands)
    });
    g.finish();
}

/// Rubber sheets, one thread: meshing (CDT + refinement) and factoring a body of about 10 000
/// vertices, one ARAP iteration at 10 000 and 38 000 vertices, and a whole 1024² `rubber` frame
/// (mesh of about 10 000 vertices, 50 iterations at most, PNG excluded) to compare with one
/// cv2.remap of that image; the frame on 2 threads too.
fn physics(c: &mut Criterion) {
    use warpmorph_core::geom::Point;
    use warpmorph_core::map::{Map, PlanRequest};
    use warpmorph_core::physics::{BodyMesh, Carry, Rubber, RubberSettings};
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("physics_1t");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    let handles = [
        Point::new(100.0, 100.0),
        Point::new(900.0, 150.0),
        Point::new(500.0, 900.0),
    ];
    let moved = [
        Point::new(100.0, 100.0),
        Point::new(900.0, 150.0),
        Point::new(620.0, 820.0),
    ];
    for (label, size) in [("10k", 10.24), ("38k", 5.25)] {
        let mesh = BodyMesh::from_image(1024, 1024, None, size, &handles).unwrap();
        eprintln!(
            "{label}: {} vertices, {} triangles",
            mesh.points.len(),
            mesh.triangles.len()
        );
        if label == "10k" {
            g.bench_function("mesh_10k", |b| {
                b.iter(|| BodyMesh::from_image(1024, 1024, None, size, &handles).unwrap())
            });
            g.bench_function("factor_10k", |b| {
                b.iter(|| Rubber::new(&mesh, &mesh.chosen, RubberSettings::default()).unwrap())
            });
        }
        let single = RubberSettings {
            iterations: 1,
            tolerance: 0.0,
            ..Default::default()
        };
        let sheet = Rubber::new(&mesh, &mesh.chosen, single).unwrap();
        g.bench_function(format!("iteration_{label}"), |b| {
            b.iter(|| one.install(|| sheet.solve(&moved)))
        });
    }
    let (img, _) = scaled("astronaut", 1024);
    let source = Source::new(&img);
    // The sheet's pose for the moved handles, carried onto the image and drawn.
    let pose_frame = |mesh: &BodyMesh, sheet: &Rubber| {
        let pose = sheet.solve(&moved);
        let carry = Carry::new(mesh.points.clone(), pose.points, mesh.triangles.clone());
        let plan = carry
            .unwrap()
            .plan(&PlanRequest::same_size(1024, 1024))
            .unwrap();
        let mut out = image::RgbaImage::new(1024, 1024);
        warpmorph_core::raster::draw(&source, &plan, Default::default(), &mut out);
        out
    };
    let frame = |pool: &rayon::ThreadPool| {
        pool.install(|| {
            let mesh = BodyMesh::from_image(1024, 1024, None, 10.24, &handles).unwrap();
            let sheet = Rubber::new(&mesh, &mesh.chosen, RubberSettings::default()).unwrap();
            pose_frame(&mesh, &sheet)
        })
    };
    g.bench_function("rubber_frame_1024px", |b| b.iter(|| frame(&one)));
    g.bench_function("rubber_frame_1024px_2t", |b| b.iter(|| frame(&two)));
    // One frame of a `--frames N` animation: the mesh and the factored system are made once
    // for every frame, so a frame is its solve, the carried plan and the drawing.
    let mesh = BodyMesh::from_image(1024, 1024, None, 10.24, &handles).unwrap();
    let sheet = Rubber::new(&mesh, &mesh.chosen, RubberSettings::default()).unwrap();
    g.bench_function("rubber_animation_frame_1024px", |b| {
        b.iter(|| one.install(|| pose_frame(&mesh, &sheet)))
    });
    g.finish();
}

criterion_group!(benches, morph_frame, dense_warps, shapes, scenes, physics);
criterion_main!(benches);
