//! Feature-line warps (Beier and Neely, "Feature-Based Image Metamorphosis", SIGGRAPH 1992).
//!
//! Each pair of lines, PQ in the destination and P'Q' in the source, sends a destination point
//! X to the source point X'_i that has the same coordinates (u along the line, v across it, in
//! pixels) relative to P'Q'. The field is the weighted mean of the displacements X'_i - X with
//! weights w_i = (length^p / (a + dist))^b, dist the distance from X to the segment PQ.
//!
//! The paper keeps v in pixels, so one line pair scales the image along the line only; here v
//! is scaled by the length ratio |P'Q'| / |PQ| (as u is), so that one line pair moved by a
//! similarity moves the whole image by that similarity (uniform scale), which is what a face
//! growing or shrinking between two photos needs. [`LineParams::paper_v`] gives the paper's.

use super::adaptive::{adaptive_field_plans, Field, FIELD_TOLERANCE};
use crate::geom::Point;
use crate::geom::Segment;
use crate::map::{Map, MapError, Plan, PlanRequest, Timed};

/// The weight settings: w = (length^p / (a + dist))^b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineParams {
    /// a > 0: how closely pixels next to a line follow it (small: exactly).
    pub a: f64,
    /// b in [0.5, 2] typically: how fast a line's pull falls off with distance.
    pub b: f64,
    /// p in [0, 1]: how much longer lines weigh more.
    pub p: f64,
    /// Keep v (the distance across a line) in pixels as the paper does, instead of scaling it
    /// with the line's length.
    pub paper_v: bool,
}

impl Default for LineParams {
    /// a = 30 px, b = 2, p = 0: of the weights measured on the sample lines (README, "Feature
    /// lines"; `cargo bench --bench field_error`), the fewest folded pixels among those within
    /// 25 % of the best held-out feature error.
    fn default() -> Self {
        LineParams {
            a: 30.0,
            b: 2.0,
            p: 0.0,
            paper_v: false,
        }
    }
}

/// Why a line warp cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinesWarpError {
    /// Different counts.
    #[error("{from} source lines but {to} destination lines")]
    Count {
        /// Source count.
        from: usize,
        /// Destination count.
        to: usize,
    },
    /// No line at all.
    #[error("a feature-line warp needs at least one line pair")]
    NoLines,
    /// A segment of zero length.
    #[error("line {index} has zero length")]
    ZeroLength {
        /// 1-based.
        index: usize,
    },
    /// A segment with an end that is not finite.
    #[error("line {index} has an end that is not finite")]
    NotFinite {
        /// 1-based.
        index: usize,
    },
    /// A weight setting out of range.
    #[error("--line-{name} is {value}; it must be {rule}")]
    Param {
        /// a, b or p.
        name: &'static str,
        /// The value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
}

impl LineParams {
    /// Checks the ranges: a > 0, b >= 0, p >= 0, all finite.
    pub fn check(&self) -> Result<(), LinesWarpError> {
        let bad = |name, value, rule| Err(LinesWarpError::Param { name, value, rule });
        if !(self.a.is_finite() && self.a > 0.0) {
            return bad("a", self.a, "a number > 0");
        }
        if !(self.b.is_finite() && self.b >= 0.0) {
            return bad("b", self.b, "a number >= 0");
        }
        if !(self.p.is_finite() && self.p >= 0.0) {
            return bad("p", self.p, "a number >= 0");
        }
        Ok(())
    }
}

/// One line pair, prepared for evaluation.
#[derive(Clone, Copy, Debug)]
struct Pair {
    p: Point,
    /// Q - P.
    d: (f64, f64),
    inv_len2: f64,
    inv_len: f64,
    len_p: f64,
    /// P', Q' - P' and the normal of P'Q' per pixel of v (perp(d') / |d'|, divided by the
    /// length ratio unless `paper_v`).
    sp: Point,
    sd: (f64, f64),
    sn: (f64, f64),
    /// Source and destination lines equal: no displacement at all.
    still: bool,
}

/// The Beier–Neely field from destination lines to source lines: where each destination point
/// reads in the source.
#[derive(Clone, Debug)]
pub struct LineField {
    pairs: Vec<Pair>,
    params: LineParams,
}

