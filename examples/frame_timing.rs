//! Renders one 1024² morph frame repeatedly (for profilers): `cargo run --release --example frame_timing`.
use std::path::Path;
use warpmorph::io::image::load;
use warpmorph::io::points::{border_points, PointFile};
use warpmorph::mesh::Mesh;
use warpmorph::morph::{Morph, MorphSettings};

fn main() {
    let size: u32 = std::env::var("SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1024);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let get = |n: &str| {
        let img = load(&root.join(format!("{n}.png"))).unwrap().image;
        let mut p = PointFile::read(&root.join(format!("{n}.txt"))).unwrap();
        p.rescale(img.dimensions(), (size, size));
        let mut pts = p.points;
        pts.extend(border_points(size, size));
        (
            image::imageops::resize(&img, size, size, image::imageops::FilterType::Triangle),
            pts,
        )
    };
    let ((a, pa), (b, pb)) = (get("astronaut"), get("cat"));
    let m = Morph::new(
        &a,
        &b,
        false,
        Mesh::for_morph(pa, pb).unwrap(),
        MorphSettings::default(),
    )
    .unwrap();
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let t = std::time::Instant::now();
    let mut sum = 0u64;
    for k in 0..reps {
        let f = pool.install(|| m.frame_at(0.3 + 0.01 * k as f64));
        sum += f.as_raw()[12345] as u64;
    }
    println!(
        "{:.2} ms/frame ({sum})",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
