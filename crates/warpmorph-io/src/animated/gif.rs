//! Animated GIF: frames quantised to 256 colours (NeuQuant, from `color_quant`: MIT-licensed,
//! not one of the GPL quantisers), one palette per frame or one for the whole sequence,
//! optionally Floyd–Steinberg dithered, LZW-compressed in parallel with the rendering, and
//! timed so the sequence plays at the asked rate although GIF delays are whole centiseconds.

use super::worker::Worker;
use crate::atomic::Output;
use crate::image::ImageIoError;
use color_quant::NeuQuant;
use image::RgbaImage;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Which palette a GIF's frames use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GifPalette {
    /// Each frame its own 256 colours (the best colours; a larger file).
    #[default]
    Frame,
    /// One palette for the whole sequence, learnt from a few evenly spaced frames (no colour
    /// flicker between frames; a smaller file).
    Global,
}

/// How a GIF is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GifOptions {
    /// Per-frame or global palette.
    pub palette: GifPalette,
    /// Floyd–Steinberg error diffusion (smoother gradients, noisier flat areas).
    pub dither: bool,
}

/// NeuQuant's sampling factor: 1 learns from every pixel, 30 from every 30th. Measured on the
/// sample morph: 4 gives 39.1 dB, 10 gives 38.6 dB (ImageMagick 34.5 dB) in half the time
/// (170 against 338 ms a 1024² frame).
const SAMPLE_FACTOR: i32 = 10;

/// Most pixels a palette learns from (a global palette's sample frames are thinned to this).
const TRAINING_PIXELS: usize = 1 << 22;

/// A palette of at most 256 colours, the last index transparent when the frames have alpha.
pub struct Palette {
    rgb: Vec<u8>,
    transparent: Option<u8>,
}

impl Palette {
    /// Learns a palette from RGBA pixels (their alpha ignored; transparent ones left out), with
    /// one index kept for transparency when `alpha`.
    pub fn learn(rgba: &[u8], alpha: bool) -> Palette {
        Palette::learn_colours(rgba, alpha, if alpha { 255 } else { 256 })
    }

    fn learn_colours(rgba: &[u8], alpha: bool, colours: usize) -> Palette {
        let mut opaque: Vec<u8> = Vec::with_capacity(rgba.len().min(TRAINING_PIXELS * 4));
        let stride = (rgba.len() / 4).div_ceil(TRAINING_PIXELS).max(1);
        for p in rgba.chunks_exact(4).step_by(stride) {
            if p[3] >= 128 {
                opaque.extend_from_slice(&[p[0], p[1], p[2], 255]);
            }
        }
        if opaque.is_empty() {
            opaque.extend_from_slice(&[0, 0, 0, 255]);
        }
        let rgb = NeuQuant::new(SAMPLE_FACTOR, colours, &opaque).color_map_rgb();
        Palette {
            rgb,
            transparent: alpha.then_some(255),
        }
    }

    /// The palette as RGB bytes, padded to 256 entries when one is transparent.
    fn table(&self) -> Vec<u8> {
        let mut t = self.rgb.clone();
        if self.transparent.is_some() {
            t.resize(256 * 3, 0);
        }
        t
    }

    /// The palette indices of an image, dithered or not.
    fn indices(&self, img: &RgbaImage, dither: bool) -> Vec<u8> {
        let (w, h) = (img.width() as usize, img.height() as usize);
        let px = img.as_raw();
        let clear = |i: usize| self.transparent.filter(|_| px[4 * i + 3] < 128);
        let mut near = Nearest::new(&self.rgb);
        if !dither {
            return (0..w * h)
                .map(|i| {
                    clear(i).unwrap_or_else(|| near.find(px[4 * i], px[4 * i + 1], px[4 * i + 2]))
                })
                .collect();
        }
        let mut out = vec![0u8; w * h];
        // Errors carried to this row and the next, per channel, with a pixel of margin each side.
        let mut cur = vec![[0f32; 3]; w + 2];
        let mut next = vec![[0f32; 3]; w + 2];
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if let Some(t) = clear(i) {
                    out[i] = t;
                    continue;
                }
                let e = cur[x + 1];
                let want = [0, 1, 2].map(|c| (px[4 * i + c] as f32 + e[c]).clamp(0.0, 255.0));
                let q = near.find(
                    want[0].round() as u8,
                    want[1].round() as u8,
                    want[2].round() as u8,
                );
                out[i] = q;
                let got = &self.rgb[3 * q as usize..3 * q as usize + 3];
                for c in 0..3 {
                    let err = want[c] - got[c] as f32;
                    cur[x + 2][c] += err * 7.0 / 16.0;
                    next[x][c] += err * 3.0 / 16.0;
                    next[x + 1][c] += err * 5.0 / 16.0;
                    next[x + 2][c] += err / 16.0;
                }
            }
            std::mem::swap(&mut cur, &mut next);
            next.iter_mut().for_each(|e| *e = [0.0; 3]);
        }
        out
    }
}

