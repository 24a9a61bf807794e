//! Key-frame interpolation of drawings: elements paired by id (else document order), their
//! outlines by area rank, each pair interpolated by control points (same curve structure) or by
//! matched resampled vertices; unmatched outlines grow from or shrink to their centroid. Key times
//! give the key drawings exactly. A motion path carries the in-betweens along a curve in its
//! moving frame (the lecture's S(u,v) = C(v) + components along the frame axes n1(v), n2(v)).

use super::correspond::{align_same_structure, centroid, dense, match_outlines, Matched};
use super::paint::{lerp_optional, lerp_stroke};
use super::{Drawing, Seg, Shape, Style, Subpath};
use warpmorph_core::ease::Ease;
use warpmorph_core::geom::Point;
use warpmorph_core::map::Timed;

/// How outlines are matched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchOptions {
    /// Longest piece when an outline must be resampled (flubber's default: 10).
    pub max_segment: f64,
    /// Whether a matched outline may be traversed the other way round.
    pub allow_reverse: bool,
}

impl Default for MatchOptions {
    fn default() -> Self {
        MatchOptions {
            max_segment: 10.0,
            allow_reverse: true,
        }
    }
}

/// Two outlines paired for in-betweening.
#[derive(Clone, Debug)]
pub enum SubPair {
    /// Same structure: control points interpolate directly.
    Same(Subpath, Subpath),
    /// Resampled and matched vertices.
    Matched(Matched),
}

impl SubPair {
    /// The pair's corresponding vertices (on-curve points of a same-structure pair, matched
    /// vertices otherwise), and whether the outlines are closed.
    pub fn vertices(&self) -> (Vec<Point>, Vec<Point>, bool) {
        match self {
            SubPair::Same(a, b) => {
                let pts = |s: &Subpath| -> Vec<Point> {
                    std::iter::once(s.start)
                        .chain(s.segs.iter().map(|g| g.end()))
                        .collect()
                };
                (pts(a), pts(b), a.closed)
            }
            SubPair::Matched(m) => (m.a.clone(), m.b.clone(), m.closed),
        }
    }

    /// The first outline of the pair with the vertices that are interpolated: its own
    /// control points for a same-structure pair, the matched vertices as a polyline otherwise
    /// (in-betweens refit those with cubics).
    pub fn first(&self) -> Subpath {
        match self {
            SubPair::Same(..) => lerp_sub(self, 0.0),
            SubPair::Matched(m) => Subpath::polyline(&m.a, m.closed),
        }
    }

    /// The second outline of the pair, likewise.
    pub fn second(&self) -> Subpath {
        match self {
            SubPair::Same(..) => lerp_sub(self, 1.0),
            SubPair::Matched(m) => Subpath::polyline(&m.b, m.closed),
        }
    }
}

/// Two shapes paired for in-betweening: their paints and their outlines, paired.
#[derive(Clone, Debug)]
pub struct ShapePair {
    /// Paint of the first.
    pub a: Style,
    /// Paint of the second.
    pub b: Style,
    /// The id the in-between takes.
    pub id: String,
    /// The layer it is drawn in: one of the first key's layers, or one of the second's
    /// numbered after them ([`in_between_layers`]).
    pub layer: Option<usize>,
    /// The shapes' indices in the first and the second drawing (`None` for a side without one).
    pub sources: (Option<usize>, Option<usize>),
    /// Their outlines, paired.
    pub subs: Vec<SubPair>,
}

/// Area of an outline's dense polygon (absolute), for ranking.
fn abs_area(sp: &Subpath) -> f64 {
    super::correspond::area2(&dense(sp)).abs()
}

/// An outline collapsed to a point: its own vertex count, all at its centroid.
fn collapsed(m: &[Point]) -> Vec<Point> {
    vec![centroid(m); m.len()]
}

