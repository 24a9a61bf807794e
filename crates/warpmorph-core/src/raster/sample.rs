//! Sampling a source image at a real position: filters, edge modes and premultiplied texels.
//!
//! Positions are in pixels with pixel centres at integer coordinates. Values are premultiplied RGBA
//! in f32 on the 0..=255 scale, so no precision is lost between sampling, blending and the final
//! rounding to 8 bits.

use image::RgbaImage;
use std::fmt;
use std::str::FromStr;

/// Premultiplied RGBA on the 0..=255 scale.
pub(crate) type Rgbaf = [f32; 4];

/// The reconstruction filter used to read between pixel centres.
///
/// ```
/// use warpmorph_core::Filter;
/// assert_eq!("bicubic".parse::<Filter>().unwrap(), Filter::Bicubic);
/// assert_eq!(Filter::default(), Filter::Bilinear);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// The nearest pixel centre.
    Nearest,
    /// Bilinear interpolation of the 2x2 neighbourhood.
    #[default]
    Bilinear,
    /// Bicubic convolution (Catmull-Rom, Keys a = -0.5) of the 4x4 neighbourhood.
    Bicubic,
}

/// What a sample reads beyond the image edge.
///
/// ```
/// use warpmorph_core::EdgeMode;
/// assert_eq!("reflect".parse::<EdgeMode>().unwrap(), EdgeMode::Reflect);
/// assert_eq!(EdgeMode::default(), EdgeMode::Clamp);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EdgeMode {
    /// The nearest edge pixel (OpenCV BORDER_REPLICATE, scikit-image `edge`).
    #[default]
    Clamp,
    /// Fully transparent black.
    Transparent,
    /// The image mirrored about its edge pixels: `c b | a b c d | c b` (OpenCV BORDER_REFLECT_101,
    /// scikit-image `mirror`).
    Reflect,
}

macro_rules! named_enum {
    ($ty:ty, $what:literal, $($name:literal => $val:expr),+) => {
        impl FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($name => Ok($val),)+
                    _ => Err(format!(concat!("unknown ", $what, " '{}' (use {})"), s,
                        [$($name),+].join(", "))),
                }
            }
        }
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                $(if *self == $val { return f.write_str($name); })+
                unreachable!()
            }
        }
    };
}
named_enum!(Filter, "filter", "nearest" => Filter::Nearest, "bilinear" => Filter::Bilinear, "bicubic" => Filter::Bicubic);
named_enum!(EdgeMode, "edge mode", "clamp" => EdgeMode::Clamp, "transparent" => EdgeMode::Transparent, "reflect" => EdgeMode::Reflect);

/// Storage of source pixels for fast sampling.
pub(crate) trait Texels: Sync {
    /// Premultiplied value of pixel index `i` (row-major).
    fn texel(&self, i: usize) -> Rgbaf;
}

/// An opaque image read straight from its RGBA8 bytes (premultiplied equals straight).
pub(crate) struct OpaqueTexels<'a>(pub &'a [u8]);

impl Texels for OpaqueTexels<'_> {
    #[inline(always)]
    fn texel(&self, i: usize) -> Rgbaf {
        let p = &self.0[i * 4..i * 4 + 4];
        [p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32]
    }
}

/// An image with alpha, premultiplied once into f32.
pub(crate) struct PremulTexels(pub Vec<Rgbaf>);

impl PremulTexels {
    /// Premultiplies an RGBA8 image.
    pub(crate) fn new(img: &RgbaImage) -> Self {
        PremulTexels(
            img.pixels()
                .map(|p| {
                    let a = p[3] as f32 / 255.0;
                    [
                        p[0] as f32 * a,
                        p[1] as f32 * a,
                        p[2] as f32 * a,
                        p[3] as f32,
                    ]
                })
                .collect(),
        )
    }
}

impl Texels for PremulTexels {
    #[inline(always)]
    fn texel(&self, i: usize) -> Rgbaf {
        self.0[i]
    }
}

