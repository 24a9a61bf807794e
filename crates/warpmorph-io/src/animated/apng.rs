//! Animated PNG through the png crate's APNG support: lossless, every frame whole, looping
//! forever, timed exactly (one frame rate as a fraction of seconds when it has one that fits,
//! else millisecond delays that keep the rate over the sequence).

use super::worker::Worker;
use crate::atomic::Output;
use crate::image::ImageIoError;
use image::RgbaImage;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The atomic output behind a PNG writer, shared so it can be committed once the writer has
/// finished (the png crate's writer does not give its output back).
#[derive(Clone)]
struct Shared(Arc<Mutex<Output>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).flush()
    }
}

/// The delay of frame `k` at `fps` as (numerator, denominator) seconds: 1/fps exactly when it
/// is a fraction of 16-bit terms (25, 30, 29.97 = 100/2997 ...), else the milliseconds that
/// start frame k at round(1000 k / fps) ms.
pub fn delay(k: usize, fps: f64) -> (u16, u16) {
    let milli = (fps * 1000.0).round();
    if (fps * 1000.0 - milli).abs() < 1e-6 && milli >= 1.0 {
        let (mut num, mut den) = (1000u64, milli as u64);
        let g = gcd(num, den);
        (num, den) = (num / g, den / g);
        if num <= u16::MAX as u64 && den <= u16::MAX as u64 {
            return (num as u16, den as u16);
        }
    }
    let at = |k: usize| (1000.0 * k as f64 / fps).round();
    ((at(k + 1) - at(k)).clamp(1.0, 65535.0) as u16, 1000)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason: e.to_string(),
    }
}

struct ApngState {
    path: PathBuf,
    frames: u32,
    alpha: bool,
    fps: f64,
    out: Option<Shared>,
    writer: Option<png::Writer<Shared>>,
}

impl ApngState {
    fn push(&mut self, k: usize, img: &RgbaImage) -> Result<(), ImageIoError> {
        let path = self.path.clone();
        let err = |e: png::EncodingError| write_err(&path, e);
        if self.writer.is_none() {
            let out = Shared(Arc::new(Mutex::new(
                Output::create(&path)
                    .map_err(|e| write_err(&path, warpmorph_core::fmt::io_reason(&e)))?,
            )));
            let mut enc = png::Encoder::new(out.clone(), img.width(), img.height());
            enc.set_color(if self.alpha {
                png::ColorType::Rgba
            } else {
                png::ColorType::Rgb
            });
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            enc.set_animated(self.frames, 0).map_err(err)?;
            self.writer = Some(enc.write_header().map_err(err)?);
            self.out = Some(out);
        }
        let w = self.writer.as_mut().expect("made above");
        let (num, den) = delay(k, self.fps);
        w.set_frame_delay(num, den).map_err(err)?;
        w.set_dispose_op(png::DisposeOp::None).map_err(err)?;
        w.set_blend_op(png::BlendOp::Source).map_err(err)?;
        if self.alpha {
            w.write_image_data(img.as_raw()).map_err(err)
        } else {
            w.write_image_data(&crate::image::rgb_bytes(img))
                .map_err(err)
        }
    }

    fn finish(mut self) -> Result<(), ImageIoError> {
        let path = self.path.clone();
        let writer = self
            .writer
            .take()
            .ok_or_else(|| write_err(&path, "no frames"))?;
        writer.finish().map_err(|e| write_err(&path, e))?;
        let shared = self.out.take().expect("made with the writer");
        let out = Arc::try_unwrap(shared.0)
            .map_err(|_| write_err(&path, "its writer is still open"))?
            .into_inner()
            .unwrap_or_else(|e| e.into_inner());
        out.commit()
            .map_err(|e| write_err(&path, warpmorph_core::fmt::io_reason(&e)))
    }
}

/// Starts the writer of an APNG of `frames` frames at `path`, RGBA when `alpha` (else RGB).
pub fn writer(
    path: &Path,
    frames: usize,
    alpha: bool,
    fps: f64,
) -> Worker<(usize, Arc<RgbaImage>)> {
    let state = ApngState {
        path: path.to_path_buf(),
        frames: frames as u32,
        alpha,
        fps,
        out: None,
        writer: None,
    };
    Worker::spawn(
        state,
        |s: &mut ApngState, (k, img): (usize, Arc<RgbaImage>)| s.push(k, &img),
        ApngState::finish,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_are_exact_fractions_or_keep_the_rate() {
        assert_eq!(delay(0, 25.0), (1, 25));
        assert_eq!(delay(7, 29.97), (100, 2997));
        assert_eq!(delay(3, 24.0), (1, 24));
        // 1/π s has no 16-bit fraction: milliseconds that add up.
        let total: u32 = (0..100)
            .map(|k| delay(k, std::f64::consts::PI).0 as u32)
            .sum();
        assert_eq!(total, (100_000.0 / std::f64::consts::PI).round() as u32);
    }
}
