//! Dense optical flow between two images of one size, and what is made of it: the pictures
//! (Middlebury colour wheel), `.flo` files, forward-backward consistency.

mod dis;
mod morph;
mod plane;

pub use dis::{dis_flow, dis_flow_both, FlowSettings, Pyramid};
pub use morph::FlowMorph;
pub use plane::Plane;

use image::RgbaImage;

/// A dense flow field: pixel (x, y) of the first image is at (x + u, y + v) in the second.
#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    pub(crate) w: usize,
    pub(crate) h: usize,
    pub(crate) u: Vec<f32>,
    pub(crate) v: Vec<f32>,
}

/// Why a flow cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlowError {
    /// Images of different sizes.
    #[error("the images differ in size: {}x{} and {}x{} (give --resize)", .a.0, .a.1, .b.0, .b.1)]
    Sizes {
        /// A's size.
        a: (u32, u32),
        /// B's size.
        b: (u32, u32),
    },
    /// Too small to hold a patch.
    #[error("the images are {}x{}: optical flow needs at least 8x8 pixels", .0.0, .0.1)]
    TooSmall((u32, u32)),
    /// A field whose components do not fill its size.
    #[error("a flow field of {w}x{h} needs {} components a direction, found {len}", w * h)]
    Field {
        /// Its width.
        w: usize,
        /// Its height.
        h: usize,
        /// Components it has (the fewer of the two directions).
        len: usize,
    },
}

impl Flow {
    /// The field of a `w` x `h` image with x components `u` and y components `v`, row by row
    /// (each `w · h` long, at least one pixel).
    ///
    /// ```
    /// use warpmorph_core::flow::Flow;
    /// let f = Flow::new(2, 1, vec![1.0, 2.0], vec![0.0, 0.5]).unwrap();
    /// assert_eq!(f.at(1, 0), (2.0, 0.5));
    /// assert!(Flow::new(2, 2, vec![0.0; 3], vec![0.0; 4]).is_err());
    /// assert!(Flow::new(0, 0, Vec::new(), Vec::new()).is_err());
    /// ```
    pub fn new(w: usize, h: usize, u: Vec<f32>, v: Vec<f32>) -> Result<Flow, FlowError> {
        let n = w.saturating_mul(h);
        if n == 0 || u.len() != n || v.len() != n {
            return Err(FlowError::Field {
                w,
                h,
                len: u.len().min(v.len()),
            });
        }
        Ok(Flow { w, h, u, v })
    }

    /// Width, height.
    pub fn size(&self) -> (usize, usize) {
        (self.w, self.h)
    }

    /// The x components, row by row.
    pub fn u(&self) -> &[f32] {
        &self.u
    }

    /// The y components, row by row.
    pub fn v(&self) -> &[f32] {
        &self.v
    }

    /// A field of zeros (at least one pixel a side).
    pub fn zero(w: usize, h: usize) -> Flow {
        let (w, h) = (w.max(1), h.max(1));
        Flow {
            w,
            h,
            u: vec![0.0; w * h],
            v: vec![0.0; w * h],
        }
    }

