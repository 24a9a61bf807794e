//! Easing curves b(v): maps of [0, 1] onto itself with b(0) = 0 and b(1) = 1.
//!
//! Names: `linear`, `smooth` (the lecture's b(v) = 3v²(1-v) + v³), `ease-in`, `ease-out`,
//! `ease-in-out` (the CSS keywords), `cubic-bezier(x1,y1,x2,y2)` as CSS defines it (x1, x2 in
//! [0, 1]), Robert Penner's families `sine`, `quad`, `cubic`, `quart`, `expo`, `back`, `bounce`,
//! `elastic`, each `-in`, `-out` or `-in-out` (as easings.net and CSS libraries define them),
//! `hold` (the value stays until the next key), `steps(n)` (n equal jumps, CSS `jump-end`) and
//! `spline` (a Catmull-Rom curve through a track's keys; on its own, without neighbouring keys,
//! it is linear).

use std::fmt;
use std::str::FromStr;

/// An easing curve.
///
/// ```
/// use warpmorph_core::Ease;
/// let e: Ease = "ease-in-out".parse().unwrap();
/// assert_eq!(e.apply(0.0), 0.0);
/// assert_eq!(e.apply(1.0), 1.0);
/// assert!(e.apply(0.25) < 0.25);
/// assert!("cubic-bezier(0.3,0,0.7,1)".parse::<Ease>().is_ok());
/// ```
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
    /// One of Penner's families, in one mode.
    Penner(Family, Mode),
    /// 0 until v = 1: the value holds until the next key.
    Hold,
    /// ⌊v·n⌋ / n: n equal jumps.
    Steps(u32),
    /// A Catmull-Rom spline through the neighbouring keys (animation tracks); linear alone.
    Spline,
}

/// Penner's easing families.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// 1 - cos(v·π/2).
    Sine,
    /// v².
    Quad,
    /// v³.
    Cubic,
    /// v⁴.
    Quart,
    /// 2^(10v - 10).
    Expo,
    /// Overshoots backwards first (c = 1.70158).
    Back,
    /// Bounces like a dropped ball (the out form lands).
    Bounce,
    /// A spring's decaying oscillation.
    Elastic,
}

/// Which end of an ease is eased.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Slow start.
    In,
    /// Slow end.
    Out,
    /// Both.
    InOut,
}

const FAMILIES: [(&str, Family); 8] = [
    ("sine", Family::Sine),
    ("quad", Family::Quad),
    ("cubic", Family::Cubic),
    ("quart", Family::Quart),
    ("expo", Family::Expo),
    ("back", Family::Back),
    ("bounce", Family::Bounce),
    ("elastic", Family::Elastic),
];

const MODES: [(&str, Mode); 3] = [
    ("in-out", Mode::InOut),
    ("in", Mode::In),
    ("out", Mode::Out),
];

impl Family {
    /// The in form f(v), f(0) = 0, f(1) = 1.
    fn ease_in(self, v: f64) -> f64 {
        use std::f64::consts::PI;
        match self {
            Family::Sine => 1.0 - (v * PI / 2.0).cos(),
            Family::Quad => v * v,
            Family::Cubic => v * v * v,
            Family::Quart => v * v * v * v,
            Family::Expo => (2.0f64).powf(10.0 * v - 10.0),
            Family::Back => {
                let c1 = 1.70158;
                (c1 + 1.0) * v * v * v - c1 * v * v
            }
            Family::Bounce => 1.0 - bounce_out(1.0 - v),
            Family::Elastic => {
                let c4 = 2.0 * PI / 3.0;
                -(2.0f64).powf(10.0 * v - 10.0) * ((10.0 * v - 10.75) * c4).sin()
            }
        }
    }
}

/// Penner's bounce-out.
fn bounce_out(v: f64) -> f64 {
    let (n1, d1) = (7.5625, 2.75);
    if v < 1.0 / d1 {
        n1 * v * v
    } else if v < 2.0 / d1 {
        let v = v - 1.5 / d1;
        n1 * v * v + 0.75
    } else if v < 2.5 / d1 {
        let v = v - 2.25 / d1;
        n1 * v * v + 0.9375
    } else {
        let v = v - 2.625 / d1;
        n1 * v * v + 0.984375
    }
}