fn pair_subpaths(a: &[Subpath], b: &[Subpath], opts: MatchOptions) -> Vec<SubPair> {
    let rank = |v: &[Subpath]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&i, &j| abs_area(&v[j]).total_cmp(&abs_area(&v[i])));
        idx
    };
    let (ra, rb) = (rank(a), rank(b));
    let mut out = Vec::new();
    for k in 0..ra.len().max(rb.len()) {
        out.push(match (ra.get(k), rb.get(k)) {
            (Some(&i), Some(&j)) => match align_same_structure(&a[i], &b[j], opts.allow_reverse) {
                Some((ai, bj)) => SubPair::Same(ai, bj),
                None => SubPair::Matched(match_outlines(
                    &a[i],
                    &b[j],
                    opts.max_segment,
                    opts.allow_reverse,
                )),
            },
            (Some(&i), None) => {
                let m = match_outlines(&a[i], &a[i], opts.max_segment, false);
                SubPair::Matched(Matched {
                    b: collapsed(&m.a),
                    ..m
                })
            }
            (None, Some(&j)) => {
                let m = match_outlines(&b[j], &b[j], opts.max_segment, false);
                SubPair::Matched(Matched {
                    a: collapsed(&m.b),
                    ..m
                })
            }
            (None, None) => unreachable!(),
        });
    }
    out
}

/// How two key drawings are paired for in-betweening (what `tween` interpolates and `align`
/// shows): elements by id where both have one, then the rest in document order; within a pair,
/// outlines by area rank, matched by [`align_same_structure`] or [`match_outlines`]; an element
/// or outline without a partner paired with itself collapsed to its centroid.
pub fn pair_shapes(a: &Drawing, b: &Drawing, opts: MatchOptions) -> Vec<ShapePair> {
    // By id where both sides have it, then the rest in document order.
    let mut used_b = vec![false; b.shapes.len()];
    let mut partner: Vec<Option<usize>> = a
        .shapes
        .iter()
        .map(|s| {
            if s.id.is_empty() {
                return None;
            }
            let j = b.shapes.iter().position(|t| t.id == s.id)?;
            used_b[j] = true;
            Some(j)
        })
        .collect();
    let mut rest_b = (0..b.shapes.len()).filter(|&j| !used_b[j]);
    for p in partner.iter_mut().filter(|p| p.is_none()) {
        *p = rest_b.next();
    }
    let mut out: Vec<ShapePair> = a
        .shapes
        .iter()
        .zip(&partner)
        .enumerate()
        .map(|(i, (s, p))| match p {
            Some(j) => {
                let t = &b.shapes[*j];
                ShapePair {
                    a: s.style.clone(),
                    b: t.style.clone(),
                    id: s.id.clone(),
                    layer: s.layer,
                    sources: (Some(i), Some(*j)),
                    subs: pair_subpaths(&s.subpaths, &t.subpaths, opts),
                }
            }
            None => ShapePair {
                a: s.style.clone(),
                b: s.style.clone(),
                id: s.id.clone(),
                layer: s.layer,
                sources: (Some(i), None),
                subs: pair_subpaths(&s.subpaths, &[], opts),
            },
        })
        .collect();
    for j in rest_b {
        let t = &b.shapes[j];
        out.push(ShapePair {
            a: t.style.clone(),
            b: t.style.clone(),
            id: t.id.clone(),
            layer: t.layer.map(|l| l + a.layers.len()),
            sources: (None, Some(j)),
            subs: pair_subpaths(&[], &t.subpaths, opts),
        });
    }
    out
}

/// The paint at `t` between two styles (the rules are [`super::paint`]'s); the fill rule,
/// paint order and anti-aliasing switch half way.
fn lerp_style(a: &Style, b: &Style, t: f64) -> Style {
    Style {
        fill: lerp_optional(a.fill.as_ref(), b.fill.as_ref(), t),
        even_odd: if t < 0.5 { a.even_odd } else { b.even_odd },
        stroke: lerp_stroke(a.stroke.as_ref(), b.stroke.as_ref(), t),
        stroke_first: if t < 0.5 {
            a.stroke_first
        } else {
            b.stroke_first
        },
        anti_alias: a.anti_alias || b.anti_alias,
    }
}

fn lerp_sub(p: &SubPair, t: f64) -> Subpath {
    match p {
        SubPair::Same(a, b) => Subpath {
            start: a.start.lerp(b.start, t),
            segs: a
                .segs
                .iter()
                .zip(&b.segs)
                .map(|(x, y)| match (*x, *y) {
                    (Seg::Line(p), Seg::Line(q)) => Seg::Line(p.lerp(q, t)),
                    (Seg::Cubic(a1, a2, ap), Seg::Cubic(b1, b2, bp)) => {
                        Seg::Cubic(a1.lerp(b1, t), a2.lerp(b2, t), ap.lerp(bp, t))
                    }
                    _ => unreachable!("same structure"),
                })
                .collect(),
            closed: a.closed,
        },
        SubPair::Matched(m) => {
            let pts: Vec<Point> = m.a.iter().zip(&m.b).map(|(p, q)| p.lerp(*q, t)).collect();
            // Refitted as cubics through the interpolated vertices (within FIT_TOLERANCE), so
            // in-betweens stay smooth and compact.
            super::fit::fit_outline(&pts, m.closed, FIT_TOLERANCE)
        }
    }
}

