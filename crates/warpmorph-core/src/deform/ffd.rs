//! Free-form deformation (Sederberg and Parry) in 2D. A local frame P0, S, T (not necessarily
//! unit or orthogonal) gives every point local coordinates by the lecture's cross products,
//! s = (T x (P - P0)) / (T x S) and t = (S x (P - P0)) / (S x T); a control lattice
//! P_ij = P0 + (i/l)S + (j/m)T of degrees l, m is moved, and a point inside the frame goes to the
//! Bernstein sum Σ_i Σ_j C(l,i)(1-s)^(l-i)s^i · C(m,j)(1-t)^(m-j)t^j · P_ij. Points outside the
//! frame (s or t outside [0, 1]) stay where they are.
//!
//! Nesting (hierarchical FFD): a child FFD whose frame and lattice are given in the parent's
//! local (s, t) coordinates deforms those coordinates before the parent's sum, so it moves with
//! the parent.

use crate::geom::{Point, Vec2};
use crate::map::{Map, Timed};

/// The frame of an FFD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Origin.
    pub p0: Point,
    /// First axis.
    pub s: Vec2,
    /// Second axis.
    pub t: Vec2,
}

/// A frame that spans no area.
#[derive(Debug, Clone, PartialEq)]
pub struct DegenerateFrame {
    /// S.x.
    pub sx: f64,
    /// S.y.
    pub sy: f64,
    /// T.x.
    pub tx: f64,
    /// T.y.
    pub ty: f64,
    /// Whether the frame has a coordinate that is not finite (else S and T are parallel).
    pub not_finite: bool,
}

impl std::fmt::Display for DegenerateFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (s, t) = ((self.sx, self.sy), (self.tx, self.ty));
        if self.not_finite {
            write!(
                f,
                "the FFD frame has a coordinate that is not a finite number: S = ({}, {}), T = ({}, {})",
                s.0, s.1, t.0, t.1
            )
        } else {
            write!(
                f,
                "the FFD frame is degenerate: S = ({}, {}) and T = ({}, {}) are parallel (or zero)",
                s.0, s.1, t.0, t.1
            )
        }
    }
}

impl std::error::Error for DegenerateFrame {}

impl Frame {
    /// The frame, refused when a coordinate is not finite or S and T are parallel.
    pub fn new(p0: Point, s: Vec2, t: Vec2) -> Result<Frame, DegenerateFrame> {
        let not_finite = ![p0.x, p0.y, s.x, s.y, t.x, t.y]
            .iter()
            .all(|v| v.is_finite());
        if not_finite || s.cross(t).abs() <= 1e-12 * (s.length() * t.length()).max(1e-300) {
            return Err(DegenerateFrame {
                sx: s.x,
                sy: s.y,
                tx: t.x,
                ty: t.y,
                not_finite,
            });
        }
        Ok(Frame { p0, s, t })
    }

    /// Local coordinates (s, t) of `p`: P = P0 + sS + tT.
    pub fn local(&self, p: Point) -> (f64, f64) {
        let d = p - self.p0;
        (
            self.t.cross(d) / self.t.cross(self.s),
            self.s.cross(d) / self.s.cross(self.t),
        )
    }

    /// The global point of local (s, t).
    pub fn global(&self, s: f64, t: f64) -> Point {
        self.p0 + self.s * s + self.t * t
    }
}

/// A 2D free-form deformation.
///
/// ```
/// use warpmorph_core::deform::Frame;
/// use warpmorph_core::{Ffd, Map, Point, Vec2};
/// let frame = Frame::new(Point::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(0.0, 10.0)).unwrap();
/// // Degree 1 a side: the four corners, the top two moved right.
/// let control = vec![Point::new(2.0, 0.0), Point::new(12.0, 0.0), Point::new(0.0, 10.0), Point::new(10.0, 10.0)];
/// let ffd = Ffd::new(frame, 1, 1, control).unwrap();
/// let p = ffd.apply(Point::new(5.0, 0.0)).unwrap();
/// assert!((p.x - 7.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct Ffd {
    frame: Frame,
    /// Degree along S (l) and along T (m).
    degree: (usize, usize),
    /// The binomial coefficients of both degrees.
    binomials: (Vec<f64>, Vec<f64>),
    /// Moved control points, (l + 1) x (m + 1), row by row (j outer, i inner).
    control: Vec<Point>,
    /// Children in this FFD's local coordinates, applied before its own sum.
    children: Vec<Ffd>,
}