    /// The flow at pixel (x, y) (clamped into the field).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> (f32, f32) {
        let i = y.min(self.h - 1) * self.w + x.min(self.w - 1);
        (self.u[i], self.v[i])
    }

    /// The flow at a point, bilinear (clamped).
    pub fn sample(&self, x: f32, y: f32) -> (f32, f32) {
        let xm = (self.w - 1) as f32;
        let ym = (self.h - 1) as f32;
        let (x, y) = (x.clamp(0.0, xm), y.clamp(0.0, ym));
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let (x1, y1) = ((x0 + 1).min(self.w - 1), (y0 + 1).min(self.h - 1));
        let lerp = |f: &[f32]| {
            let a = f[y0 * self.w + x0] + (f[y0 * self.w + x1] - f[y0 * self.w + x0]) * fx;
            let b = f[y1 * self.w + x0] + (f[y1 * self.w + x1] - f[y1 * self.w + x0]) * fx;
            a + (b - a) * fy
        };
        (lerp(&self.u), lerp(&self.v))
    }

    /// The field resampled to `w` x `h`, vectors scaled with it (pixel centres kept).
    pub fn upsample(&self, w: usize, h: usize) -> Flow {
        let (sx, sy) = (w as f32 / self.w as f32, h as f32 / self.h as f32);
        let mut out = Flow::zero(w, h);
        for y in 0..h {
            for x in 0..w {
                let (u, v) = self.sample((x as f32 + 0.5) / sx - 0.5, (y as f32 + 0.5) / sy - 0.5);
                out.u[y * w + x] = u * sx;
                out.v[y * w + x] = v * sy;
            }
        }
        out
    }

    /// Where forward-backward consistency holds: |F(x) + B(x + F(x))| below 0.5 px plus 5 % of
    /// the motion (1), else 0 (an occlusion or a mismatch).
    pub fn consistent(&self, back: &Flow) -> Vec<bool> {
        (0..self.w * self.h)
            .map(|i| {
                let (x, y) = ((i % self.w) as f32, (i / self.w) as f32);
                let (u, v) = (self.u[i], self.v[i]);
                let (bu, bv) = back.sample(x + u, y + v);
                let (ex, ey) = (u + bu, v + bv);
                let lim = 0.5 + 0.05 * (u * u + v * v).sqrt();
                ex * ex + ey * ey <= lim * lim
            })
            .collect()
    }

    /// The Middlebury colour picture: hue the direction, saturation the length (divided by
    /// the largest length, or by `max` when given).
    pub fn picture(&self, max: Option<f32>) -> RgbaImage {
        let largest = max.unwrap_or_else(|| {
            self.u
                .iter()
                .zip(&self.v)
                .map(|(u, v)| (u * u + v * v).sqrt())
                .fold(0.0f32, f32::max)
        });
        let scale = if largest > 0.0 { 1.0 / largest } else { 0.0 };
        let wheel = colour_wheel();
        RgbaImage::from_fn(self.w as u32, self.h as u32, |x, y| {
            let i = y as usize * self.w + x as usize;
            let (u, v) = (self.u[i] * scale, self.v[i] * scale);
            image::Rgba(wheel_colour(&wheel, u, v))
        })
    }

    /// The field as a Middlebury `.flo` file: "PIEH", width, height (little-endian i32), then
    /// (u, v) as little-endian f32 row by row.
    pub fn flo_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(12 + 8 * self.w * self.h);
        out.extend_from_slice(b"PIEH");
        out.extend_from_slice(&(self.w as i32).to_le_bytes());
        out.extend_from_slice(&(self.h as i32).to_le_bytes());
        for (u, v) in self.u.iter().zip(&self.v) {
            out.extend_from_slice(&u.to_le_bytes());
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Reads `.flo` bytes.
    pub fn from_flo(bytes: &[u8]) -> Option<Flow> {
        if bytes.len() < 12 || &bytes[..4] != b"PIEH" {
            return None;
        }
        let int = |k: usize| i32::from_le_bytes(bytes[k..k + 4].try_into().expect("4 bytes"));
        let (w, h) = (int(4), int(8));
        if w <= 0 || h <= 0 || bytes.len() != 12 + 8 * w as usize * h as usize {
            return None;
        }
        let (w, h) = (w as usize, h as usize);
        let mut f = Flow::zero(w, h);
        for i in 0..w * h {
            let k = 12 + 8 * i;
            f.u[i] = f32::from_le_bytes(bytes[k..k + 4].try_into().expect("4 bytes"));
            f.v[i] = f32::from_le_bytes(bytes[k + 4..k + 8].try_into().expect("4 bytes"));
        }
        Some(f)
    }
}

/// The flow from `a` to `b` (images of one size, at least 8x8).
///
/// ```
/// use warpmorph_core::flow::{optical_flow, FlowSettings};
/// let a = image::RgbaImage::from_fn(64, 64, |x, y| {
///     let v = (((x as f32 * 0.3).sin() + (y as f32 * 0.2).cos()) * 60.0 + 128.0) as u8;
///     image::Rgba([v, v, v, 255])
/// });
/// let b = image::RgbaImage::from_fn(64, 64, |x, y| *a.get_pixel(x.saturating_sub(2), y));
/// let f = optical_flow(&a, &b, &FlowSettings::default()).unwrap();
/// let (u, _) = f.at(32, 32);
/// assert!((u - 2.0).abs() < 0.5, "{u}");
/// ```
pub fn optical_flow(a: &RgbaImage, b: &RgbaImage, s: &FlowSettings) -> Result<Flow, FlowError> {
    if a.dimensions() != b.dimensions() {
        return Err(FlowError::Sizes {
            a: a.dimensions(),
            b: b.dimensions(),
        });
    }
    if a.width() < 8 || a.height() < 8 {
        return Err(FlowError::TooSmall(a.dimensions()));
    }
    Ok(dis_flow(&Plane::luma(a), &Plane::luma(b), s))
}