/// A source image ready to be sampled: its size, its texels, the edge mode.
pub(crate) struct Sampler<'a, T: Texels> {
    /// The texels.
    pub(crate) texels: &'a T,
    /// Width in pixels.
    pub(crate) width: usize,
    /// Height in pixels.
    pub(crate) height: usize,
    /// What is read beyond the edge.
    pub(crate) edge: EdgeMode,
}

#[inline(always)]
fn madd(acc: &mut Rgbaf, v: Rgbaf, w: f32) {
    for c in 0..4 {
        acc[c] += v[c] * w;
    }
}

#[inline(always)]
fn lerp(a: Rgbaf, b: Rgbaf, t: f32) -> Rgbaf {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
        a[3] + (b[3] - a[3]) * t,
    ]
}

/// `x.floor()` as an integer and the fraction `x - floor(x)`, without a libm call (x86-64's
/// baseline has no rounding instruction). Positions beyond ±2^31 saturate, which only ever reads
/// beyond the edge.
#[inline(always)]
fn split(x: f64) -> (isize, f32) {
    let t = x as i64;
    let i = t - ((t as f64) > x) as i64;
    (i as isize, (x - i as f64) as f32)
}

fn reflect(i: isize, n: usize) -> usize {
    let n = n as isize;
    if n == 1 {
        return 0;
    }
    let period = 2 * (n - 1);
    let m = i.rem_euclid(period);
    (if m < n { m } else { period - m }) as usize
}

impl<T: Texels> Sampler<'_, T> {
    /// The texel at integer position (x, y), which may lie outside the image.
    #[inline]
    fn at(&self, x: isize, y: isize) -> Rgbaf {
        let (w, h) = (self.width as isize, self.height as isize);
        if x >= 0 && y >= 0 && x < w && y < h {
            return self.texels.texel(y as usize * self.width + x as usize);
        }
        match self.edge {
            EdgeMode::Clamp => {
                let (cx, cy) = (x.clamp(0, w - 1) as usize, y.clamp(0, h - 1) as usize);
                self.texels.texel(cy * self.width + cx)
            }
            EdgeMode::Transparent => [0.0; 4],
            EdgeMode::Reflect => {
                let (rx, ry) = (reflect(x, self.width), reflect(y, self.height));
                self.texels.texel(ry * self.width + rx)
            }
        }
    }

    /// Nearest-neighbour sample (ties round up, as `floor(x + 0.5)`).
    #[inline(always)]
    pub(crate) fn nearest(&self, x: f64, y: f64) -> Rgbaf {
        self.at(split(x + 0.5).0, split(y + 0.5).0)
    }

    /// Bilinear sample.
    #[inline(always)]
    pub(crate) fn bilinear(&self, x: f64, y: f64) -> Rgbaf {
        let ((ix, fx), (iy, fy)) = (split(x), split(y));
        let (w, h) = (self.width as isize, self.height as isize);
        let (p00, p10, p01, p11) = if ix >= 0 && iy >= 0 && ix + 1 < w && iy + 1 < h {
            let i = iy as usize * self.width + ix as usize;
            (
                self.texels.texel(i),
                self.texels.texel(i + 1),
                self.texels.texel(i + self.width),
                self.texels.texel(i + self.width + 1),
            )
        } else {
            (
                self.at(ix, iy),
                self.at(ix + 1, iy),
                self.at(ix, iy + 1),
                self.at(ix + 1, iy + 1),
            )
        };
        lerp(lerp(p00, p10, fx), lerp(p01, p11, fx), fy)
    }

    /// Bicubic (Catmull-Rom) sample; the result is clamped to a valid premultiplied value.
    #[inline(always)]
    pub(crate) fn bicubic(&self, x: f64, y: f64) -> Rgbaf {
        let ((ix, fx), (iy, fy)) = (split(x), split(y));
        let (wx, wy) = (keys_weights(fx), keys_weights(fy));
        let (ix, iy) = (ix - 1, iy - 1);
        let mut acc = [0.0f32; 4];
        for (j, &wyj) in wy.iter().enumerate() {
            let mut row = [0.0f32; 4];
            for (i, &wxi) in wx.iter().enumerate() {
                madd(&mut row, self.at(ix + i as isize, iy + j as isize), wxi);
            }
            madd(&mut acc, row, wyj);
        }
        let a = acc[3].clamp(0.0, 255.0);
        [
            acc[0].clamp(0.0, a),
            acc[1].clamp(0.0, a),
            acc[2].clamp(0.0, a),
            a,
        ]
    }
}

