//! Animated outputs on the sample morph at 1024², 60 frames, on every core:
//!
//! - the wall time of a video written while the frames are rendered (`morph --video F
//!   --no-frames`), against the larger of rendering alone and ffmpeg encoding the same frames
//!   alone (target: at most 1.2x): ffmpeg given the RGBA frames as any program would give
//!   them, converting them itself (`-vf pad,scale=bt709,format=yuv420p`, x264 veryfast, CRF
//!   18: what warpmorph asked of it before it made the YUV planes itself), and, for comparison,
//!   ffmpeg given warpmorph's planes;
//! - encoding per frame: PNG (as the frames are written), GIF (quantise + LZW), APNG.
//!
//! `cargo bench --bench outputs` (needs ffmpeg on PATH for the video rows). Each figure is the
//! median of 3 runs.

use image::imageops::FilterType;
use image::RgbaImage;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;
use warpmorph_core::mesh::{border_points, Mesh};
use warpmorph_core::records::points::PointFile;
use warpmorph_core::{Morph, MorphSettings};
use warpmorph_io::animated::{gif, video::VideoSpec, Animated, Outputs};
use warpmorph_io::image::{encode_png, load};
use warpmorph_io::sequence::{write, Sequence};
use warpmorph_io::ReadRecord;

const SIZE: u32 = 1024;
const FRAMES: usize = 60;

fn scaled(name: &str) -> (RgbaImage, Vec<warpmorph_core::geom::Point>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let img = load(&root.join(format!("{name}.png"))).unwrap().image;
    let mut pts = PointFile::read(&root.join(format!("{name}.txt"))).unwrap();
    pts.rescale(img.dimensions(), (SIZE, SIZE));
    let img = image::imageops::resize(&img, SIZE, SIZE, FilterType::Triangle);
    let mut p = pts.points;
    p.extend(border_points(SIZE, SIZE));
    (img, p)
}

fn median(mut f: impl FnMut() -> f64) -> f64 {
    let mut v: Vec<f64> = (0..3).map(|_| f()).collect();
    v.sort_by(f64::total_cmp);
    v[1]
}

fn timed(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// ffmpeg alone: the RGBA frames piped to it, converted and encoded by it (as fast as it takes
/// them).
fn ffmpeg_alone(frames: &[RgbaImage], out: &Path) {
    use std::io::Write;
    let (w, h) = frames[0].dimensions();
    let mut child = std::process::Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
        .args(["-pixel_format", "rgba", "-video_size", &format!("{w}x{h}")])
        .args(["-framerate", "25", "-i", "pipe:0", "-vf"])
        .arg("pad=ceil(iw/2)*2:ceil(ih/2)*2:0:0:color=0xffffff,scale=out_color_matrix=bt709:out_range=tv,format=yuv420p")
        .args(["-c:v", "libx264", "-crf", "18", "-preset", "veryfast"])
        .args(["-colorspace", "bt709", "-color_primaries", "bt709"])
        .args(["-color_trc", "bt709", "-color_range", "tv"])
        .arg(out)
        .stdin(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    for f in frames {
        stdin.write_all(f.as_raw()).unwrap();
    }
    drop(stdin);
    assert!(child.wait().unwrap().success());
}

/// Feeds the frames (already rendered) to the outputs and finishes them.
fn encode_all(outputs: &Outputs, frames: &[RgbaImage]) {
    let mut out = Animated::open(outputs, 25.0, false, (0, frames.len() - 1), None).unwrap();
    for (k, f) in frames.iter().enumerate() {
        let p = out.piece(k, f.clone());
        out.push(p).unwrap();
    }
    out.finish().unwrap();
}

fn main() {
    let (a, pa) = scaled("astronaut");
    let (b, pb) = scaled("cat");
    let mesh = Mesh::for_morph(pa, pb).unwrap();
    let m = Morph::new(a, b, mesh, MorphSettings::default()).unwrap();
    let t = |k: usize| k as f64 / (FRAMES - 1) as f64;
    let threads = rayon::current_num_threads();
    println!("sample morph {SIZE}², {FRAMES} frames, {threads} threads (median of 3)");

    // Rendering alone, in the writer's chunks of 2 x threads frames.
    let render = median(|| {
        timed(|| {
            for chunk in (0..FRAMES).collect::<Vec<_>>().chunks(2 * threads) {
                let v: Vec<RgbaImage> = chunk.par_iter().map(|&k| m.at(t(k)).unwrap()).collect();
                std::hint::black_box(v);
            }
        })
    });
    println!("render alone:               {:7.3} s", render);
    let frames: Vec<RgbaImage> = (0..FRAMES)
        .into_par_iter()
        .map(|k| m.at(t(k)).unwrap())
        .collect();
    let dir = tempfile::tempdir().unwrap();

    let have_ffmpeg = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok();
    if have_ffmpeg {
        let mp4 = dir.path().join("v.mp4");
        let outputs = Outputs {
            video: Some(VideoSpec::new(&mp4)),
            matte: [255, 255, 255],
            ..Outputs::default()
        };
        // ffmpeg alone: the frames already in memory, fed as fast as it takes them.
        let encode = median(|| timed(|| ffmpeg_alone(&frames, &mp4)));
        println!("ffmpeg alone (x264 veryfast):{:7.3} s", encode);
        // For comparison: ffmpeg given our YUV planes (made here on one thread, in the loop).
        let planes = median(|| timed(|| encode_all(&outputs, &frames)));
        println!("ffmpeg on our YUV planes:   {:7.3} s", planes);
        // Both: the sequence writer rendering while ffmpeg encodes.
        let mut seq = Sequence::new(FRAMES, dir.path().join("unused"), false);
        seq.frames_on_disk = false;
        *seq.outputs = outputs.clone();
        let both = median(|| {
            timed(|| {
                write::<warpmorph_core::Error>(&seq, |k| Ok(m.at(seq.time(k))?.into()), &|_| {})
                    .unwrap();
            })
        });
        println!(
            "--video --no-frames:        {:7.3} s = {:.2}x the larger of the two (target <= 1.2x)",
            both,
            both / render.max(encode)
        );
    } else {
        println!("ffmpeg is missing: the video rows are skipped (apt-get install ffmpeg)");
    }

    // Encoding per frame.
    let per = |secs: f64| 1000.0 * secs / FRAMES as f64;
    let png = median(|| {
        timed(|| {
            for f in &frames {
                std::hint::black_box(encode_png(f, false).unwrap());
            }
        })
    });
    let gif_frame = median(|| {
        timed(|| {
            for (k, f) in frames.iter().enumerate() {
                std::hint::black_box(gif::quantize(f, k, 25.0, None, false, false));
            }
        })
    });
    let gif_dither = median(|| {
        timed(|| {
            for (k, f) in frames.iter().enumerate() {
                std::hint::black_box(gif::quantize(f, k, 25.0, None, false, true));
            }
        })
    });
    let apng = median(|| {
        let outputs = Outputs {
            apng: Some(dir.path().join("a.png")),
            ..Outputs::default()
        };
        timed(|| encode_all(&outputs, &frames))
    });
    println!(
        "per frame, one thread each (ms): PNG {:.1}, GIF {:.1} (dithered {:.1}), APNG {:.1}",
        per(png),
        per(gif_frame),
        per(gif_dither),
        per(apng)
    );
}