/// Exact nearest palette colours (squared RGB distance, ties to the lower index), fast: the
/// colour cube is cut into 8³-level cells, and each cell, when first met, keeps the palette
/// entries that can be nearest to some colour in it (those no farther from the cell than the
/// nearest entry's farthest corner).
struct Nearest {
    palette: Vec<[i32; 3]>,
    cells: Vec<Option<Box<[u8]>>>,
}

impl Nearest {
    fn new(rgb: &[u8]) -> Nearest {
        Nearest {
            palette: rgb
                .chunks_exact(3)
                .map(|c| [c[0] as i32, c[1] as i32, c[2] as i32])
                .collect(),
            cells: vec![None; 32 * 32 * 32],
        }
    }

    fn candidates(&self, cell: usize) -> Box<[u8]> {
        let lo = [
            (cell >> 10) as i32 * 8,
            ((cell >> 5) & 31) as i32 * 8,
            (cell & 31) as i32 * 8,
        ];
        let (mut near, mut far) = (Vec::with_capacity(self.palette.len()), i32::MAX);
        for p in &self.palette {
            let (mut dn, mut df) = (0, 0);
            for c in 0..3 {
                let (a, b) = (lo[c], lo[c] + 7);
                let d = if p[c] < a {
                    a - p[c]
                } else if p[c] > b {
                    p[c] - b
                } else {
                    0
                };
                let f = (p[c] - a).abs().max((p[c] - b).abs());
                dn += d * d;
                df += f * f;
            }
            near.push(dn);
            far = far.min(df);
        }
        (0..self.palette.len())
            .filter(|&i| near[i] <= far)
            .map(|i| i as u8)
            .collect()
    }