/// The layers of an in-between of `a` and `b`: `a`'s, then `b`'s (numbered after them), with
/// their clip paths and masks as in their key.
pub fn in_between_layers(a: &Drawing, b: &Drawing) -> Vec<super::Layer> {
    let n = a.layers.len();
    a.layers
        .iter()
        .cloned()
        .chain(b.layers.iter().map(|l| super::Layer {
            parent: l.parent.map(|p| p + n),
            ..l.clone()
        }))
        .collect()
}

/// How far (user units) a refitted in-between may pass from its interpolated vertices.
pub const FIT_TOLERANCE: f64 = 0.1;

/// A curve that in-betweens travel along, parametrised by arc length.
#[derive(Clone, Debug)]
pub struct MotionPath {
    pts: Vec<Point>,
    cum: Vec<f64>,
}

impl MotionPath {
    /// The path through the points of a dense polyline (at least two distinct).
    pub fn new(pts: Vec<Point>) -> Option<MotionPath> {
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            cum.push(cum.last().unwrap() + w[0].distance(w[1]));
        }
        (*cum.last()? > 0.0).then_some(MotionPath { pts, cum })
    }

    /// The point and unit tangent angle at fraction `v` of the length.
    pub fn at(&self, v: f64) -> (Point, f64) {
        let total = *self.cum.last().unwrap();
        let s = v.clamp(0.0, 1.0) * total;
        let i = self
            .cum
            .partition_point(|&c| c < s)
            .clamp(1, self.pts.len() - 1);
        let (a, b) = (self.pts[i - 1], self.pts[i]);
        let l = (self.cum[i] - self.cum[i - 1]).max(1e-300);
        let d = b - a;
        (
            a.lerp(b, ((s - self.cum[i - 1]) / l).clamp(0.0, 1.0)),
            d.y.atan2(d.x),
        )
    }
}

/// A key-frame animation of drawings.
///
/// ```
/// use warpmorph_core::{Ease, Point, Timed};
/// use warpmorph_vector::{Drawing, Shape, Style, Subpath, Tween};
/// let key = |r: f64| Drawing::new(32.0, 32.0, vec![Shape {
///     subpaths: vec![Subpath::circle(Point::new(16.0, 16.0), r)],
///     style: Style::filled([0.0, 0.0, 0.0, 1.0]),
///     ..Shape::default()
/// }]);
/// let tw = Tween::new(vec![key(4.0), key(12.0)], vec![0.0, 1.0], vec![Ease::Linear], Default::default()).unwrap();
/// let mid = tw.at(0.5);
/// let r = mid.shapes[0].subpaths[0].start.distance(Point::new(16.0, 16.0));
/// assert!((r - 8.0).abs() < 0.1, "{r}");
/// ```
#[derive(Clone, Debug)]
pub struct Tween {
    keys: Vec<Drawing>,
    times: Vec<f64>,
    eases: Vec<Ease>,
    pairs: Vec<Vec<ShapePair>>,
    path: Option<(MotionPath, bool)>,
    /// Per key, per shape: whether it rides the path.
    riders: Vec<Vec<bool>>,
}

/// The centroid of shapes: of the area their closed outlines enclose (signed, so holes of the
/// opposite winding subtract), or, when that area is nil, of their outlines' length.
pub fn shapes_centroid<'a>(shapes: impl Iterator<Item = &'a Shape> + Clone) -> Option<Point> {
    let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for sp in shapes
        .clone()
        .flat_map(|s| &s.subpaths)
        .filter(|sp| sp.closed)
    {
        let pts = sp.flatten(0.01);
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let c = p.x * q.y - q.x * p.y;
            area += c;
            cx += (p.x + q.x) * c;
            cy += (p.y + q.y) * c;
        }
    }
    if area.abs() > 1e-9 {
        return Some(Point::new(cx / (3.0 * area), cy / (3.0 * area)));
    }
    let (mut len, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for sp in shapes.flat_map(|s| &s.subpaths) {
        let pts = sp.flatten(0.01);
        for w in pts.windows(2) {
            let l = w[0].distance(w[1]);
            let m = w[0].midpoint(w[1]);
            len += l;
            sx += m.x * l;
            sy += m.y * l;
        }
    }
    (len > 0.0).then(|| Point::new(sx / len, sy / len))
}