impl LineField {
    /// The field sending `dst[i]` onto `src[i]`.
    pub fn new(dst: &[Segment], src: &[Segment], params: LineParams) -> LineField {
        let pairs = dst
            .iter()
            .zip(src)
            .map(|(l, s)| {
                let d = (l.q.x - l.p.x, l.q.y - l.p.y);
                let len2 = d.0 * d.0 + d.1 * d.1;
                let len = len2.sqrt();
                let sd = (s.q.x - s.p.x, s.q.y - s.p.y);
                let slen = (sd.0 * sd.0 + sd.1 * sd.1).sqrt();
                Pair {
                    p: l.p,
                    d,
                    inv_len2: 1.0 / len2,
                    inv_len: 1.0 / len,
                    len_p: len.powf(params.p),
                    sp: s.p,
                    sd,
                    sn: if params.paper_v {
                        (-sd.1 / slen, sd.0 / slen)
                    } else {
                        (-sd.1 / len, sd.0 / len)
                    },
                    still: l == s,
                }
            })
            .collect();
        LineField { pairs, params }
    }

    /// Where `x` reads in the source.
    pub fn eval(&self, x: Point) -> Point {
        let LineParams { a, b, .. } = self.params;
        let (mut sx, mut sy, mut wsum) = (0.0, 0.0, 0.0);
        for l in &self.pairs {
            let (px, py) = (x.x - l.p.x, x.y - l.p.y);
            let u = (px * l.d.0 + py * l.d.1) * l.inv_len2;
            let v = (py * l.d.0 - px * l.d.1) * l.inv_len;
            let dist = if u < 0.0 {
                (px * px + py * py).sqrt()
            } else if u > 1.0 {
                let (qx, qy) = (px - l.d.0, py - l.d.1);
                (qx * qx + qy * qy).sqrt()
            } else {
                v.abs()
            };
            let base = l.len_p / (a + dist);
            let w = if b == 2.0 {
                base * base
            } else if b == 1.0 {
                base
            } else {
                base.powf(b)
            };
            wsum += w;
            if !l.still {
                let xs = l.sp.x + u * l.sd.0 + v * l.sn.0;
                let ys = l.sp.y + u * l.sd.1 + v * l.sn.1;
                sx += w * (xs - x.x);
                sy += w * (ys - x.y);
            }
        }
        if wsum > 0.0 {
            Point::new(x.x + sx / wsum, x.y + sy / wsum)
        } else {
            x
        }
    }

    /// Whether a box comes near a destination line (where the field has a kink).
    fn near(&self, [x0, y0, x1, y1]: [f64; 4]) -> bool {
        self.pairs.iter().any(|l| {
            let q = Point::new(l.p.x + l.d.0, l.p.y + l.d.1);
            segment_meets_box(l.p, q, [x0, y0, x1, y1])
        })
    }
}

impl Field for LineField {
    fn eval(&self, p: Point) -> Point {
        LineField::eval(self, p)
    }
}

