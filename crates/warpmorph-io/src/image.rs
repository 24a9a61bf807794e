//! Reading images (every format the image crate decodes without native libraries, with a pixel
//! limit checked before any pixel memory is allocated, turned the way viewers show them) and
//! writing PNG or JPEG atomically.

use super::atomic::Output;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{DynamicImage, ImageDecoder, ImageEncoder, ImageReader, Limits, RgbaImage};
use std::io::{Cursor, Write};
use std::path::Path;

pub use warpmorph_core::limits::DEFAULT_MAX_PIXELS;

/// An image that could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImageIoError {
    /// Opening or decoding failed.
    #[error("{file}: cannot read image: {reason}")]
    Read {
        /// The file.
        file: String,
        /// What went wrong.
        reason: String,
    },
    /// The image is larger than allowed.
    #[error(
        "{file}: the image is {width}x{height} = {pixels} pixels, over the limit of {limit} pixels (raise it with --max-pixels)"
    )]
    TooLarge {
        /// The file.
        file: String,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// width x height.
        pixels: u64,
        /// The limit.
        limit: u64,
    },
    /// Encoding or writing failed.
    #[error("{file}: cannot write: {reason}")]
    Write {
        /// The file.
        file: String,
        /// What went wrong.
        reason: String,
    },
}

/// A decoded image in RGBA8 with whether its file had an alpha channel.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("g.png");
/// image::GrayImage::from_pixel(2, 2, image::Luma([7])).save(&path).unwrap();
/// let l = warpmorph_io::load(&path).unwrap();
/// assert_eq!(l.image.get_pixel(0, 0).0, [7, 7, 7, 255]);
/// assert!(!l.has_alpha);
/// ```
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The pixels, converted to RGBA8 and turned as its EXIF orientation says.
    pub image: RgbaImage,
    /// Whether the file's colour type has alpha.
    pub has_alpha: bool,
}

/// An image error as a short phrase: decoder internals (Rust debug dumps) left out.
fn reason(e: &image::ImageError) -> String {
    use image::ImageError as E;
    let text = match e {
        E::IoError(io) => return warpmorph_core::fmt::io_reason(io),
        E::Decoding(d) => {
            let d = d.to_string();
            let d = d.strip_prefix("Format error decoding ").unwrap_or(&d);
            format!("damaged or not a valid image ({})", d.trim_end_matches('.'))
        }
        E::Unsupported(u) => format!("unsupported: {u}"),
        E::Limits(l) => format!("over a decoding limit ({l})"),
        other => other.to_string(),
    };
    strip_debug(&text)
}

/// `text` without `{ … }` groups (debug dumps), shortened to one line.
fn strip_debug(text: &str) -> String {
    let mut out = String::new();
    let mut depth = 0usize;
    for c in text.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            '\n' | '\r' if depth == 0 => out.push(' '),
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    warpmorph_core::fmt::shorten_to(&out.split_whitespace().collect::<Vec<_>>().join(" "), 160)
}

/// The file's name for messages and its bytes (`-`: standard input).
fn read(path: &Path) -> Result<(String, Vec<u8>), ImageIoError> {
    let file = warpmorph_core::fmt::display_name(path);
    let bytes = super::read_bytes(path).map_err(|e| ImageIoError::Read {
        file: file.clone(),
        reason: warpmorph_core::fmt::io_reason(&e),
    })?;
    Ok((file, bytes))
}

/// The decoder of an image file's bytes, its format guessed from them.
fn decoder<'a>(file: &str, bytes: &'a [u8]) -> Result<impl ImageDecoder + 'a, ImageIoError> {
    let read_err = |reason: String| ImageIoError::Read {
        file: file.to_string(),
        reason,
    };
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| read_err(warpmorph_core::fmt::io_reason(&e)))?;
    if reader.format().is_none() {
        return Err(read_err("not an image format warpmorph can decode".into()));
    }
    reader.into_decoder().map_err(|e| read_err(reason(&e)))
}

