//! Easing curves b(v): maps of [0, 1] onto itself with b(0) = 0 and b(1) = 1.
//!
//! Names: `linear`, `smooth` (the lecture's b(v) = 3v²(1-v) + v³), `ease-in`, `ease-out`,
//! `ease-in-out` (the CSS keywords) and `cubic-bezier(x1,y1,x2,y2)` as CSS defines it (x1, x2 in [0, 1]).

use std::fmt;
use std::str::FromStr;

/// An easing curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ease {
    /// b(v) = v.
    Linear,
    /// b(v) = 3v²(1 - v) + v³.
    Smooth,
    /// A CSS cubic Bézier from (0,0) to (1,1) with control points (x1,y1) and (x2,y2).
    CubicBezier {
        /// First control point, x in [0, 1].
        x1: f64,
        /// First control point, y.
        y1: f64,
        /// Second control point, x in [0, 1].
        x2: f64,
        /// Second control point, y.
        y2: f64,
    },
}

/// An easing name that could not be read.
#[derive(Debug, thiserror::Error)]
#[error("unknown ease '{text}': {why} (use linear, smooth, ease-in, ease-out, ease-in-out or cubic-bezier(x1,y1,x2,y2))")]
pub struct EaseParseError {
    text: String,
    why: &'static str,
}

impl Ease {
    /// CSS `ease-in`: cubic-bezier(0.42, 0, 1, 1).
    pub const EASE_IN: Ease = Ease::CubicBezier {
        x1: 0.42,
        y1: 0.0,
        x2: 1.0,
        y2: 1.0,
    };
    /// CSS `ease-out`: cubic-bezier(0, 0, 0.58, 1).
    pub const EASE_OUT: Ease = Ease::CubicBezier {
        x1: 0.0,
        y1: 0.0,
        x2: 0.58,
        y2: 1.0,
    };
    /// CSS `ease-in-out`: cubic-bezier(0.42, 0, 0.58, 1).
    pub const EASE_IN_OUT: Ease = Ease::CubicBezier {
        x1: 0.42,
        y1: 0.0,
        x2: 0.58,
        y2: 1.0,
    };

    /// b(v). Inputs are clamped to [0, 1]; the ends are exact: b(0) = 0 and b(1) = 1.
    pub fn apply(&self, v: f64) -> f64 {
        if v.is_nan() || v <= 0.0 {
            return 0.0;
        }
        if v >= 1.0 {
            return 1.0;
        }
        match *self {
            Ease::Linear => v,
            Ease::Smooth => 3.0 * v * v * (1.0 - v) + v * v * v,
            Ease::CubicBezier { x1, y1, x2, y2 } => {
                let s = solve_bezier(x1, x2, v);
                bezier(y1, y2, s)
            }
        }
    }
}

/// One coordinate of the cubic Bézier with end values 0 and 1 and control values `p1`, `p2`.
fn bezier(p1: f64, p2: f64, s: f64) -> f64 {
    let u = 1.0 - s;
    3.0 * u * u * s * p1 + 3.0 * u * s * s * p2 + s * s * s
}

fn bezier_slope(p1: f64, p2: f64, s: f64) -> f64 {
    let u = 1.0 - s;
    3.0 * u * u * p1 + 6.0 * u * s * (p2 - p1) + 3.0 * s * s * (1.0 - p2)
}

