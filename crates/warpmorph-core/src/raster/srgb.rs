//! sRGB transfer functions, for blending in linear light.

use super::sample::Rgbaf;

/// sRGB-encoded value in [0, 1] to linear light.
pub(crate) fn to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light in [0, 1] to the sRGB encoding.
pub(crate) fn from_linear(l: f32) -> f32 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// `(1 - d)·a + d·b` of two premultiplied sRGB values, mixed in linear light; premultiplied sRGB out.
pub(crate) fn blend_linear(a: Rgbaf, b: Rgbaf, d: f32) -> Rgbaf {
    let lin = |v: Rgbaf, c: usize| {
        if v[3] <= 0.0 {
            0.0
        } else {
            to_linear((v[c] / v[3]).clamp(0.0, 1.0)) * v[3]
        }
    };
    let alpha = a[3] + (b[3] - a[3]) * d;
    let mut out = [0.0, 0.0, 0.0, alpha];
    if alpha <= 0.0 {
        return [0.0; 4];
    }
    for (c, o) in out.iter_mut().take(3).enumerate() {
        let l = lin(a, c) + (lin(b, c) - lin(a, c)) * d;
        *o = from_linear((l / alpha).clamp(0.0, 1.0)) * alpha;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_functions_invert_each_other() {
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert!((from_linear(to_linear(c)) - c).abs() < 1e-5);
        }
        // Mid-grey in linear light is brighter than the sRGB mean of black and white.
        let v = blend_linear([0.0, 0.0, 0.0, 255.0], [255.0, 255.0, 255.0, 255.0], 0.5);
        assert!((v[0] - 0.7354 * 255.0).abs() < 0.1, "{v:?}");
    }
}
