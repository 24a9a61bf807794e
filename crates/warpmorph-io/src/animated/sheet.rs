//! Contact sheets: evenly spaced frames of a sequence as thumbnails in a grid, each labelled
//! with its frame number, on the background colour. Only the thumbnails are kept while the
//! sequence is written.

use crate::image::{Encoding, ImageIoError};
use image::{Rgba, RgbaImage};
use std::path::PathBuf;

/// A contact sheet to write.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetSpec {
    /// The PNG file.
    pub path: PathBuf,
    /// Thumbnails per row.
    pub cols: usize,
    /// Frames shown (evenly spaced over the frames written, both ends included).
    pub count: usize,
    /// Widest the sheet gets, in pixels (thumbnails shrink to fit; never enlarged).
    pub max_width: u32,
}

impl SheetSpec {
    /// A sheet of 16 frames in 4 columns, at most 2048 pixels wide.
    pub fn new(path: impl Into<PathBuf>) -> SheetSpec {
        SheetSpec {
            path: path.into(),
            cols: 4,
            count: 16,
            max_width: 2048,
        }
    }
}

/// Pixels between tiles and round the sheet.
const GAP: u32 = 6;

/// The layout of a sheet of frames `w` x `h`.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The frames shown, in order.
    pub frames: Vec<usize>,
    /// Columns and rows.
    pub grid: (usize, usize),
    /// Thumbnail size.
    pub thumb: (u32, u32),
    /// Scale of the digits (each 3x5 cells of this many pixels).
    pub digit: u32,
    /// Height of a tile: the thumbnail and its label strip.
    pub tile_h: u32,
    /// Size of the sheet.
    pub size: (u32, u32),
}

impl Layout {
    /// Where the frames `first..=last` of `w` x `h` go on the sheet.
    pub fn new(spec: &SheetSpec, first: usize, last: usize, w: u32, h: u32) -> Layout {
        let n = last - first + 1;
        let m = spec.count.clamp(1, n);
        let frames: Vec<usize> = if m == 1 {
            vec![first]
        } else {
            (0..m)
                .map(|j| first + ((j * (n - 1)) as f64 / (m - 1) as f64).round() as usize)
                .collect()
        };
        let cols = spec.cols.clamp(1, m);
        let rows = m.div_ceil(cols);
        let room = spec.max_width.saturating_sub(GAP * (cols as u32 + 1)) / cols as u32;
        let tw = w.min(room.max(8));
        let th = ((h as f64 * tw as f64 / w as f64).round() as u32).max(1);
        let digit = (tw / 80).clamp(1, 4);
        let tile_h = th + 7 * digit + 2;
        let size = (
            GAP + cols as u32 * (tw + GAP),
            GAP + rows as u32 * (tile_h + GAP),
        );
        Layout {
            frames,
            grid: (cols, rows),
            thumb: (tw, th),
            digit,
            tile_h,
            size,
        }
    }

    /// The place on the sheet of the `j`-th frame shown.
    pub fn origin(&self, j: usize) -> (u32, u32) {
        let (c, r) = ((j % self.grid.0) as u32, (j / self.grid.0) as u32);
        (
            GAP + c * (self.thumb.0 + GAP),
            GAP + r * (self.tile_h + GAP),
        )
    }

    /// The frame's thumbnail (alpha flattened onto `matte`), if the frame is on the sheet.
    pub fn thumbnail(&self, k: usize, img: &RgbaImage, matte: [u8; 3]) -> Option<RgbaImage> {
        self.frames.binary_search(&k).ok()?;
        let flat = RgbaImage::from_raw(
            img.width(),
            img.height(),
            super::flatten_rgb(img, matte)
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
        )
        .expect("same size");
        Some(if flat.dimensions() == self.thumb {
            flat
        } else {
            image::imageops::resize(
                &flat,
                self.thumb.0,
                self.thumb.1,
                image::imageops::FilterType::Triangle,
            )
        })
    }
}