/// The flows from `a` to `b` and from `b` to `a`, each image's pyramid built once.
pub fn optical_flow_both(
    a: &RgbaImage,
    b: &RgbaImage,
    s: &FlowSettings,
) -> Result<(Flow, Flow), FlowError> {
    if a.dimensions() != b.dimensions() {
        return Err(FlowError::Sizes {
            a: a.dimensions(),
            b: b.dimensions(),
        });
    }
    if a.width() < 8 || a.height() < 8 {
        return Err(FlowError::TooSmall(a.dimensions()));
    }
    Ok(dis_flow_both(&Plane::luma(a), &Plane::luma(b), s))
}

/// The Middlebury colour wheel (Baker et al.): 55 hues from red through yellow, green, cyan,
/// blue and magenta.
fn colour_wheel() -> Vec<[f32; 3]> {
    let (ry, yg, gc, cb, bm, mr) = (15, 6, 4, 11, 13, 6);
    let mut w = Vec::new();
    for i in 0..ry {
        w.push([255.0, 255.0 * i as f32 / ry as f32, 0.0]);
    }
    for i in 0..yg {
        w.push([255.0 - 255.0 * i as f32 / yg as f32, 255.0, 0.0]);
    }
    for i in 0..gc {
        w.push([0.0, 255.0, 255.0 * i as f32 / gc as f32]);
    }
    for i in 0..cb {
        w.push([0.0, 255.0 - 255.0 * i as f32 / cb as f32, 255.0]);
    }
    for i in 0..bm {
        w.push([255.0 * i as f32 / bm as f32, 0.0, 255.0]);
    }
    for i in 0..mr {
        w.push([255.0, 0.0, 255.0 - 255.0 * i as f32 / mr as f32]);
    }
    w
}

/// The colour of a normalised flow vector (length 1 = fully saturated).
fn wheel_colour(wheel: &[[f32; 3]], u: f32, v: f32) -> [u8; 4] {
    let n = wheel.len() as f32;
    let rad = (u * u + v * v).sqrt();
    let a = (-v).atan2(-u) / std::f32::consts::PI;
    let fk = (a + 1.0) / 2.0 * (n - 1.0);
    let k0 = fk.floor() as usize % wheel.len();
    let k1 = (k0 + 1) % wheel.len();
    let f = fk - fk.floor();
    let mut out = [0u8, 0, 0, 255];
    for c in 0..3 {
        let col = ((1.0 - f) * wheel[k0][c] + f * wheel[k1][c]) / 255.0;
        let col = if rad <= 1.0 {
            1.0 - rad * (1.0 - col)
        } else {
            col * 0.75
        };
        out[c] = (255.0 * col).round().clamp(0.0, 255.0) as u8;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flo_round_trip_and_wheel() {
        let mut f = Flow::zero(3, 2);
        f.u[4] = 1.5;
        f.v[1] = -2.25;
        assert_eq!(Flow::from_flo(&f.flo_bytes()), Some(f.clone()));
        let pic = f.picture(None);
        // No motion is white.
        assert_eq!(pic.get_pixel(0, 0).0, [255, 255, 255, 255]);
        assert_ne!(pic.get_pixel(1, 1).0, [255, 255, 255, 255]);
    }

    #[test]
    fn a_translated_texture_is_found() {
        // A smooth random texture shifted by (3.5, -2) px.
        let tex = |x: f32, y: f32| {
            128.0 + 40.0 * (x * 0.21).sin() * (y * 0.17).cos() + 30.0 * ((x + 2.0 * y) * 0.09).sin()
        };
        let (w, h) = (96, 80);
        let mut a = Plane::new(w, h);
        let mut b = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                a.data[y * w + x] = tex(x as f32, y as f32);
                b.data[y * w + x] = tex(x as f32 - 3.5, y as f32 + 2.0);
            }
        }
        let f = dis_flow(&a, &b, &FlowSettings::default());
        let (u, v) = f.at(48, 40);
        assert!((u - 3.5).abs() < 0.1 && (v + 2.0).abs() < 0.1, "{u} {v}");
    }
}
