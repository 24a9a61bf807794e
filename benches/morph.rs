//! Morph-frame and PNG benchmarks on the samples scaled to 1024² and 2048², on 1 and 2 threads.
//!
//! `cargo bench --bench morph`; compare with `../shared/bench/opencv_side_by_side.py` run in the
//! same session (figures move between runs on a shared machine: compare ratios).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use image::imageops::FilterType;
use std::path::Path;
use std::time::Duration;
use warpmorph::io::image::{encode_png, load};
use warpmorph::io::points::{border_points, PointFile};
use warpmorph::mesh::Mesh;
use warpmorph::morph::{Morph, MorphSettings};

fn scaled(name: &str, size: u32) -> (image::RgbaImage, Vec<warpmorph::geom::Point>) {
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
        let m = Morph::new(&a, &b, false, mesh, MorphSettings::default()).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_with_input(
                BenchmarkId::new(format!("{size}px"), format!("{threads}t")),
                &threads,
                |bench, _| bench.iter(|| pool.install(|| m.frame_at(0.5))),
            );
        }
        if size == 1024 {
            let frame = m.frame_at(0.5);
            g.bench_function("png_encode_1024px_rgb", |bench| {
                bench.iter(|| encode_png(&frame, false).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, morph_frame);
criterion_main!(benches);