/// Largest supported degree along each axis (Bernstein weights by de Casteljau's recurrence
/// stay accurate far beyond it).
pub const MAX_DEGREE: usize = 256;

/// A control lattice that cannot make an FFD.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FfdError {
    /// Degree 0 or above [`MAX_DEGREE`].
    #[error("an FFD lattice of {cols}x{rows} control points has degrees {} x {}: each must be 1 to {MAX_DEGREE} (2 to {} points a side)", cols.saturating_sub(1), rows.saturating_sub(1), MAX_DEGREE + 1)]
    Degree {
        /// Points per row.
        cols: usize,
        /// Rows.
        rows: usize,
    },
    /// The control point count is not (l + 1)(m + 1).
    #[error("an FFD of degrees {l} x {m} needs {} control points, got {got}", (l + 1) * (m + 1))]
    Count {
        /// Degree along S.
        l: usize,
        /// Degree along T.
        m: usize,
        /// Points given.
        got: usize,
    },
    /// A control point that is not finite.
    #[error("FFD control point {index} is not finite")]
    NotFinite {
        /// Its index, row by row.
        index: usize,
    },
}

/// The Bernstein weights of degree `n` at `x` into `out[..=n]`, by de Casteljau's recurrence
/// B(i, k) = (1 - x)·B(i, k - 1) + x·B(i - 1, k - 1): only sums of positive terms, so no
/// cancellation at any degree. O(n²): the reference [`weights`] is checked against.
#[cfg(test)]
fn de_casteljau(n: usize, x: f64, out: &mut [f64]) {
    out[0] = 1.0;
    let u = 1.0 - x;
    for k in 1..=n {
        out[k] = x * out[k - 1];
        for i in (1..k).rev() {
            out[i] = u * out[i] + x * out[i - 1];
        }
        out[0] *= u;
    }
}

/// The binomial coefficients C(n, i), i = 0..=n (exact in f64 up to n = 256 within a relative
/// 1e-15).
fn binomials(n: usize) -> Vec<f64> {
    let mut c = vec![1.0; n + 1];
    for i in 1..=n {
        c[i] = c[i - 1] * (n + 1 - i) as f64 / i as f64;
    }
    c
}

/// The Bernstein weights C(n, i)·x^i·(1 - x)^(n - i) at `x` into `out[..=n]`, from the
/// binomials `c` of degree n, as products of powers built up by multiplication: positive terms
/// only (no cancellation at any degree; equal to de Casteljau's recurrence within a relative
/// 1e-12 up to degree 256, tested), in O(n).
fn weights(c: &[f64], x: f64, out: &mut [f64]) {
    let n = c.len() - 1;
    let u = 1.0 - x;
    // out[i] = C(n, i)·x^i first, then times u^(n - i) from the top down.
    let mut p = 1.0;
    for i in 0..=n {
        out[i] = c[i] * p;
        p *= x;
    }
    let mut q = 1.0;
    for i in (0..=n).rev() {
        out[i] *= q;
        q *= u;
    }
}

impl Ffd {
    /// The undisplaced lattice of degrees (l, m) on `frame`: P_ij = P0 + (i/l)S + (j/m)T.
    pub fn rest_lattice(frame: &Frame, l: usize, m: usize) -> Vec<Point> {
        (0..=m)
            .flat_map(|j| {
                (0..=l).map(move |i| frame.global(i as f64 / l as f64, j as f64 / m as f64))
            })
            .collect()
    }

    /// An FFD with moved control points `control` ((l+1)(m+1) of them, row by row).
    pub fn new(frame: Frame, l: usize, m: usize, control: Vec<Point>) -> Result<Ffd, FfdError> {
        if !(1..=MAX_DEGREE).contains(&l) || !(1..=MAX_DEGREE).contains(&m) {
            return Err(FfdError::Degree {
                cols: l + 1,
                rows: m + 1,
            });
        }
        if control.len() != (l + 1) * (m + 1) {
            return Err(FfdError::Count {
                l,
                m,
                got: control.len(),
            });
        }
        if let Some(index) = control.iter().position(|p| !p.is_finite()) {
            return Err(FfdError::NotFinite { index });
        }
        Ok(Ffd {
            frame,
            degree: (l, m),
            binomials: (binomials(l), binomials(m)),
            control,
            children: Vec::new(),
        })
    }