    fn find(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let cell = ((r as usize >> 3) << 10) | ((g as usize >> 3) << 5) | (b as usize >> 3);
        if self.cells[cell].is_none() {
            self.cells[cell] = Some(self.candidates(cell));
        }
        let (r, g, b) = (r as i32, g as i32, b as i32);
        let mut best = (i32::MAX, 0u8);
        for &i in self.cells[cell].as_deref().expect("filled above") {
            let p = self.palette[i as usize];
            let d = (p[0] - r).pow(2) + (p[1] - g).pow(2) + (p[2] - b).pow(2);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
}

/// The delay of frame `k` in centiseconds at `fps`, so that frame k starts at round(100 k / fps)
/// cs: the sequence keeps its rate over any stretch although each delay is whole (at least 1).
pub fn delay_cs(k: usize, fps: f64) -> u16 {
    let at = |k: usize| (100.0 * k as f64 / fps).round();
    (at(k + 1) - at(k)).clamp(1.0, 65535.0) as u16
}

/// A frame quantised and LZW-compressed (made in parallel, written in order).
pub struct GifFrame(gif::Frame<'static>);

/// Quantises and compresses frame `k` of an image: with the sequence's palette when it has one
/// (global), else with its own.
pub fn quantize(
    img: &RgbaImage,
    k: usize,
    fps: f64,
    global: Option<&Palette>,
    alpha: bool,
    dither: bool,
) -> GifFrame {
    let own;
    let palette = match global {
        Some(p) => p,
        None => {
            own = Palette::learn(img.as_raw(), alpha);
            &own
        }
    };
    let (w, h) = (
        img.width().min(65535) as u16,
        img.height().min(65535) as u16,
    );
    let indices = palette.indices(img, dither);
    let mut f = match global {
        Some(_) => gif::Frame::from_indexed_pixels(w, h, indices, palette.transparent),
        None => {
            gif::Frame::from_palette_pixels(w, h, indices, palette.table(), palette.transparent)
        }
    };
    f.delay = delay_cs(k, fps);
    f.dispose = gif::DisposalMethod::Background;
    f.make_lzw_pre_encoded();
    GifFrame(f)
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason: e.to_string(),
    }
}

struct GifState {
    path: PathBuf,
    global: Option<Vec<u8>>,
    encoder: Option<gif::Encoder<Output>>,
}

/// Starts the writer of a GIF at `path` (looping forever), with the global palette's table if
/// there is one.
pub fn writer(path: &Path, global: Option<&Palette>) -> Worker<GifFrame> {
    let state = GifState {
        path: path.to_path_buf(),
        global: global.map(|p| p.table()),
        encoder: None,
    };
    Worker::spawn(
        state,
        |s: &mut GifState, frame: GifFrame| {
            let path = s.path.clone();
            if s.encoder.is_none() {
                let out = Output::create(&path)
                    .map_err(|e| write_err(&path, warpmorph_core::fmt::io_reason(&e)))?;
                let table = s.global.as_deref().unwrap_or(&[]);
                let mut enc = gif::Encoder::new(out, frame.0.width, frame.0.height, table)
                    .map_err(|e| write_err(&path, e))?;
                enc.set_repeat(gif::Repeat::Infinite)
                    .map_err(|e| write_err(&path, e))?;
                s.encoder = Some(enc);
            }
            s.encoder
                .as_mut()
                .expect("created above")
                .write_lzw_pre_encoded_frame(&frame.0)
                .map_err(|e| write_err(&path, e))
        },
        |s: GifState| {
            let path = s.path;
            let Some(enc) = s.encoder else {
                return Err(write_err(&path, "no frames"));
            };
            let mut out = enc.into_inner().map_err(|e| write_err(&path, e))?;
            out.flush()
                .map_err(|e| write_err(&path, warpmorph_core::fmt::io_reason(&e)))?;
            out.commit()
                .map_err(|e| write_err(&path, warpmorph_core::fmt::io_reason(&e)))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_keep_the_rate_over_the_sequence() {
        // 30 fps: 3.33 cs a frame; every 3 frames take exactly 10 cs.
        let d: Vec<u16> = (0..30).map(|k| delay_cs(k, 30.0)).collect();
        assert_eq!(d.iter().map(|&x| x as u32).sum::<u32>(), 100);
        assert!(d.iter().all(|&x| x == 3 || x == 4));
        assert_eq!((0..25).map(|k| delay_cs(k, 25.0) as u32).sum::<u32>(), 100);
        assert!((0..25).all(|k| delay_cs(k, 25.0) == 4));
    }

    #[test]
    fn nearest_colours_are_exact() {
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (rng >> 33) as u8
        };
        let rgb: Vec<u8> = (0..3 * 200).map(|_| next()).collect();
        let mut near = Nearest::new(&rgb);
        for _ in 0..20000 {
            let (r, g, b) = (next(), next(), next());
            let d = |i: usize| {
                (0..3)
                    .map(|c| (rgb[3 * i + c] as i32 - [r, g, b][c] as i32).pow(2))
                    .sum::<i32>()
            };
            let best = (0..200).min_by_key(|&i| (d(i), i)).unwrap();
            assert_eq!(near.find(r, g, b) as usize, best);
        }
    }

    #[test]
    fn dithering_keeps_the_mean_colour_of_a_flat_area() {
        // A flat grey that the palette (black and white only) cannot hold: dithered, the mean
        // of the indices' colours is the grey; undithered, it snaps to black or white.
        let mut train = Vec::new();
        for v in [0u8, 255] {
            for _ in 0..500 {
                train.extend_from_slice(&[v, v, v, 255]);
            }
        }
        let p = Palette::learn_colours(&train, false, 2);
        let img = RgbaImage::from_pixel(32, 32, image::Rgba([100, 100, 100, 255]));
        let mean = |idx: &[u8]| {
            idx.iter()
                .map(|&i| p.rgb[3 * i as usize] as f64)
                .sum::<f64>()
                / idx.len() as f64
        };
        let flat = mean(&p.indices(&img, false));
        let dithered = mean(&p.indices(&img, true));
        assert!((dithered - 100.0).abs() < 6.0, "dithered mean {dithered}");
        assert!((flat - 100.0).abs() > 20.0, "flat mean {flat}");
    }
}