/// Which shapes of each key ride a motion path: those named (by their id or a group's), or,
/// with no names, every shape that is not the same (outlines and paint) in every key.
fn riders(keys: &[Drawing], ids: Option<&[String]>) -> Vec<Vec<bool>> {
    keys.iter()
        .map(|k| {
            k.shapes
                .iter()
                .map(|s| match ids {
                    Some(ids) => {
                        ids.contains(&s.id)
                            || layer_ids(k, s.layer).any(|id| ids.iter().any(|i| i == id))
                    }
                    None => !keys.iter().all(|o| o.shapes.iter().any(|t| same(s, t))),
                })
                .collect()
        })
        .collect()
}

fn same(a: &Shape, b: &Shape) -> bool {
    a.subpaths == b.subpaths && a.style == b.style
}

fn layer_ids(d: &Drawing, layer: Option<usize>) -> impl Iterator<Item = &str> {
    d.layer_chain(layer)
        .into_iter()
        .map(|l| d.layers[l].id.as_str())
        .filter(|id| !id.is_empty())
}

/// A key-frame set that cannot be animated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TweenError {
    /// Fewer than two keys.
    #[error("{0} key(s) given: a tween needs at least 2")]
    TooFewKeys(usize),
    /// Key times not increasing within [0, 1].
    #[error("key times must increase from 0 to 1, got {0:?}")]
    Times(Vec<f64>),
    /// Eases do not match the segments.
    #[error("{eases} eases for {segments} segments between keys: give one, or one per segment")]
    Eases {
        /// How many eases.
        eases: usize,
        /// How many segments.
        segments: usize,
    },
}

impl Tween {
    /// Keys at `times` (increasing, first 0, last 1), one ease per segment (or one for all).
    pub fn new(
        keys: Vec<Drawing>,
        times: Vec<f64>,
        eases: Vec<Ease>,
        opts: MatchOptions,
    ) -> Result<Tween, TweenError> {
        if keys.len() < 2 {
            return Err(TweenError::TooFewKeys(keys.len()));
        }
        let ok = times.len() == keys.len()
            && times[0] == 0.0
            && *times.last().unwrap() == 1.0
            && times.windows(2).all(|w| w[0] < w[1]);
        if !ok {
            return Err(TweenError::Times(times));
        }
        let segments = keys.len() - 1;
        let eases = match eases.len() {
            1 => vec![eases[0]; segments],
            n if n == segments => eases,
            n => return Err(TweenError::Eases { eases: n, segments }),
        };
        let pairs = keys
            .windows(2)
            .map(|w| pair_shapes(&w[0], &w[1], opts))
            .collect();
        let riders = riders(&keys, None);
        Ok(Tween {
            keys,
            times,
            eases,
            pairs,
            path: None,
            riders,
        })
    }

    /// Carries the riders along `path`: at every frame their centroid ([`shapes_centroid`]) is
    /// on it, at the point its arc length reaches at that time, so a key's frame is the key
    /// exactly where the path passes through its riders' centroid at the key's time; `orient`
    /// turns them with its tangent. The riders are the shapes not the same in every key.
    pub fn with_path(mut self, path: MotionPath, orient: bool) -> Tween {
        self.path = Some((path, orient));
        self
    }

    /// Makes the shapes with one of `ids` (their own or one of their groups') the riders of
    /// the motion path; `None` when no shape of any key has one of them.
    pub fn with_riders(mut self, ids: &[String]) -> Option<Tween> {
        let r = riders(&self.keys, Some(ids));
        r.iter().any(|k| k.contains(&true)).then(|| {
            self.riders = r;
            self
        })
    }

    /// The pairs between key `i` and key `i + 1`.
    pub fn pairs(&self, i: usize) -> &[ShapePair] {
        &self.pairs[i]
    }
}