/// The parameter s with x(s) = v; x is monotonic because x1, x2 lie in [0, 1].
fn solve_bezier(x1: f64, x2: f64, v: f64) -> f64 {
    let mut s = v;
    for _ in 0..8 {
        let err = bezier(x1, x2, s) - v;
        if err.abs() < 1e-12 {
            return s;
        }
        let d = bezier_slope(x1, x2, s);
        if d.abs() < 1e-9 {
            break;
        }
        s = (s - err / d).clamp(0.0, 1.0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        s = 0.5 * (lo + hi);
        if bezier(x1, x2, s) < v {
            lo = s;
        } else {
            hi = s;
        }
    }
    s
}

impl FromStr for Ease {
    type Err = EaseParseError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let err = |why| EaseParseError {
            text: text.to_string(),
            why,
        };
        let name = text.trim().to_ascii_lowercase();
        match name.as_str() {
            "linear" => return Ok(Ease::Linear),
            "smooth" => return Ok(Ease::Smooth),
            "ease-in" => return Ok(Ease::EASE_IN),
            "ease-out" => return Ok(Ease::EASE_OUT),
            "ease-in-out" => return Ok(Ease::EASE_IN_OUT),
            _ => {}
        }
        let args = name
            .strip_prefix("cubic-bezier(")
            .and_then(|r| r.strip_suffix(')'))
            .ok_or_else(|| err("not a known name"))?;
        let nums: Vec<f64> = args
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| err("cubic-bezier takes four numbers"))?;
        let [x1, y1, x2, y2] = nums[..] else {
            return Err(err("cubic-bezier takes four numbers"));
        };
        if !nums.iter().all(|v| v.is_finite()) {
            return Err(err("cubic-bezier numbers must be finite"));
        }
        if !(0.0..=1.0).contains(&x1) || !(0.0..=1.0).contains(&x2) {
            return Err(err("cubic-bezier x1 and x2 must lie in [0, 1]"));
        }
        Ok(Ease::CubicBezier { x1, y1, x2, y2 })
    }
}

impl fmt::Display for Ease {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Ease::Linear => f.write_str("linear"),
            Ease::Smooth => f.write_str("smooth"),
            e if e == Ease::EASE_IN => f.write_str("ease-in"),
            e if e == Ease::EASE_OUT => f.write_str("ease-out"),
            e if e == Ease::EASE_IN_OUT => f.write_str("ease-in-out"),
            Ease::CubicBezier { x1, y1, x2, y2 } => write!(f, "cubic-bezier({x1},{y1},{x2},{y2})"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact_for_every_ease() {
        for name in [
            "linear",
            "smooth",
            "ease-in",
            "ease-out",
            "ease-in-out",
            "cubic-bezier(0.1,-0.6,0.2,1.8)",
        ] {
            let e: Ease = name.parse().unwrap();
            assert_eq!(e.apply(0.0), 0.0, "{name}");
            assert_eq!(e.apply(1.0), 1.0, "{name}");
            assert_eq!(e.to_string().parse::<Ease>().unwrap(), e);
        }
    }

    #[test]
    fn smooth_is_the_lectures_polynomial() {
        for i in 0..=20 {
            let v = i as f64 / 20.0;
            let want = 3.0 * v * v * (1.0 - v) + v.powi(3);
            assert!((Ease::Smooth.apply(v) - want).abs() < 1e-15);
        }
        assert_eq!(Ease::Smooth.apply(0.5), 0.5);
    }

    #[test]
    fn cubic_bezier_matches_its_parametric_definition() {
        let (x1, y1, x2, y2) = (0.25, 0.1, 0.25, 1.0);
        let e = Ease::CubicBezier { x1, y1, x2, y2 };
        for i in 1..50 {
            let s = i as f64 / 50.0;
            let (x, y) = (bezier(x1, x2, s), bezier(y1, y2, s));
            assert!((e.apply(x) - y).abs() < 1e-9, "s={s}");
        }
        // The linear control points give the identity.
        let lin: Ease = "cubic-bezier(0.3333333333333333,0.3333333333333333,0.6666666666666666,0.6666666666666666)"
            .parse()
            .unwrap();
        assert!((lin.apply(0.37) - 0.37).abs() < 1e-9);
    }

    #[test]
    fn bad_names_are_refused_with_a_reason() {
        for bad in [
            "fast",
            "cubic-bezier(1,2,3)",
            "cubic-bezier(1.5,0,0.5,1)",
            "cubic-bezier(a,b,c,d)",
        ] {
            let e = bad.parse::<Ease>().unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