    /// Nests `child` (frame and lattice in this FFD's local coordinates).
    pub fn with_child(mut self, child: Ffd) -> Ffd {
        self.children.push(child);
        self
    }

    /// The frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    fn deform(&self, p: Point) -> Point {
        let (mut s, mut t) = self.frame.local(p);
        if !(0.0..=1.0).contains(&s) || !(0.0..=1.0).contains(&t) {
            return p;
        }
        for child in &self.children {
            let q = child.deform(Point::new(s, t));
            (s, t) = (q.x, q.y);
        }
        let (l, m) = self.degree;
        // Weights on the stack for the usual degrees, on the heap for the rest.
        const SMALL: usize = 16;
        let (mut sb, mut tb) = ([0.0; SMALL + 1], [0.0; SMALL + 1]);
        let mut heap = Vec::new();
        let (bs, bt): (&mut [f64], &mut [f64]) = if l <= SMALL && m <= SMALL {
            (&mut sb[..=l], &mut tb[..=m])
        } else {
            heap.resize(l + m + 2, 0.0);
            heap.split_at_mut(l + 1)
        };
        weights(&self.binomials.0, s, bs);
        weights(&self.binomials.1, t, bt);
        let nl = l + 1;
        let (mut x, mut y) = (0.0, 0.0);
        for (row, wj) in self.control.chunks_exact(nl).zip(bt.iter()) {
            let (mut rx, mut ry) = (0.0, 0.0);
            for (c, wi) in row.iter().zip(bs.iter()) {
                rx += wi * c.x;
                ry += wi * c.y;
            }
            x += wj * rx;
            y += wj * ry;
        }
        Point::new(x, y)
    }
}

impl Map for Ffd {
    /// The deformed position of `p`; points outside the frame are returned unchanged.
    fn apply(&self, p: Point) -> Option<Point> {
        Some(self.deform(p))
    }
    fn kind(&self) -> &'static str {
        "ffd"
    }
    /// Whether the lattice is undisplaced (and so are the children).
    fn is_identity(&self) -> bool {
        self.control == Ffd::rest_lattice(&self.frame, self.degree.0, self.degree.1)
            && self.children.iter().all(Map::is_identity)
    }
}