/// Whether the segment from `p` to `q` meets the box (Liang–Barsky clipping).
fn segment_meets_box(p: Point, q: Point, [x0, y0, x1, y1]: [f64; 4]) -> bool {
    let (dx, dy) = (q.x - p.x, q.y - p.y);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (den, num) in [
        (-dx, p.x - x0),
        (dx, x1 - p.x),
        (-dy, p.y - y0),
        (dy, y1 - p.y),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else {
            let r = num / den;
            if den < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    t0 <= t1
}

/// The plans of several line fields (destination lines `dst` shared) on one adaptive mesh,
/// within [`FIELD_TOLERANCE`] of the exact fields.
pub fn line_plans(fields: &[&LineField], target: (u32, u32)) -> Vec<Plan> {
    let dyn_fields: Vec<&dyn Field> = fields.iter().map(|f| *f as &dyn Field).collect();
    let near = |r: [f64; 4]| fields.iter().any(|f| f.near(r));
    adaptive_field_plans(
        &dyn_fields,
        &near,
        true,
        target,
        FIELD_TOLERANCE * LINE_MARGIN,
    )
}

/// The field has a kink along every line (the distance |v| to it), which linear cells cross:
/// the check points' error understates the cells' there, so lines are refined to a tighter
/// tolerance (measured: benches/field_error.rs keeps every pixel within 0.1 px with it).
const LINE_MARGIN: f64 = 0.6;

/// The lines a fraction `t` of the way from `a` to `b`, as Beier and Neely interpolate them:
/// midpoints and lengths linearly, directions by the smaller turn. t = 0 and t = 1 give `a`
/// and `b` exactly.
pub fn lines_at(a: &[Segment], b: &[Segment], t: f64) -> Vec<Segment> {
    if t == 0.0 {
        return a.to_vec();
    }
    if t == 1.0 {
        return b.to_vec();
    }
    a.iter()
        .zip(b)
        .map(|(la, lb)| {
            let mid = la.p.midpoint(la.q).lerp(lb.p.midpoint(lb.q), t);
            let len = la.length() + (lb.length() - la.length()) * t;
            let aa = (la.q.y - la.p.y).atan2(la.q.x - la.p.x);
            let ab = (lb.q.y - lb.p.y).atan2(lb.q.x - lb.p.x);
            let mut turn = ab - aa;
            turn -= (turn / std::f64::consts::TAU).round() * std::f64::consts::TAU;
            let ang = aa + turn * t;
            let half = Point::new(ang.cos() * len / 2.0, ang.sin() * len / 2.0);
            Segment::new(
                Point::new(mid.x - half.x, mid.y - half.y),
                Point::new(mid.x + half.x, mid.y + half.y),
            )
        })
        .collect()
}

/// Checks a pair of line lists and the weights.
pub fn check_lines(
    from: &[Segment],
    to: &[Segment],
    params: &LineParams,
) -> Result<(), LinesWarpError> {
    params.check()?;
    if from.len() != to.len() {
        return Err(LinesWarpError::Count {
            from: from.len(),
            to: to.len(),
        });
    }
    if from.is_empty() {
        return Err(LinesWarpError::NoLines);
    }
    for (i, s) in from.iter().chain(to).enumerate() {
        if !(s.p.is_finite() && s.q.is_finite()) {
            return Err(LinesWarpError::NotFinite {
                index: i % from.len() + 1,
            });
        }
        if s.length() == 0.0 {
            return Err(LinesWarpError::ZeroLength {
                index: i % from.len() + 1,
            });
        }
    }
    Ok(())
}

/// The Beier–Neely morph of feature lines: `a[i]` in A is `b[i]` in B; in between, the lines
/// move by their midpoints, lengths and angles ([`lines_at`]), and both sides are drawn on one
/// adaptive mesh, within [`FIELD_TOLERANCE`] of their exact fields.
#[derive(Clone, Debug)]
pub struct LinesMorph {
    a: Vec<Segment>,
    b: Vec<Segment>,
    params: LineParams,
}

impl LinesMorph {
    /// The morph of lines `a` into lines `b` (one count) with the weights `params`.
    ///
    /// ```
    /// use warpmorph_core::geom::{Point, Segment};
    /// use warpmorph_core::warp::lines::{LineParams, LinesMorph};
    /// let a = vec![Segment::new(Point::new(2.0, 2.0), Point::new(8.0, 2.0))];
    /// let b = vec![Segment::new(Point::new(2.0, 4.0), Point::new(8.0, 4.0))];
    /// assert!(LinesMorph::new(a.clone(), b, LineParams::default()).is_ok());
    /// assert!(LinesMorph::new(a, Vec::new(), LineParams::default()).is_err());
    /// ```
    pub fn new(
        a: Vec<Segment>,
        b: Vec<Segment>,
        params: LineParams,
    ) -> Result<LinesMorph, LinesWarpError> {
        check_lines(&a, &b, &params)?;
        Ok(LinesMorph { a, b, params })
    }
}

impl crate::morph::MorphGeometry for LinesMorph {
    fn kind(&self) -> &'static str {
        "lines"
    }

    fn plan(
        &self,
        t: f64,
        size: (u32, u32),
        need: crate::morph::Need,
    ) -> Result<crate::raster::PairPlan<'_>, MapError> {
        use std::borrow::Cow;
        let dst = lines_at(&self.a, &self.b, t);
        let fa = need.a.then(|| LineField::new(&dst, &self.a, self.params));
        let fb = need.b.then(|| LineField::new(&dst, &self.b, self.params));
        let fields: Vec<&LineField> = [fa.as_ref(), fb.as_ref()].into_iter().flatten().collect();
        let mut plans = line_plans(&fields, size).into_iter();
        let mut take =
            |f: &Option<LineField>| f.as_ref().and_then(|_| plans.next()).unwrap_or_default();
        let (mut sa, mut sb) = (take(&fa), take(&fb));
        // Both plans share one mesh; the one that was made carries it.
        let shared = if sa.dst.is_empty() { &mut sb } else { &mut sa };
        let (dst, triangles) = (
            std::mem::take(&mut shared.dst),
            std::mem::take(&mut shared.triangles),
        );
        Ok(crate::raster::PairPlan::Shared {
            dst: Cow::Owned(dst),
            triangles: Cow::Owned(triangles),
            lattice: None,
            src_a: Cow::Owned(sa.src),
            src_b: Cow::Owned(sb.src),
        })
    }
}