/// Decodes an image file of any supported format (`-` reads standard input); gray, RGB, RGBA and
/// 16-bit are converted to RGBA8 and the EXIF orientation is applied. Images of more than
/// `max_pixels` pixels are refused from their header, before any pixel memory is allocated.
pub fn load_limited(path: &Path, max_pixels: u64) -> Result<Loaded, ImageIoError> {
    let (file, bytes) = read(path)?;
    let read_err = |reason: String| ImageIoError::Read {
        file: file.clone(),
        reason,
    };
    let mut decoder = decoder(&file, &bytes)?;
    let (width, height) = decoder.dimensions();
    let pixels = width as u64 * height as u64;
    if pixels > max_pixels {
        return Err(ImageIoError::TooLarge {
            file,
            width,
            height,
            pixels,
            limit: max_pixels,
        });
    }
    if pixels == 0 {
        return Err(read_err("the image has no pixels".into()));
    }
    // The decoded buffer (at most 16 bytes a pixel) and the RGBA8 copy.
    let need = pixels.saturating_mul(16).saturating_add(1 << 20);
    if !warpmorph_core::limits::can_allocate(need) {
        return Err(read_err(format!(
            "decoding its {width}x{height} pixels needs {} of memory, which cannot be had",
            warpmorph_core::fmt::gigabytes(need)
        )));
    }
    let mut limits = Limits::default();
    limits.max_alloc = Some(need);
    decoder
        .set_limits(limits)
        .map_err(|e| read_err(reason(&e)))?;
    let orientation = decoder.orientation().ok();
    let has_alpha = decoder.color_type().has_alpha();
    let mut img = DynamicImage::from_decoder(decoder).map_err(|e| read_err(reason(&e)))?;
    if let Some(o) = orientation {
        img.apply_orientation(o);
    }
    Ok(Loaded {
        has_alpha,
        image: img.into_rgba8(),
    })
}

/// [`load_limited`] with [`DEFAULT_MAX_PIXELS`].
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("i.png");
/// let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([1, 2, 3, 255]));
/// warpmorph_io::save(&path, &img, warpmorph_io::Encoding::png(false)).unwrap();
/// let back = warpmorph_io::load(&path).unwrap();
/// assert_eq!(back.image, img);
/// assert!(!back.has_alpha);
/// ```
pub fn load(path: &Path) -> Result<Loaded, ImageIoError> {
    load_limited(path, DEFAULT_MAX_PIXELS)
}

/// The size of an image from its header (EXIF orientation applied), without decoding it.
pub fn dimensions(path: &Path) -> Result<(u32, u32), ImageIoError> {
    let (file, bytes) = read(path)?;
    let mut decoder = decoder(&file, &bytes)?;
    let (w, h) = decoder.dimensions();
    use image::metadata::Orientation as O;
    Ok(match decoder.orientation().ok() {
        Some(O::Rotate90 | O::Rotate270 | O::Rotate90FlipH | O::Rotate270FlipH) => (h, w),
        _ => (w, h),
    })
}

/// The encoded formats images are written in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Format {
    /// PNG, lossless; RGB or RGBA.
    Png,
    /// JPEG at a quality (1-100); alpha is flattened onto a background.
    Jpeg {
        /// 1 to 100.
        quality: u8,
    },
}

/// How an image is written.
///
/// ```
/// use warpmorph_io::image::Format;
/// let jpeg = warpmorph_io::Encoding { format: Format::Jpeg { quality: 90 }, alpha: false, background: [255, 255, 255] };
/// assert!(!jpeg.alpha);
/// assert!(warpmorph_io::Encoding::png(true).alpha);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoding {
    /// The format.
    pub format: Format,
    /// PNG: keep the alpha channel (RGBA) rather than write RGB.
    pub alpha: bool,
    /// JPEG: the straight RGB colour alpha is flattened onto.
    pub background: [u8; 3],
}

impl Encoding {
    /// A PNG, RGBA when `alpha`, else RGB.
    pub fn png(alpha: bool) -> Encoding {
        Encoding {
            format: Format::Png,
            alpha,
            background: [255, 255, 255],
        }
    }
}

/// Which raster format a file name asks for: `.png` (or no extension, or `-`) is PNG, `.jpg` and
/// `.jpeg` JPEG; `None` for any other extension.
pub fn format_for(path: &Path, quality: u8) -> Option<Format> {
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        None | Some("png") => Some(Format::Png),
        Some("jpg" | "jpeg") => Some(Format::Jpeg { quality }),
        _ => None,
    }
}