/// Writes `number` at (x, y) in digits `s` pixels a cell.
fn draw_number(sheet: &mut RgbaImage, number: usize, x: u32, y: u32, s: u32, ink: Rgba<u8>) {
    for (i, ch) in number.to_string().bytes().enumerate() {
        let glyph = warpmorph_core::glyphs::DIGITS[(ch - b'0') as usize];
        let x0 = x + i as u32 * 4 * s;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    for dy in 0..s {
                        for dx in 0..s {
                            let (px, py) = (x0 + col * s + dx, y + row as u32 * s + dy);
                            if px < sheet.width() && py < sheet.height() {
                                sheet.put_pixel(px, py, ink);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Puts the thumbnails (in the layout's order) on a sheet with their frame numbers.
pub fn compose(layout: &Layout, thumbs: &[RgbaImage], matte: [u8; 3]) -> RgbaImage {
    let [r, g, b] = matte;
    let mut sheet = RgbaImage::from_pixel(layout.size.0, layout.size.1, Rgba([r, g, b, 255]));
    let luma = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
    let ink = if luma > 128.0 {
        Rgba([0, 0, 0, 255])
    } else {
        Rgba([255, 255, 255, 255])
    };
    for (j, (k, t)) in layout.frames.iter().zip(thumbs).enumerate() {
        let (x, y) = layout.origin(j);
        image::imageops::replace(&mut sheet, t, x as i64, y as i64);
        draw_number(&mut sheet, *k, x, y + layout.thumb.1 + 2, layout.digit, ink);
    }
    sheet
}

/// Writes the sheet as an RGB PNG, atomically.
pub fn save(spec: &SheetSpec, sheet: &RgbaImage) -> Result<(), ImageIoError> {
    crate::image::save(&spec.path, sheet, Encoding::png(false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_evenly_spaced_with_both_ends() {
        let spec = SheetSpec::new("s.png");
        let l = Layout::new(&spec, 0, 59, 100, 50);
        assert_eq!(l.frames.len(), 16);
        assert_eq!((l.frames[0], l.frames[15]), (0, 59));
        assert_eq!(l.frames[5], 20);
        assert_eq!(l.grid, (4, 4));
        let few = Layout::new(&spec, 10, 12, 100, 50);
        assert_eq!(few.frames, vec![10, 11, 12]);
        assert_eq!(few.grid, (3, 1));
    }

    #[test]
    fn wide_frames_shrink_to_the_sheet_width() {
        let spec = SheetSpec::new("s.png");
        let l = Layout::new(&spec, 0, 99, 1920, 1080);
        assert!(l.size.0 <= 2048);
        assert_eq!(l.thumb.0, (2048 - 5 * GAP) / 4);
        assert_eq!(
            l.thumb.1,
            (1080.0 * l.thumb.0 as f64 / 1920.0).round() as u32
        );
    }

    #[test]
    fn numbers_are_drawn_under_their_thumbnails() {
        let spec = SheetSpec {
            cols: 2,
            count: 2,
            ..SheetSpec::new("s.png")
        };
        let l = Layout::new(&spec, 0, 1, 20, 10);
        let t = vec![RgbaImage::from_pixel(20, 10, Rgba([255, 0, 0, 255])); 2];
        let s = compose(&l, &t, [255, 255, 255]);
        assert_eq!(s.get_pixel(GAP, GAP).0, [255, 0, 0, 255]);
        // The "0" under the first tile: its top row is ink.
        assert_eq!(s.get_pixel(GAP, GAP + 10 + 2).0, [0, 0, 0, 255]);
        // The "1" under the second: its top-left cell is not ink, its top middle is.
        let (x, y) = l.origin(1);
        assert_eq!(s.get_pixel(x, y + 12).0, [255, 255, 255, 255]);
        assert_eq!(s.get_pixel(x + 1, y + 12).0, [0, 0, 0, 255]);
    }
}