/// A feature-line warp: the image moves so that each `from` line lands on its `to` line.
///
/// ```
/// use warpmorph_core::warp::lines::LineParams;
/// use warpmorph_core::{LinesWarp, Map, Point, Segment};
/// let from = vec![Segment::new(Point::new(10.0, 10.0), Point::new(30.0, 10.0))];
/// let to = vec![Segment::new(Point::new(10.0, 14.0), Point::new(30.0, 14.0))];
/// let warp = LinesWarp::new(from, to, LineParams::default()).unwrap();
/// let p = warp.apply(Point::new(20.0, 20.0)).unwrap();
/// assert!((p.y - 24.0).abs() < 1e-6);
/// ```
#[derive(Clone, Debug)]
pub struct LinesWarp {
    from: Vec<Segment>,
    to: Vec<Segment>,
    params: LineParams,
    /// Destination to source: draws images.
    inverse: LineField,
    /// Source to destination (Beier–Neely with the roles swapped): a first guess of the forward
    /// map, refined against `inverse`.
    guess: LineField,
}

impl LinesWarp {
    /// The warp moving each `from[i]` onto `to[i]`.
    pub fn new(
        from: Vec<Segment>,
        to: Vec<Segment>,
        params: LineParams,
    ) -> Result<LinesWarp, LinesWarpError> {
        check_lines(&from, &to, &params)?;
        Ok(LinesWarp {
            inverse: LineField::new(&to, &from, params),
            guess: LineField::new(&from, &to, params),
            from,
            to,
            params,
        })
    }

    /// The field that draws images (destination to source).
    pub fn inverse(&self) -> &LineField {
        &self.inverse
    }
}

impl Map for LinesWarp {
    /// The forward map: the point y with inverse(y) = p, by fixed-point steps from the swapped
    /// field's guess (the swapped field itself where the steps do not settle).
    fn apply(&self, p: Point) -> Option<Point> {
        if self.is_identity() {
            return Some(p);
        }
        let guess = self.guess.eval(p);
        let mut y = guess;
        for _ in 0..50 {
            let back = self.inverse.eval(y);
            let (ex, ey) = (p.x - back.x, p.y - back.y);
            if ex * ex + ey * ey < 1e-20 {
                return Some(y);
            }
            y = Point::new(y.x + ex, y.y + ey);
            if !y.is_finite() {
                break;
            }
        }
        let back = self.inverse.eval(y);
        if back.distance(p) < 1e-6 {
            Some(y)
        } else {
            Some(guess)
        }
    }
    fn kind(&self) -> &'static str {
        "lines"
    }
    fn is_identity(&self) -> bool {
        self.from == self.to
    }
    /// The inverse field on an adaptive mesh within 0.1 px of exact, or on nodes `step` apart.
    /// Lines that do not move give an exact identity field (every node reads where it lies).
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        Ok(match request.step {
            Some(step) => super::scattered::field_plan(&self.inverse, request.target, step),
            None => line_plans(&[&self.inverse], request.target)
                .pop()
                .expect("one plan"),
        })
    }
}