/// Encodes `img`: PNG (fast deflate, adaptive filtering), RGBA when `enc.alpha`, else RGB; or
/// JPEG with alpha flattened onto the background.
pub fn encode(img: &RgbaImage, enc: Encoding) -> Result<Vec<u8>, image::ImageError> {
    let mut out = Vec::with_capacity(img.as_raw().len() / 2);
    match enc.format {
        Format::Png => {
            let e =
                PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive);
            if enc.alpha {
                e.write_image(
                    img.as_raw(),
                    img.width(),
                    img.height(),
                    image::ExtendedColorType::Rgba8,
                )?;
            } else {
                let rgb = rgb_bytes(img);
                e.write_image(
                    &rgb,
                    img.width(),
                    img.height(),
                    image::ExtendedColorType::Rgb8,
                )?;
            }
        }
        Format::Jpeg { quality } => {
            let bg = enc.background.map(|c| c as u32);
            let rgb: Vec<u8> = img
                .as_raw()
                .chunks_exact(4)
                .flat_map(|p| {
                    let a = p[3] as u32;
                    [0, 1, 2].map(|c| ((p[c] as u32 * a + bg[c] * (255 - a) + 127) / 255) as u8)
                })
                .collect();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality.clamp(1, 100))
                .write_image(
                    &rgb,
                    img.width(),
                    img.height(),
                    image::ExtendedColorType::Rgb8,
                )?;
        }
    }
    Ok(out)
}

/// [`encode`] as PNG.
pub fn encode_png(img: &RgbaImage, alpha: bool) -> Result<Vec<u8>, image::ImageError> {
    encode(img, Encoding::png(alpha))
}

/// Writes `img` at `path` atomically (see [`super::atomic`]).
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("i.png");
/// let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([1, 2, 3, 128]));
/// warpmorph_io::save(&path, &img, warpmorph_io::Encoding::png(true)).unwrap();
/// assert_eq!(warpmorph_io::load(&path).unwrap().image, img);
/// let e = warpmorph_io::save(&dir.path().join("no/such/dir/i.png"), &img, warpmorph_io::Encoding::png(true));
/// assert!(e.is_err());
/// ```
pub fn save(path: &Path, img: &RgbaImage, enc: Encoding) -> Result<(), ImageIoError> {
    let write_err = |reason: String| ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason,
    };
    let bytes = encode(img, enc).map_err(|e| write_err(reason(&e)))?;
    let mut o = Output::create(path).map_err(|e| write_err(warpmorph_core::fmt::io_reason(&e)))?;
    o.write_all(&bytes)
        .map_err(|e| write_err(warpmorph_core::fmt::io_reason(&e)))?;
    o.commit()
        .map_err(|e| write_err(warpmorph_core::fmt::io_reason(&e)))
}

/// The RGB bytes of an image, its alpha dropped.
pub fn rgb_bytes(img: &RgbaImage) -> Vec<u8> {
    img.as_raw()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// [`save`] as PNG.
pub fn save_png(path: &Path, img: &RgbaImage, alpha: bool) -> Result<(), ImageIoError> {
    save(path, img, Encoding::png(alpha))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_dumps_are_left_out_of_messages() {
        let s = strip_debug(
            "Format error decoding Png: ChunkType { type: IEND, critical: true } chunk appeared",
        );
        assert_eq!(s, "Format error decoding Png: ChunkType chunk appeared");
    }

    #[test]
    fn jpeg_flattens_alpha_onto_the_background() {
        let img = RgbaImage::from_pixel(8, 8, image::Rgba([255, 0, 0, 0]));
        let bytes = encode(
            &img,
            Encoding {
                format: Format::Jpeg { quality: 95 },
                alpha: false,
                background: [0, 0, 255],
            },
        )
        .unwrap();
        let back = image::load_from_memory(&bytes).unwrap().to_rgb8();
        let p = back.get_pixel(4, 4);
        assert!(p[2] > 240 && p[0] < 15, "{p:?}");
    }
}
