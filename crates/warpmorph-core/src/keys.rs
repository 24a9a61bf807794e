//! When the keys of a multi-key animation (a tween of drawings, a morph of images) fall: the
//! number of frames and the frame of each key, with one ease per segment.

use crate::ease::Ease;
use crate::error::Invalid;

/// The frame count and key frames of `k` keys: `frames` when given (else one past the last
/// key frame, else 30); `key_frames` when given (increasing from 0 to the last frame), else key
/// i on frame round(i (N-1) / (K-1)). `what` names the animation in messages ("a tween").
pub fn key_frames(
    k: usize,
    frames: Option<usize>,
    key_frames: Option<&[usize]>,
    what: &str,
) -> Result<(usize, Vec<usize>), Invalid> {
    let n = match (key_frames, frames) {
        (_, Some(n)) => n,
        (Some(f), None) => f.last().map_or(2, |&l| l.saturating_add(1)),
        (None, None) => 30,
    };
    if n < 2 {
        return Err(Invalid::Combination(format!(
            "{what} needs at least 2 frames, got {n}"
        )));
    }
    let frames = match key_frames {
        Some(f) => {
            if f.len() != k {
                return Err(Invalid::Combination(format!(
                    "{} key frames given for {k} keys",
                    f.len()
                )));
            }
            if f[0] != 0 || f[f.len() - 1] != n - 1 || f.windows(2).any(|w| w[0] >= w[1]) {
                return Err(Invalid::Combination(format!(
                    "key frames {}: they must increase from 0 to the last frame ({})",
                    f.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(","),
                    n - 1
                )));
            }
            f.to_vec()
        }
        None => {
            if n < k {
                return Err(Invalid::Combination(format!(
                    "{k} keys need at least {k} frames, got {n}"
                )));
            }
            (0..k)
                .map(|i| ((i * (n - 1)) as f64 / (k - 1) as f64).round() as usize)
                .collect()
        }
    };
    Ok((n, frames))
}

/// The time in [0, 1] of each key frame of `n`: exactly the time the sequence gives the frame.
pub fn key_times(n: usize, frames: &[usize]) -> Vec<f64> {
    frames
        .iter()
        .map(|&f| f as f64 / (n.max(2) - 1) as f64)
        .collect()
}

/// One ease per segment of `k` keys from a list of one (for all) or `k - 1`; `flag` names the
/// option in messages.
pub fn segment_eases(eases: &[Ease], k: usize, flag: &str) -> Result<Vec<Ease>, Invalid> {
    match eases.len() {
        1 => Ok(vec![eases[0]; k.saturating_sub(1)]),
        m if m + 1 == k => Ok(eases.to_vec()),
        m => Err(Invalid::Combination(format!(
            "{flag}: {m} eases given for the {} segments between {k} keys (give one, or one per segment)",
            k.saturating_sub(1)
        ))),
    }
}

/// The segment holding time `t` among increasing key `times` (first 0, last 1), and the time
/// within it: a key's own time is the start of the segment it begins (0 exactly), the last
/// key's the end of the last segment (1 exactly).
pub fn locate(times: &[f64], t: f64) -> (usize, f64) {
    let last = times.len() - 2;
    let i = times[1..=last].partition_point(|&s| s <= t).min(last);
    let (t0, t1) = (times[i], times[i + 1]);
    (i, ((t - t0) / (t1 - t0)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_fall_on_rounded_frames_and_locate_exactly() {
        let (n, f) = key_frames(3, Some(30), None, "a morph").unwrap();
        assert_eq!((n, f.clone()), (30, vec![0, 15, 29]));
        let t = key_times(n, &f);
        assert_eq!(locate(&t, 0.0), (0, 0.0));
        assert_eq!(locate(&t, 15.0 / 29.0), (1, 0.0));
        assert_eq!(locate(&t, 1.0), (1, 1.0));
        let (i, u) = locate(&t, 7.0 / 29.0);
        assert_eq!(i, 0);
        assert!((u - 7.0 / 15.0).abs() < 1e-12);
        assert!(key_frames(3, Some(61), Some(&[0, 30, 59]), "a morph").is_err());
        assert_eq!(
            key_frames(3, None, Some(&[0, 30, 60]), "a morph")
                .unwrap()
                .0,
            61
        );
        assert!(segment_eases(&[Ease::Linear; 3], 3, "--ease").is_err());
        assert_eq!(
            segment_eases(&[Ease::Linear], 4, "--ease").unwrap().len(),
            3
        );
    }
}
