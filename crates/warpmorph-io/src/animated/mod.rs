//! The animated outputs of a frame sequence: GIF, APNG, video (through ffmpeg) and a contact
//! sheet. The sequence writer renders frames a few at a time in parallel; what each output
//! needs of a frame (GIF quantisation and compression, a thumbnail) is made in that parallel
//! step, and the encoders that must take frames in order run on their own threads behind short
//! queues, so encoding overlaps the rendering of the next frames and memory stays bounded.

pub mod apng;
pub mod gif;
pub mod sheet;
pub mod video;
pub mod worker;
pub mod yuv;

use crate::image::ImageIoError;
use image::RgbaImage;
use std::path::PathBuf;
use std::sync::Arc;
use worker::Worker;

/// RGB bytes of an image with its (straight) alpha composited over `matte`; opaque pixels
/// keep their colour exactly.
pub fn flatten_rgb(img: &RgbaImage, matte: [u8; 3]) -> Vec<u8> {
    let mut out = Vec::with_capacity(img.as_raw().len() / 4 * 3);
    for p in img.as_raw().chunks_exact(4) {
        out.extend_from_slice(&over_matte(p, matte));
    }
    out
}

/// One RGBA pixel's colour composited over `matte` (exact when opaque).
#[inline]
pub(crate) fn over_matte(p: &[u8], matte: [u8; 3]) -> [u8; 3] {
    let a = p[3] as u32;
    if a == 255 {
        return [p[0], p[1], p[2]];
    }
    [0, 1, 2].map(|c| ((p[c] as u32 * a + matte[c] as u32 * (255 - a) + 127) / 255) as u8)
}

/// What the animated outputs of a sequence are.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// An animated GIF.
    pub gif: Option<PathBuf>,
    /// How the GIF is made.
    pub gif_options: gif::GifOptions,
    /// An animated PNG.
    pub apng: Option<PathBuf>,
    /// A video.
    pub video: Option<video::VideoSpec>,
    /// A contact sheet.
    pub sheet: Option<sheet::SheetSpec>,
    /// What alpha is flattened onto in the video and the sheet (and odd sizes padded with).
    pub matte: [u8; 3],
}

impl Outputs {
    /// Whether any animated output is asked for.
    pub fn any(&self) -> bool {
        self.gif.is_some() || self.apng.is_some() || self.video.is_some() || self.sheet.is_some()
    }

    /// Checks every output before any work: files can be written, the video can be made.
    pub fn check(&self) -> Result<(), ImageIoError> {
        let writable = |p: &PathBuf| {
            crate::atomic::check_writable(p).map_err(|e| ImageIoError::Write {
                file: warpmorph_core::fmt::display_name(p),
                reason: warpmorph_core::fmt::io_reason(&e),
            })
        };
        for p in [&self.gif, &self.apng].into_iter().flatten() {
            writable(p)?;
        }
        if let Some(s) = &self.sheet {
            if s.cols == 0 || s.count == 0 {
                return Err(ImageIoError::Write {
                    file: warpmorph_core::fmt::display_name(&s.path),
                    reason: "a sheet needs at least one column and one frame".into(),
                });
            }
            writable(&s.path)?;
        }
        if let Some(v) = &self.video {
            video::check(v)?;
        }
        Ok(())
    }
}

/// What one frame gives the animated outputs (made in the parallel step).
pub struct Piece {
    k: usize,
    image: Arc<RgbaImage>,
    gif: Option<gif::GifFrame>,
    thumb: Option<RgbaImage>,
    video: Option<video::Frame>,
}

/// The open animated outputs of one sequence write.
pub struct Animated {
    outputs: Outputs,
    fps: f64,
    alpha: bool,
    first: usize,
    last: usize,
    palette: Option<gif::Palette>,
    gif: Option<Worker<gif::GifFrame>>,
    apng: Option<Worker<(usize, Arc<RgbaImage>)>>,
    video: Option<Worker<video::Frame>>,
    /// The sheet's layout, made with the first frame (its size), and the thumbnails so far.
    layout: std::sync::OnceLock<sheet::Layout>,
    thumbs: Vec<RgbaImage>,
}

impl Animated {
    /// Opens the outputs of frames `first..=last` at `fps` (RGBA when `alpha`); `palette` is
    /// the GIF's global palette when it has one. The outputs are those [`Outputs::check`]
    /// accepted (the video's codec is taken from its extension here, not checked again).
    pub fn open(
        outputs: &Outputs,
        fps: f64,
        alpha: bool,
        (first, last): (usize, usize),
        palette: Option<gif::Palette>,
    ) -> Result<Animated, ImageIoError> {
        let codec = match &outputs.video {
            Some(v) => Some(
                video::Codec::of(&v.path).ok_or_else(|| ImageIoError::Write {
                    file: warpmorph_core::fmt::display_name(&v.path),
                    reason: "cannot tell the video codec from the extension".into(),
                })?,
            ),
            None => None,
        };
        Ok(Animated {
            gif: outputs
                .gif
                .as_ref()
                .map(|p| gif::writer(p, palette.as_ref())),
            apng: outputs
                .apng
                .as_ref()
                .map(|p| apng::writer(p, last - first + 1, alpha, fps)),
            video: outputs
                .video
                .as_ref()
                .zip(codec)
                .map(|(v, c)| video::writer(v, c, fps)),
            layout: std::sync::OnceLock::new(),
            thumbs: Vec::new(),
            outputs: outputs.clone(),
            fps,
            alpha,
            first,
            last,
            palette,
        })
    }

    /// Makes frame `k`'s piece (in parallel with other frames').
    pub fn piece(&self, k: usize, image: RgbaImage) -> Piece {
        let gif = self.outputs.gif.as_ref().map(|_| {
            gif::quantize(
                &image,
                k,
                self.fps,
                self.palette.as_ref(),
                self.alpha,
                self.outputs.gif_options.dither,
            )
        });
        let thumb = self.outputs.sheet.as_ref().and_then(|s| {
            self.layout
                .get_or_init(|| {
                    sheet::Layout::new(s, self.first, self.last, image.width(), image.height())
                })
                .thumbnail(k, &image, self.outputs.matte)
        });
        let video = self
            .video
            .as_ref()
            .map(|_| (image.dimensions(), yuv::yuv420(&image, self.outputs.matte)));
        Piece {
            k,
            image: Arc::new(image),
            gif,
            thumb,
            video,
        }
    }

    /// Hands a piece to the outputs (in frame order).
    pub fn push(&mut self, piece: Piece) -> Result<(), ImageIoError> {
        if let (Some(w), Some(g)) = (self.gif.as_mut(), piece.gif) {
            w.send(g)?;
        }
        if let Some(w) = self.apng.as_mut() {
            w.send((piece.k, piece.image.clone()))?;
        }
        if let (Some(w), Some(v)) = (self.video.as_mut(), piece.video) {
            w.send(v)?;
        }
        if let Some(t) = piece.thumb {
            self.thumbs.push(t);
        }
        Ok(())
    }

    /// Finishes every output and puts it in place.
    pub fn finish(self) -> Result<(), ImageIoError> {
        for w in [self.gif.map(Worker::finish), self.apng.map(Worker::finish)]
            .into_iter()
            .flatten()
        {
            w?;
        }
        if let Some(w) = self.video {
            w.finish()?;
        }
        if let (Some(spec), Some(layout)) = (&self.outputs.sheet, self.layout.get()) {
            sheet::save(
                spec,
                &sheet::compose(layout, &self.thumbs, self.outputs.matte),
            )?;
        }
        Ok(())
    }
}