impl Timed for Tween {
    type Output = Drawing;
    /// The drawing at time `t` in [0, 1]; at a key's time, that key exactly (without a path).
    fn at(&self, t: f64) -> Drawing {
        let t = t.clamp(0.0, 1.0);
        let i = self
            .times
            .partition_point(|&x| x <= t)
            .clamp(1, self.times.len() - 1)
            - 1;
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let local = (t - t0) / (t1 - t0);
        // The drawing and which of its shapes ride the path.
        let (mut plain, ride) = if local <= 0.0 {
            (self.keys[i].clone(), self.riders[i].clone())
        } else if local >= 1.0 {
            (self.keys[i + 1].clone(), self.riders[i + 1].clone())
        } else {
            let b = self.eases[i].apply(local);
            let canvas = &self.keys[0];
            let (ka, kb) = (&self.keys[i], &self.keys[i + 1]);
            let mut unsupported = ka.unsupported.clone();
            unsupported.extend(
                kb.unsupported
                    .iter()
                    .filter(|n| !ka.unsupported.contains(n))
                    .cloned(),
            );
            let ride = self.pairs[i]
                .iter()
                .map(|p| {
                    p.sources.0.is_some_and(|j| self.riders[i][j])
                        || p.sources.1.is_some_and(|j| self.riders[i + 1][j])
                })
                .collect();
            let d = Drawing {
                width: canvas.width,
                height: canvas.height,
                shapes: self.pairs[i]
                    .iter()
                    .map(|p| Shape {
                        id: p.id.clone(),
                        subpaths: p.subs.iter().map(|s| lerp_sub(s, b)).collect(),
                        style: lerp_style(&p.a, &p.b, b),
                        layer: p.layer,
                    })
                    .collect(),
                layers: in_between_layers(ka, kb),
                unsupported,
            };
            (d, ride)
        };
        let Some((path, orient)) = &self.path else {
            return plain;
        };
        // The straight travel of the riders' centroid is replaced by the curve C(t): the riders
        // move rigidly, their centroid onto C(t), turned by the tangent's angle since the start.
        let riding = || {
            plain
                .shapes
                .iter()
                .zip(&ride)
                .filter(|(_, r)| **r)
                .map(|(s, _)| s)
        };
        let Some(r) = shapes_centroid(riding()) else {
            return plain;
        };
        let (c, angle) = path.at(t);
        let turn = if *orient { angle - path.at(0.0).1 } else { 0.0 };
        if turn == 0.0 && c == r {
            return plain;
        }
        let (cs, sn) = (turn.cos(), turn.sin());
        // p -> c + R(turn) (p - r)
        let m = warpmorph_core::geom::Affine::new([
            cs,
            -sn,
            c.x - (cs * r.x - sn * r.y),
            sn,
            cs,
            c.y - (sn * r.x + cs * r.y),
        ]);
        for (s, _) in plain.shapes.iter_mut().zip(&ride).filter(|(_, r)| **r) {
            s.transform(&m);
        }
        plain
    }
}

