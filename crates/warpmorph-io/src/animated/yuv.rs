//! Frames as the encoder takes them: planar YUV 4:2:0 in BT.709 limited ("tv") range, alpha
//! flattened onto a matte and odd sizes padded to even with it. Made in the sequence writer's
//! parallel step, so ffmpeg only encodes (its own conversion runs on one thread, about a third
//! of its time on a 1024² morph).
//!
//! Y = 16 + 219/255 · (0.2126 R + 0.7152 G + 0.0722 B), Cb = 128 + 224/255 · (B − Y′)/1.8556,
//! Cr = 128 + 224/255 · (R − Y′)/1.5748 with Y′ the full-range luma; chroma from the mean of
//! each 2x2 block (the conversion is linear, so this is the mean of the four pixels' chroma).

use image::RgbaImage;

/// BT.709 luma weights.
const KR: f64 = 0.2126;
const KB: f64 = 0.0722;
const KG: f64 = 1.0 - KR - KB;

/// Fixed-point scale of the coefficients (2¹⁶).
const ONE: f64 = 65536.0;

/// The even size a frame of `w` x `h` is encoded at.
pub fn even_size((w, h): (u32, u32)) -> (u32, u32) {
    (w + w % 2, h + h % 2)
}

/// Row `y` of `img` flattened onto `matte` as RGB bytes, padded with `matte` to `out.len() / 3`
/// pixels (the matte alone beyond the last row).
fn flat_row(img: &RgbaImage, y: usize, matte: [u8; 3], out: &mut [u8]) {
    let w = img.width() as usize;
    for px in out.chunks_exact_mut(3) {
        px.copy_from_slice(&matte);
    }
    if y >= img.height() as usize {
        return;
    }
    let row = &img.as_raw()[y * w * 4..(y + 1) * w * 4];
    for (o, p) in out.chunks_exact_mut(3).zip(row.chunks_exact(4)) {
        o.copy_from_slice(&super::over_matte(p, matte));
    }
}

/// `img` as YUV 4:2:0 planes (Y, then Cb, then Cr) of its even size: alpha over `matte`, the
/// padding `matte`.
pub fn yuv420(img: &RgbaImage, matte: [u8; 3]) -> Vec<u8> {
    let (ew, eh) = even_size(img.dimensions());
    let (ew, eh) = (ew as usize, eh as usize);
    let fixed = |v: f64| (v * ONE).round() as i32;
    // Y = 16 + 219/255 (Kr R + Kg G + Kb B); Cb, Cr from the sums of a block's four pixels
    // (so a quarter of the per-pixel coefficients).
    let ly = [KR, KG, KB].map(|k| fixed(219.0 / 255.0 * k));
    let cb_k = 224.0 / 255.0 / (2.0 * (1.0 - KB)) / 4.0;
    let cr_k = 224.0 / 255.0 / (2.0 * (1.0 - KR)) / 4.0;
    let lb = [-KR, -KG, 1.0 - KB].map(|k| fixed(cb_k * k));
    let lr = [1.0 - KR, -KG, -KB].map(|k| fixed(cr_k * k));
    let (y_off, c_off) = (fixed(16.0) + (1 << 15), fixed(128.0) + (1 << 15));
    let dot = |k: &[i32; 3], r: i32, g: i32, b: i32| k[0] * r + k[1] * g + k[2] * b;
    let clamp = |v: i32| (v >> 16).clamp(0, 255) as u8;
    let mut out = vec![0u8; ew * eh + 2 * (ew / 2) * (eh / 2)];
    let (y_plane, chroma) = out.split_at_mut(ew * eh);
    let (cb_plane, cr_plane) = chroma.split_at_mut((ew / 2) * (eh / 2));
    let (mut top, mut bottom) = (vec![0u8; ew * 3], vec![0u8; ew * 3]);
    for by in 0..eh / 2 {
        flat_row(img, 2 * by, matte, &mut top);
        flat_row(img, 2 * by + 1, matte, &mut bottom);
        let (y0, rest) = y_plane[2 * by * ew..(2 * by + 2) * ew].split_at_mut(ew);
        let cbs = &mut cb_plane[by * (ew / 2)..(by + 1) * (ew / 2)];
        let crs = &mut cr_plane[by * (ew / 2)..(by + 1) * (ew / 2)];
        let blocks = top
            .chunks_exact(6)
            .zip(bottom.chunks_exact(6))
            .zip(y0.chunks_exact_mut(2).zip(rest.chunks_exact_mut(2)))
            .zip(cbs.iter_mut().zip(crs.iter_mut()));
        for (((t, b), (ya, yb)), (cb, cr)) in blocks {
            let px =
                |s: &[u8], i: usize| (s[3 * i] as i32, s[3 * i + 1] as i32, s[3 * i + 2] as i32);
            let (mut sr, mut sg, mut sb) = (0, 0, 0);
            for (row, ys) in [(t, &mut *ya), (b, &mut *yb)] {
                for (i, yv) in ys.iter_mut().enumerate() {
                    let (r, g, bl) = px(row, i);
                    *yv = clamp(dot(&ly, r, g, bl) + y_off);
                    (sr, sg, sb) = (sr + r, sg + g, sb + bl);
                }
            }
            *cb = clamp(dot(&lb, sr, sg, sb) + c_off);
            *cr = clamp(dot(&lr, sr, sg, sb) + c_off);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_colours_take_their_bt709_codes_and_odd_sizes_are_padded() {
        // White, black and the primaries: Y 235 / 16, chroma 128 for greys; red's Cr 240.
        let cases = [
            ([255, 255, 255], (235, 128, 128)),
            ([0, 0, 0], (16, 128, 128)),
            ([255, 0, 0], (63, 102, 240)),
            ([0, 255, 0], (173, 42, 26)),
            ([0, 0, 255], (32, 240, 118)),
        ];
        for (c, (y, cb, cr)) in cases {
            let img = RgbaImage::from_pixel(4, 2, image::Rgba([c[0], c[1], c[2], 255]));
            let v = yuv420(&img, [0, 0, 0]);
            assert_eq!(v.len(), 8 + 2 + 2);
            assert_eq!((v[0], v[8], v[10]), (y, cb, cr), "{c:?}");
        }
        // 3x1, transparent over a white matte: padded to 4x2, all white.
        let img = RgbaImage::from_pixel(3, 1, image::Rgba([0, 0, 0, 0]));
        let v = yuv420(&img, [255, 255, 255]);
        assert_eq!(even_size((3, 1)), (4, 2));
        assert_eq!(v, [vec![235u8; 8], vec![128u8; 4]].concat());
    }
}