/// An easing name that could not be read.
#[derive(Debug, thiserror::Error)]
#[error("unknown ease '{text}': {why} (use linear, smooth, ease-in, ease-out, ease-in-out, cubic-bezier(x1,y1,x2,y2), sine|quad|cubic|quart|expo|back|bounce|elastic with -in, -out or -in-out, hold, steps(n) or spline)")]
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
            // The out and in-out forms follow from the in form by symmetry.
            Ease::Penner(f, Mode::In) => f.ease_in(v),
            Ease::Penner(f, Mode::Out) => 1.0 - f.ease_in(1.0 - v),
            Ease::Penner(f, Mode::InOut) => {
                if v < 0.5 {
                    f.ease_in(2.0 * v) / 2.0
                } else {
                    1.0 - f.ease_in(2.0 - 2.0 * v) / 2.0
                }
            }
            Ease::Hold => 0.0,
            Ease::Steps(n) => (v * n as f64).floor() / n as f64,
            Ease::Spline => v,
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
            "hold" => return Ok(Ease::Hold),
            "spline" => return Ok(Ease::Spline),
            _ => {}
        }
        for (fname, family) in FAMILIES {
            if name.starts_with("cubic-bezier") {
                break;
            }
            if let Some(rest) = name.strip_prefix(fname).and_then(|r| r.strip_prefix('-')) {
                if let Some(&(_, mode)) = MODES.iter().find(|(m, _)| *m == rest) {
                    return Ok(Ease::Penner(family, mode));
                }
                return Err(err("a family takes -in, -out or -in-out"));
            }
        }
        if let Some(args) = name
            .strip_prefix("steps(")
            .and_then(|r| r.strip_suffix(')'))
        {
            return match args.trim().parse::<u32>() {
                Ok(n) if (1..=10_000).contains(&n) => Ok(Ease::Steps(n)),
                _ => Err(err("steps takes a whole number from 1 to 10000")),
            };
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
            Ease::Penner(family, mode) => {
                let fname = FAMILIES
                    .iter()
                    .find(|(_, v)| *v == family)
                    .expect("listed")
                    .0;
                let mname = MODES.iter().find(|(_, v)| *v == mode).expect("listed").0;
                write!(f, "{fname}-{mname}")
            }
            Ease::Hold => f.write_str("hold"),
            Ease::Steps(n) => write!(f, "steps({n})"),
            Ease::Spline => f.write_str("spline"),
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
            "sine-in",
            "quad-out",
            "cubic-in-out",
            "quart-in",
            "expo-out",
            "back-in-out",
            "bounce-out",
            "elastic-in",
            "elastic-in-out",
            "hold",
            "steps(4)",
            "spline",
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

    /// Penner's families against their textbook formulas (easings.net), written out anew here.
    #[test]
    fn penner_families_match_their_formulas() {
        use std::f64::consts::PI;
        type Formula = fn(f64) -> f64;
        let cases: [(&str, Formula); 8] = [
            ("sine-in-out", |x| -((PI * x).cos() - 1.0) / 2.0),
            ("quad-in", |x| x * x),
            ("cubic-out", |x| 1.0 - (1.0 - x).powi(3)),
            ("quart-in-out", |x| {
                if x < 0.5 {
                    8.0 * x.powi(4)
                } else {
                    1.0 - (-2.0 * x + 2.0).powi(4) / 2.0
                }
            }),
            ("expo-out", |x| 1.0 - 2f64.powf(-10.0 * x)),
            ("back-out", |x| {
                let (c1, c3) = (1.70158, 2.70158);
                1.0 + c3 * (x - 1.0).powi(3) + c1 * (x - 1.0).powi(2)
            }),
            ("bounce-out", |x| {
                if x < 1.0 / 2.75 {
                    7.5625 * x * x
                } else if x < 2.0 / 2.75 {
                    7.5625 * (x - 1.5 / 2.75).powi(2) + 0.75
                } else if x < 2.5 / 2.75 {
                    7.5625 * (x - 2.25 / 2.75).powi(2) + 0.9375
                } else {
                    7.5625 * (x - 2.625 / 2.75).powi(2) + 0.984375
                }
            }),
            ("elastic-out", |x| {
                2f64.powf(-10.0 * x) * ((x * 10.0 - 0.75) * (2.0 * PI / 3.0)).sin() + 1.0
            }),
        ];
        for (name, f) in cases {
            let e: Ease = name.parse().unwrap();
            for i in 1..40 {
                let v = i as f64 / 40.0;
                assert!(
                    (e.apply(v) - f(v)).abs() < 1e-12,
                    "{name} at {v}: {} vs {}",
                    e.apply(v),
                    f(v)
                );
            }
        }
        assert_eq!(Ease::Hold.apply(0.999), 0.0);
        assert_eq!(Ease::Steps(4).apply(0.3), 0.25);
        assert_eq!(Ease::Steps(4).apply(0.75), 0.75);
    }

    #[test]
    fn bad_names_are_refused_with_a_reason() {
        for bad in [
            "fast",
            "cubic-bezier(1,2,3)",
            "cubic-bezier(1.5,0,0.5,1)",
            "cubic-bezier(a,b,c,d)",
            "bounce-sideways",
            "steps(0)",
        ] {
            let e = bad.parse::<Ease>().unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