impl Timed for Ffd {
    type Output = Ffd;
    /// The FFD a fraction `t` of the way from its rest lattice to its moved one (children too).
    fn at(&self, t: f64) -> Ffd {
        let rest = Ffd::rest_lattice(&self.frame, self.degree.0, self.degree.1);
        Ffd {
            frame: self.frame,
            degree: self.degree,
            binomials: self.binomials.clone(),
            control: rest
                .iter()
                .zip(&self.control)
                .map(|(r, c)| r.lerp(*c, t))
                .collect(),
            children: self.children.iter().map(|c| c.at(t)).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame::new(
            Point::new(10.0, 20.0),
            Vec2::new(80.0, 10.0),
            Vec2::new(-15.0, 60.0),
        )
        .unwrap()
    }

    #[test]
    fn local_coordinates_invert_the_frame() {
        let f = frame();
        let (s, t) = f.local(f.global(0.3, 0.8));
        assert!((s - 0.3).abs() < 1e-12 && (t - 0.8).abs() < 1e-12);
        assert!(Frame::new(
            Point::new(0.0, 0.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(2.0, 4.0)
        )
        .is_err());
    }

    #[test]
    fn the_undisplaced_lattice_is_the_identity_and_a_shift_translates() {
        let f = frame();
        let rest = Ffd::rest_lattice(&f, 3, 2);
        let id = Ffd::new(f, 3, 2, rest.clone()).unwrap();
        let shift = Ffd::new(
            f,
            3,
            2,
            rest.iter().map(|p| *p + Vec2::new(4.0, -3.0)).collect(),
        )
        .unwrap();
        for p in [f.global(0.1, 0.9), f.global(0.5, 0.5), f.global(1.0, 0.0)] {
            assert!(id.deform(p).distance(p) < 1e-9);
            assert!(shift.deform(p).distance(p + Vec2::new(4.0, -3.0)) < 1e-9);
        }
        let outside = Point::new(500.0, 500.0);
        assert_eq!(shift.deform(outside), outside);
    }

    #[test]
    fn degree_one_is_the_bilinear_grid_map_of_the_same_corners() {
        use crate::deform::lattice::Lattice;
        use crate::geom::Grid;
        let f = Frame::new(
            Point::new(0.0, 0.0),
            Vec2::new(100.0, 0.0),
            Vec2::new(0.0, 50.0),
        )
        .unwrap();
        let moved = vec![
            Point::new(3.0, -2.0),
            Point::new(104.0, 6.0),
            Point::new(-5.0, 47.0),
            Point::new(98.0, 55.0),
        ];
        let ffd = Ffd::new(f, 1, 1, moved.clone()).unwrap();
        let rest = Grid {
            cols: 2,
            rows: 2,
            points: Ffd::rest_lattice(&f, 1, 1),
        };
        let lat = Lattice::new(
            rest,
            Grid {
                cols: 2,
                rows: 2,
                points: moved,
            },
        )
        .unwrap();
        for p in [
            Point::new(10.0, 5.0),
            Point::new(77.0, 31.0),
            Point::new(50.0, 25.0),
        ] {
            assert!(ffd.deform(p).distance(lat.apply(p).unwrap()) < 1e-9);
        }
    }

    #[test]
    fn a_nested_ffd_moves_with_its_parent() {
        // Child: a bump in the middle of the parent's unit square; parent: a pure translation.
        let unit = Frame::new(
            Point::new(0.25, 0.25),
            Vec2::new(0.5, 0.0),
            Vec2::new(0.0, 0.5),
        )
        .unwrap();
        let mut bump = Ffd::rest_lattice(&unit, 2, 2);
        bump[4] += Vec2::new(0.1, 0.0);
        let child = Ffd::new(unit, 2, 2, bump).unwrap();
        let f = frame();
        let shifted: Vec<Point> = Ffd::rest_lattice(&f, 2, 2)
            .iter()
            .map(|p| *p + Vec2::new(7.0, 0.0))
            .collect();
        let parent = Ffd::new(f, 2, 2, shifted)
            .unwrap()
            .with_child(child.clone());
        let p = f.global(0.5, 0.5);
        // Child first in local coordinates, then the parent's translation.
        let q = child.deform(Point::new(0.5, 0.5));
        let want = f.global(q.x, q.y) + Vec2::new(7.0, 0.0);
        assert!(parent.deform(p).distance(want) < 1e-9);
        assert!((q.x - 0.5).abs() > 0.01);
    }

    #[test]
    fn high_degrees_stay_exact_and_too_high_ones_are_refused() {
        let f = frame();
        for n in [31usize, 32, 100, 256] {
            let rest = Ffd::rest_lattice(&f, n, 2);
            let ffd = Ffd::new(f, n, 2, rest).unwrap();
            for (s, t) in [(0.37, 0.5), (0.999, 0.01), (0.5, 0.5)] {
                let p = f.global(s, t);
                // Degree elevation of a linear map is the same linear map.
                assert!(ffd.deform(p).distance(p) < 1e-9, "degree {n}");
            }
        }
        assert!(matches!(
            Ffd::new(f, 257, 2, vec![Point::new(0.0, 0.0); 258 * 3]),
            Err(FfdError::Degree { cols: 258, .. })
        ));
        assert!(Ffd::new(f, 2, 2, vec![Point::new(0.0, 0.0); 5]).is_err());
    }

    #[test]
    fn bernstein_weights_sum_to_one_and_match_the_power_form_and_de_casteljau() {
        let mut w = [0.0; MAX_DEGREE + 1];
        weights(&binomials(5), 0.3, &mut w);
        let power = |i: u32| {
            let c = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0][i as usize];
            c * 0.7f64.powi(5 - i as i32) * 0.3f64.powi(i as i32)
        };
        for (i, wi) in w.iter().enumerate().take(6) {
            assert!((wi - power(i as u32)).abs() < 1e-15);
        }
        weights(&binomials(256), 0.77, &mut w);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mut d = [0.0; MAX_DEGREE + 1];
        for n in [1usize, 3, 17, 31, 32, 100, 256] {
            for x in [0.0, 1e-3, 0.37, 0.5, 0.9, 1.0] {
                weights(&binomials(n), x, &mut w);
                de_casteljau(n, x, &mut d);
                for i in 0..=n {
                    assert!(
                        (w[i] - d[i]).abs() <= 1e-12 * d[i] + 1e-30,
                        "n {n} x {x} i {i}: {} vs {}",
                        w[i],
                        d[i]
                    );
                }
            }
        }
    }
}