/// Keys cubic convolution weights (a = -0.5) for taps at offsets -1, 0, 1, 2 from the floor.
#[inline(always)]
fn keys_weights(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        -0.5 * t3 + t2 - 0.5 * t,
        1.5 * t3 - 2.5 * t2 + 1.0,
        -1.5 * t3 + 2.0 * t2 + 0.5 * t,
        0.5 * t3 - 0.5 * t2,
    ]
}

/// Rounds a premultiplied value to straight RGBA8 (`opaque` skips unpremultiplying). Fully
/// transparent gives (0, 0, 0, 0).
#[inline(always)]
pub(crate) fn to_rgba8(v: Rgbaf, opaque: bool) -> [u8; 4] {
    let r = |c: f32| (c.clamp(0.0, 255.0) + 0.5) as u8;
    if opaque {
        return [r(v[0]), r(v[1]), r(v[2]), r(v[3])];
    }
    let a = v[3].clamp(0.0, 255.0);
    if a < 0.5 / 255.0 {
        return [0; 4];
    }
    let k = 255.0 / a;
    [r(v[0] * k), r(v[1] * k), r(v[2] * k), r(a)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img() -> RgbaImage {
        RgbaImage::from_fn(4, 3, |x, y| {
            image::Rgba([(x * 60) as u8, (y * 100) as u8, 7, 255])
        })
    }

    #[test]
    fn every_filter_returns_the_pixel_at_its_centre() {
        let im = img();
        let t = OpaqueTexels(im.as_raw());
        let s = Sampler {
            texels: &t,
            width: 4,
            height: 3,
            edge: EdgeMode::Clamp,
        };
        for y in 0..3 {
            for x in 0..4 {
                let want = im.get_pixel(x, y).0;
                let (fx, fy) = (x as f64, y as f64);
                assert_eq!(to_rgba8(s.nearest(fx, fy), true), want);
                assert_eq!(to_rgba8(s.bilinear(fx, fy), true), want);
                assert_eq!(to_rgba8(s.bicubic(fx, fy), true), want);
            }
        }
    }

    #[test]
    fn bilinear_halfway_is_the_mean_and_edges_follow_their_mode() {
        let im = img();
        let t = OpaqueTexels(im.as_raw());
        let mut s = Sampler {
            texels: &t,
            width: 4,
            height: 3,
            edge: EdgeMode::Clamp,
        };
        assert_eq!(s.bilinear(0.5, 0.0)[0], 30.0);
        assert_eq!(s.bilinear(-3.0, 0.0)[0], 0.0);
        assert_eq!(s.bilinear(5.0, 0.0)[0], 180.0);
        s.edge = EdgeMode::Reflect;
        assert_eq!(s.bilinear(4.0, 0.0)[0], 120.0);
        assert_eq!(s.bilinear(-1.0, 0.0)[0], 60.0);
        s.edge = EdgeMode::Transparent;
        assert_eq!(s.bilinear(-0.5, 1.0)[3], 127.5);
    }

    #[test]
    fn keys_weights_sum_to_one_and_interpolate() {
        for i in 0..=10 {
            let w = keys_weights(i as f32 / 10.0);
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        }
        assert_eq!(keys_weights(0.0), [0.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn premultiplied_round_trip_is_exact() {
        for a in 1..=255u8 {
            for c in [0u8, 1, 77, 128, 254, 255] {
                let im = RgbaImage::from_pixel(1, 1, image::Rgba([c, c, c, a]));
                let v = PremulTexels::new(&im).0[0];
                assert_eq!(to_rgba8(v, false), [c, c, c, a], "c={c} a={a}");
            }
        }
    }
}
