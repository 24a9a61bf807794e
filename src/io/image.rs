//! Reading images (every format the image crate decodes, with size limits) and writing PNGs
//! atomically.

use super::atomic::write_atomic;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, ImageReader, Limits, RgbaImage};
use std::path::Path;

/// Largest accepted width or height, in pixels.
pub const MAX_SIDE: u32 = 30_000;
/// Largest decoder allocation, in bytes.
pub const MAX_ALLOC: u64 = 2 << 30;

/// An image that could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImageIoError {
    /// Opening, decoding or a limit failed.
    #[error("{file}: cannot read image: {reason}")]
    Read {
        /// The file.
        file: String,
        /// What went wrong.
        reason: String,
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
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The pixels, converted to RGBA8.
    pub image: RgbaImage,
    /// Whether the file's colour type has alpha.
    pub has_alpha: bool,
}

/// Decodes an image file of any supported format; gray, RGB, RGBA and 16-bit are converted to
/// RGBA8. Headers beyond [`MAX_SIDE`] or allocations beyond [`MAX_ALLOC`] are refused before
/// any pixel memory is allocated.
pub fn load(path: &Path) -> Result<Loaded, ImageIoError> {
    let file = path.display().to_string();
    let read_err = |reason: String| ImageIoError::Read {
        file: file.clone(),
        reason,
    };
    let mut reader = ImageReader::open(path)
        .map_err(|e| read_err(e.to_string()))?
        .with_guessed_format()
        .map_err(|e| read_err(e.to_string()))?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_ALLOC);
    reader.limits(limits);
    if reader.format().is_none() {
        return Err(read_err("not an image format warpmorph can decode".into()));
    }
    let img = reader.decode().map_err(|e| read_err(e.to_string()))?;
    Ok(Loaded {
        has_alpha: img.color().has_alpha(),
        image: img.into_rgba8(),
    })
}

/// Encodes `img` as PNG: RGBA when `alpha`, else RGB. Fast deflate, adaptive filtering.
pub fn encode_png(img: &RgbaImage, alpha: bool) -> Result<Vec<u8>, image::ImageError> {
    let mut out = Vec::with_capacity(img.as_raw().len() / 2);
    let enc = PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive);
    if alpha {
        enc.write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgba8,
        )?;
    } else {
        let rgb: Vec<u8> = img
            .as_raw()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        enc.write_image(
            &rgb,
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )?;
    }
    Ok(out)
}

/// Writes `img` as a PNG at `path` atomically (temporary file, then rename).
pub fn save_png(path: &Path, img: &RgbaImage, alpha: bool) -> Result<(), ImageIoError> {
    let write_err = |reason: String| ImageIoError::Write {
        file: path.display().to_string(),
        reason,
    };
    let bytes = encode_png(img, alpha).map_err(|e| write_err(e.to_string()))?;
    write_atomic(path, &bytes).map_err(|e| write_err(e.to_string()))
}