/// Every point (and control point) of a drawing moved by `f`.
pub fn map_drawing(d: &Drawing, f: impl Fn(Point) -> Point) -> Drawing {
    let mut out = d.clone();
    for subs in out.outlines_mut() {
        for sp in subs {
            sp.map_points(&f);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drawing(subpaths: Vec<Subpath>) -> Drawing {
        Drawing {
            width: 200.0,
            height: 200.0,
            shapes: vec![Shape {
                id: "s".into(),
                subpaths,
                style: Style::filled([0.0, 0.0, 0.0, 1.0]),
                ..Shape::default()
            }],
            ..Drawing::default()
        }
    }

    fn circle(c: Point, r: f64) -> Subpath {
        Subpath::circle(c, r)
    }

    fn square(c: Point, h: f64, turn: f64) -> Subpath {
        let corner = |k: usize| {
            let a = turn + std::f64::consts::FRAC_PI_2 * k as f64 + std::f64::consts::FRAC_PI_4;
            Point::new(c.x + h * a.cos(), c.y + h * a.sin())
        };
        Subpath {
            start: corner(0),
            segs: (1..4).map(|k| Seg::Line(corner(k))).collect(),
            closed: true,
        }
    }

    #[test]
    fn key_times_give_the_keys_exactly() {
        let a = drawing(vec![circle(Point::new(100.0, 100.0), 30.0)]);
        let b = drawing(vec![square(Point::new(90.0, 110.0), 40.0, 0.2)]);
        let tw = Tween::new(
            vec![a.clone(), b.clone()],
            vec![0.0, 1.0],
            vec![Ease::Smooth],
            MatchOptions::default(),
        )
        .unwrap();
        assert_eq!(tw.at(0.0), a);
        assert_eq!(tw.at(1.0), b);
    }

    #[test]
    fn a_circle_to_a_larger_circle_stays_a_circle() {
        let a = drawing(vec![circle(Point::new(100.0, 100.0), 20.0)]);
        let b = drawing(vec![circle(Point::new(100.0, 100.0), 60.0)]);
        let tw = Tween::new(
            vec![a, b],
            vec![0.0, 1.0],
            vec![Ease::Linear],
            MatchOptions::default(),
        )
        .unwrap();
        let mid = tw.at(0.5);
        let pts = dense(&mid.shapes[0].subpaths[0]);
        let worst = pts
            .iter()
            .map(|p| (p.distance(Point::new(100.0, 100.0)) - 40.0).abs() / 40.0)
            .fold(0.0, f64::max);
        assert!(worst < 0.005, "radius error {:.4} %", worst * 100.0);
    }

    fn crosses(p: &[Point]) -> bool {
        let n = p.len();
        let seg = |i: usize| (p[i], p[(i + 1) % n]);
        let orient = |a: Point, b: Point, c: Point| (b - a).cross(c - a);
        for i in 0..n {
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                let ((a, b), (c, d)) = (seg(i), seg(j));
                if orient(a, b, c) * orient(a, b, d) < 0.0
                    && orient(c, d, a) * orient(c, d, b) < 0.0
                {
                    return true;
                }
            }
        }
        false
    }

    #[test]
    fn a_square_to_a_square_turned_90_degrees_never_crosses_itself() {
        // Corner order differs (the second starts a quarter turn on) but the shapes are equal
        // sets: the match must find the start that keeps every in-between a square.
        let a = drawing(vec![square(Point::new(100.0, 100.0), 50.0, 0.0)]);
        let b = drawing(vec![square(
            Point::new(100.0, 100.0),
            50.0,
            std::f64::consts::FRAC_PI_2 + 0.3,
        )]);
        let tw = Tween::new(
            vec![a, b],
            vec![0.0, 1.0],
            vec![Ease::Linear],
            MatchOptions::default(),
        )
        .unwrap();
        for k in 1..10 {
            let d = tw.at(k as f64 / 10.0);
            let sp = &d.shapes[0].subpaths[0];
            let pts: Vec<Point> = std::iter::once(sp.start)
                .chain(sp.segs.iter().map(|s| s.end()))
                .collect();
            assert!(!crosses(&pts), "t = {}", k as f64 / 10.0);
            assert!(super::super::correspond::area2(&pts).abs() > 1000.0);
        }
    }

    #[test]
    fn a_square_listed_from_another_corner_is_realigned_not_collapsed() {
        let a = drawing(vec![square(Point::new(100.0, 100.0), 50.0, 0.0)]);
        let sq = square(Point::new(100.0, 100.0), 50.0, 0.0);
        let b = drawing(vec![super::super::correspond::rotate_subpath(
            &super::super::correspond::explicit_close(&sq),
            2,
        )]);
        let tw = Tween::new(
            vec![a.clone(), b],
            vec![0.0, 1.0],
            vec![Ease::Linear],
            MatchOptions::default(),
        )
        .unwrap();
        // The same square in another order: every in-between is that square.
        let mid = tw.at(0.5);
        assert!(dense(&mid.shapes[0].subpaths[0])
            .iter()
            .zip(dense(&a.shapes[0].subpaths[0]))
            .all(|(p, q)| p.distance(q) < 1e-9));
    }

    #[test]
    fn unmatched_outlines_grow_from_their_centroid() {
        let a = drawing(vec![circle(Point::new(60.0, 60.0), 30.0)]);
        let b = drawing(vec![
            circle(Point::new(60.0, 60.0), 30.0),
            square(Point::new(150.0, 150.0), 20.0, 0.0),
        ]);
        let tw = Tween::new(
            vec![a, b],
            vec![0.0, 1.0],
            vec![Ease::Linear],
            MatchOptions::default(),
        )
        .unwrap();
        let early = tw.at(1e-6);
        let grown = &early.shapes[0].subpaths[1];
        let pts = dense(grown);
        assert!(pts
            .iter()
            .all(|p| p.distance(Point::new(150.0, 150.0)) < 0.01));
    }
}