impl Timed for LinesWarp {
    type Output = LinesWarp;
    /// The warp to the lines a fraction `t` of the way (midpoints, lengths, angles).
    fn at(&self, t: f64) -> LinesWarp {
        let to = lines_at(&self.from, &self.to, t);
        LinesWarp::new(self.from.clone(), to, self.params).expect("checked lines")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(a: f64, b: f64, c: f64, d: f64) -> Segment {
        Segment::new(Point::new(a, b), Point::new(c, d))
    }

    #[test]
    fn one_line_moved_by_a_similarity_moves_everything_by_it() {
        // Destination line, and its source: rotated 30°, scaled 1.3, shifted.
        let (c, s, k) = (30f64.to_radians().cos(), 30f64.to_radians().sin(), 1.0);
        let sim =
            |p: Point| Point::new(k * (c * p.x - s * p.y) + 5.0, k * (s * p.x + c * p.y) - 3.0);
        let dst = seg(10.0, 20.0, 60.0, 35.0);
        let src = Segment::new(sim(dst.p), sim(dst.q));
        let f = LineField::new(&[dst], &[src], LineParams::default());
        for p in [
            Point::new(0.0, 0.0),
            Point::new(100.0, -40.0),
            Point::new(33.0, 27.5),
        ] {
            assert!(f.eval(p).distance(sim(p)) < 1e-9);
        }
        // Scaled too (v scales with the line), and the paper's v does not scale across it.
        let k = 1.3;
        let sim =
            |p: Point| Point::new(k * (c * p.x - s * p.y) + 5.0, k * (s * p.x + c * p.y) - 3.0);
        let src = Segment::new(sim(dst.p), sim(dst.q));
        let f = LineField::new(&[dst], &[src], LineParams::default());
        let off = Point::new(20.0, 60.0);
        assert!(f.eval(off).distance(sim(off)) < 1e-9);
        let paper = LineParams {
            paper_v: true,
            ..LineParams::default()
        };
        let g = LineField::new(&[dst], &[src], paper);
        assert!(g.eval(off).distance(sim(off)) > 1.0);
        assert!(g.eval(dst.p).distance(sim(dst.p)) < 1e-9);
    }

    #[test]
    fn unchanged_lines_give_exactly_the_identity_and_ends_are_exact() {
        let l = vec![seg(1.0, 2.0, 30.0, 4.0), seg(5.0, 50.0, 40.0, 45.0)];
        let f = LineField::new(&l, &l, LineParams::default());
        for p in [Point::new(0.3, 7.1), Point::new(17.0, 23.0)] {
            assert_eq!(f.eval(p), p);
        }
        let m = vec![seg(3.0, 2.0, 30.0, 14.0), seg(9.0, 50.0, 40.0, 60.0)];
        assert_eq!(lines_at(&l, &m, 0.0), l);
        assert_eq!(lines_at(&l, &m, 1.0), m);
        let half = lines_at(&l, &m, 0.5);
        let len = |s: &Segment| s.length();
        assert!((len(&half[0]) - (len(&l[0]) + len(&m[0])) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn forward_map_inverts_the_drawing_field() {
        let from = vec![seg(10.0, 10.0, 50.0, 12.0), seg(20.0, 60.0, 22.0, 90.0)];
        let to = vec![seg(14.0, 8.0, 52.0, 20.0), seg(18.0, 64.0, 26.0, 95.0)];
        let w = LinesWarp::new(from, to, LineParams::default()).unwrap();
        let p = Point::new(30.0, 40.0);
        let y = w.apply(p).unwrap();
        assert!(w.inverse().eval(y).distance(p) < 1e-6);
    }

    #[test]
    fn box_test() {
        let (p, q) = (Point::new(0.0, 0.0), Point::new(10.0, 10.0));
        assert!(segment_meets_box(p, q, [4.0, 4.0, 6.0, 6.0]));
        assert!(!segment_meets_box(p, q, [6.0, 0.0, 9.0, 3.0]));
        assert!(segment_meets_box(p, q, [-5.0, -5.0, 1.0, 1.0]));
    }
}
