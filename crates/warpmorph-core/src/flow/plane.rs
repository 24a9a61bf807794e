//! Grey planes of f32 and the operations optical flow needs on them: luminance, halving,
//! bilinear sampling, gradients, smoothing.

use image::RgbaImage;

/// A grey image of f32, row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// Width.
    pub w: usize,
    /// Height.
    pub h: usize,
    /// Values, row by row.
    pub data: Vec<f32>,
}

impl Plane {
    /// A plane of zeros.
    pub fn new(w: usize, h: usize) -> Plane {
        Plane {
            w,
            h,
            data: vec![0.0; w * h],
        }
    }

    /// Luminance (Rec. 601 weights, 0..255) of an image, alpha-weighted onto black.
    pub fn luma(img: &RgbaImage) -> Plane {
        let (w, h) = (img.width() as usize, img.height() as usize);
        let data = img
            .pixels()
            .map(|p| {
                let [r, g, b, a] = p.0.map(|c| c as f32);
                (0.299 * r + 0.587 * g + 0.114 * b) * (a / 255.0)
            })
            .collect();
        Plane { w, h, data }
    }

    /// The value at integer (x, y), clamped into the plane.
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> f32 {
        let xi = x.clamp(0, self.w as isize - 1) as usize;
        let yi = y.clamp(0, self.h as isize - 1) as usize;
        self.data[yi * self.w + xi]
    }

    /// Bilinear sample at (x, y), the edge clamped.
    #[inline]
    pub fn sample(&self, x: f32, y: f32) -> f32 {
        let xm = (self.w - 1) as f32;
        let ym = (self.h - 1) as f32;
        let (x, y) = (x.clamp(0.0, xm), y.clamp(0.0, ym));
        // Non-negative after the clamp: truncation is the floor.
        let (xi, yi) = (x as usize, y as usize);
        let (fx, fy) = (x - xi as f32, y - yi as f32);
        let x1 = (xi + 1).min(self.w - 1);
        let y1 = (yi + 1).min(self.h - 1);
        let r0 = &self.data[yi * self.w..];
        let r1 = &self.data[y1 * self.w..];
        let top = r0[xi] + (r0[x1] - r0[xi]) * fx;
        let bot = r1[xi] + (r1[x1] - r1[xi]) * fx;
        top + (bot - top) * fy
    }

    /// Bilinear samples of three planes of this one's size at one point (the weights computed
    /// once).
    #[inline]
    pub fn sample3(planes: [&Plane; 3], x: f32, y: f32) -> [f32; 3] {
        let p0 = planes[0];
        let xm = (p0.w - 1) as f32;
        let ym = (p0.h - 1) as f32;
        let (x, y) = (x.clamp(0.0, xm), y.clamp(0.0, ym));
        let (xi, yi) = (x as usize, y as usize);
        let (fx, fy) = (x - xi as f32, y - yi as f32);
        let x1 = (xi + 1).min(p0.w - 1);
        let y1 = (yi + 1).min(p0.h - 1);
        let (i00, i01, i10, i11) = (
            yi * p0.w + xi,
            yi * p0.w + x1,
            y1 * p0.w + xi,
            y1 * p0.w + x1,
        );
        planes.map(|p| {
            let d = &p.data;
            let top = d[i00] + (d[i01] - d[i00]) * fx;
            let bot = d[i10] + (d[i11] - d[i10]) * fx;
            top + (bot - top) * fy
        })
    }

    /// Samples `out.len()` points (x + k, y), k = 0, 1, …: bilinear as [`Plane::sample`], the
    /// weights shared along the row when the whole row lies inside the plane.
    #[inline]
    pub fn sample_row(&self, x: f32, y: f32, out: &mut [f32]) {
        let n = out.len();
        let inside =
            x >= 0.0 && y >= 0.0 && x + (n as f32) < (self.w - 1) as f32 && y < (self.h - 1) as f32;
        if !inside {
            for (k, o) in out.iter_mut().enumerate() {
                *o = self.sample(x + k as f32, y);
            }
            return;
        }
        let (xi, yi) = (x as usize, y as usize);
        let (fx, fy) = (x - xi as f32, y - yi as f32);
        let r0 = &self.data[yi * self.w + xi..yi * self.w + xi + n + 1];
        let r1 = &self.data[(yi + 1) * self.w + xi..(yi + 1) * self.w + xi + n + 1];
        for (k, o) in out.iter_mut().enumerate() {
            let top = r0[k] + (r0[k + 1] - r0[k]) * fx;
            let bot = r1[k] + (r1[k + 1] - r1[k]) * fx;
            *o = top + (bot - top) * fy;
        }
    }

    /// Half the size (rounded up): each pixel the mean of a 2x2 block (edge pixels repeated).
    pub fn halve(&self) -> Plane {
        let (w, h) = (self.w.div_ceil(2), self.h.div_ceil(2));
        let mut out = Plane::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = (2 * x as isize, 2 * y as isize);
                out.data[y * w + x] = 0.25
                    * (self.at(sx, sy)
                        + self.at(sx + 1, sy)
                        + self.at(sx, sy + 1)
                        + self.at(sx + 1, sy + 1));
            }
        }
        out
    }

    /// Smoothed by the binomial kernel [1 4 6 4 1] / 16 in x and y.
    pub fn blur(&self) -> Plane {
        let k = [1.0f32, 4.0, 6.0, 4.0, 1.0].map(|v| v / 16.0);
        let pass = |src: &Plane, dx: isize, dy: isize| {
            let mut out = Plane::new(src.w, src.h);
            for y in 0..src.h as isize {
                for x in 0..src.w as isize {
                    let mut s = 0.0;
                    for (i, kv) in k.iter().enumerate() {
                        let o = i as isize - 2;
                        s += kv * src.at(x + o * dx, y + o * dy);
                    }
                    out.data[y as usize * src.w + x as usize] = s;
                }
            }
            out
        };
        pass(&pass(self, 1, 0), 0, 1)
    }

    /// Central-difference gradients (x, y).
    pub fn gradients(&self) -> (Plane, Plane) {
        let (mut gx, mut gy) = (Plane::new(self.w, self.h), Plane::new(self.w, self.h));
        for y in 0..self.h as isize {
            for x in 0..self.w as isize {
                let i = y as usize * self.w + x as usize;
                gx.data[i] = 0.5 * (self.at(x + 1, y) - self.at(x - 1, y));
                gy.data[i] = 0.5 * (self.at(x, y + 1) - self.at(x, y - 1));
            }
        }
        (gx, gy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_halving_and_gradients_of_a_ramp() {
        let mut p = Plane::new(8, 6);
        for y in 0..6 {
            for x in 0..8 {
                p.data[y * 8 + x] = 2.0 * x as f32 + 3.0 * y as f32;
            }
        }
        assert_eq!(p.sample(2.5, 1.5), 2.0 * 2.5 + 3.0 * 1.5);
        let (gx, gy) = p.gradients();
        assert_eq!((gx.data[2 * 8 + 3], gy.data[2 * 8 + 3]), (2.0, 3.0));
        let h = p.halve();
        assert_eq!((h.w, h.h), (4, 3));
        assert_eq!(h.data[0], 0.25 * (0.0 + 2.0 + 3.0 + 5.0));
    }
}
