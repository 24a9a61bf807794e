//! Deforming shapes: a map moves outline vertices. Straight edges (and curves, flattened in rest
//! space first) are split adaptively wherever the deformed midpoint strays more than the
//! tolerance from the deformed chord, so edges bend smoothly without multiplying nodes where the
//! map is flat. A map that follows a vertex graph (a pull, whose rings run along the outline)
//! subdivides edges uniformly instead, into pieces at most [`PULL_EDGE`] units long.

use super::{Drawing, Subpath};
use warpmorph_core::geom::Point;
use warpmorph_core::map::{Map, MapError};

/// Longest edge, in user units, when a pull forces uniform subdivision.
pub const PULL_EDGE: f64 = 4.0;

/// Most vertices the deformed outlines of one drawing may have (some 4 million).
pub const MAX_OUTLINE_VERTICES: usize = 1 << 22;

fn over_budget() -> MapError {
    MapError::TooManyOutlineVertices {
        limit: MAX_OUTLINE_VERTICES,
    }
}

/// The rest outline of a subpath as a polyline (start first; closed outlines do not repeat it).
fn polyline(sp: &Subpath, tol: f64) -> Vec<Point> {
    let mut pts = sp.flatten(tol);
    if sp.closed && pts.len() > 1 && pts.last() == pts.first() {
        pts.pop();
    }
    pts
}

fn moved(map: &(impl Map + ?Sized), p: Point) -> Result<Point, MapError> {
    map.apply(p).ok_or(MapError::Outside {
        domain: map.domain(),
        x: p.x,
        y: p.y,
    })
}

/// Appends the deformed edge from `a` to `b` (each a rest point with its image; f(a) not
/// appended) to `out`, split where it bends.
fn adaptive(
    map: &(impl Map + ?Sized),
    (a, fa): (Point, Point),
    (b, fb): (Point, Point),
    tol: f64,
    depth: u32,
    out: &mut Vec<Point>,
) -> Result<(), MapError> {
    let m = a.midpoint(b);
    let fm = moved(map, m)?;
    if depth < 16 && fm.distance(fa.midpoint(fb)) > tol {
        adaptive(map, (a, fa), (m, fm), tol, depth + 1, out)?;
        adaptive(map, (m, fm), (b, fb), tol, depth + 1, out)?;
    } else {
        if out.len() >= MAX_OUTLINE_VERTICES {
            return Err(over_budget());
        }
        out.push(fb);
    }
    Ok(())
}

/// The polyline `pts` with the vertices dropped that lie within `tol` of the simplified line
/// (Douglas-Peucker; a closed outline is split at its start and the vertex farthest from it),
/// repeated vertices included.
pub fn simplify(pts: &[Point], closed: bool, tol: f64) -> Vec<Point> {
    let n = pts.len();
    if n < 3 {
        return pts.to_vec();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    let mut stack = Vec::new();
    if closed {
        let far = (1..n)
            .max_by(|&i, &j| pts[i].distance(pts[0]).total_cmp(&pts[j].distance(pts[0])))
            .unwrap_or(1);
        keep[far] = true;
        stack.push((0, far));
        stack.push((far, n));
    } else {
        keep[n - 1] = true;
        stack.push((0, n - 1));
    }
    while let Some((i, j)) = stack.pop() {
        let (a, b) = (pts[i], pts[j % n]);
        let worst = (i + 1..j)
            .map(|k| (k, pts[k].distance_to_segment(a, b)))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((k, d)) = worst {
            if d > tol {
                keep[k] = true;
                stack.push((i, k));
                stack.push((k, j));
            }
        }
    }
    pts.iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect()
}

/// `d` deformed by `map`. An identity map returns the drawing unchanged (curves stay curves);
/// otherwise outlines come back as polylines within `tol` of the deformed outline.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// use warpmorph_core::{Point, Pull, Vec2};
/// let d = warpmorph_vector::parse_svg(svg, "r.svg", 1 << 20).unwrap();
/// // Pull the rectangle's corner at (15, 15) 5 units right.
/// let pull = Pull::new(Point::new(15.0, 15.0), Vec2::new(5.0, 0.0), 6.0, 1.0, true).unwrap();
/// let moved = warpmorph_vector::deform_drawing(&d, &pull, 0.25).unwrap();
/// let xs: Vec<f64> = moved.shapes[0].subpaths[0].flatten(0.1).iter().map(|p| p.x).collect();
/// assert!(xs.iter().cloned().fold(0.0, f64::max) > 19.0);
/// ```
pub fn deform_drawing(
    d: &Drawing,
    map: &(impl Map + ?Sized),
    tol: f64,
) -> Result<Drawing, MapError> {
    if map.is_identity() {
        return Ok(d.clone());
    }
    let mut out = deform_outlines(d, map, tol)?;
    resample_images(d, &mut out, map)?;
    Ok(out)
}

/// A map in SVG user units seen in pixel-centre coordinates (pixel (0, 0) covers [0, 1]² in
/// user units, and is centred at (0, 0) in an image).
struct PixelCentres<'a, M: ?Sized>(&'a M);

impl<M: Map + ?Sized> Map for PixelCentres<'_, M> {
    fn apply(&self, p: Point) -> Option<Point> {
        let q = self.0.apply(Point::new(p.x + 0.5, p.y + 0.5))?;
        Some(Point::new(q.x - 0.5, q.y - 0.5))
    }
    fn kind(&self) -> &'static str {
        self.0.kind()
    }
    fn domain(&self) -> &'static str {
        self.0.domain()
    }
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        for p in pts.iter_mut() {
            *p = Point::new(p.x + 0.5, p.y + 0.5);
        }
        self.0.apply_vertices(pts, neighbours)?;
        for p in pts.iter_mut() {
            *p = Point::new(p.x - 0.5, p.y - 0.5);
        }
        Ok(())
    }
    fn follows_graph(&self) -> bool {
        self.0.follows_graph()
    }
    fn is_identity(&self) -> bool {
        self.0.is_identity()
    }
}

/// Raster images resampled through the map: each image of `rest` is drawn alone on the canvas
/// and that layer warped by the map (the raster engine, bilinear), becoming a canvas-sized
/// image of `out` (its outline the canvas).
fn resample_images(
    rest: &Drawing,
    out: &mut Drawing,
    map: &(impl Map + ?Sized),
) -> Result<(), MapError> {
    use super::paint::{ImagePaint, ImageQuality, Paint};
    for (shape, moved) in rest.shapes.iter().zip(out.shapes.iter_mut()) {
        if !matches!(shape.style.fill, Some(Paint::Image(_))) {
            continue;
        }
        let alone = Drawing::new(
            rest.width,
            rest.height,
            vec![super::Shape {
                layer: None,
                ..shape.clone()
            }],
        );
        let layer = super::render::render(&alone, None);
        let settings = warpmorph_core::raster::WarpSettings {
            sampling: warpmorph_core::raster::Sampling {
                edge: warpmorph_core::raster::EdgeMode::Transparent,
                ..warpmorph_core::raster::Sampling::default()
            },
            ..warpmorph_core::raster::WarpSettings::default()
        };
        let warped = warpmorph_core::raster::warp_image(&layer, &PixelCentres(map), &settings)?;
        let (w, h) = (warped.width() as f64, warped.height() as f64);
        moved.subpaths = vec![Subpath::polyline(
            &[
                Point::new(0.0, 0.0),
                Point::new(w, 0.0),
                Point::new(w, h),
                Point::new(0.0, h),
            ],
            true,
        )];
        moved.style.fill = Some(Paint::Image(ImagePaint {
            pixels: std::sync::Arc::new(warped),
            to_canvas: warpmorph_core::geom::Affine::IDENTITY,
            quality: ImageQuality::Nearest,
            opacity: 1.0,
        }));
    }
    Ok(())
}

/// `d`'s outlines deformed by `map` (see [`deform_drawing`]).
fn deform_outlines(d: &Drawing, map: &(impl Map + ?Sized), tol: f64) -> Result<Drawing, MapError> {
    let tol = tol.max(1e-3);
    let mut out = d.clone();
    let mut outlines = out.outlines_mut();
    if !map.follows_graph() {
        let mut total = 0usize;
        for subs in outlines.iter_mut() {
            for sp in subs.iter_mut() {
                let rest = polyline(sp, tol / 4.0);
                let mut pts = Vec::with_capacity(rest.len());
                pts.push(moved(map, rest[0])?);
                let n = rest.len();
                let edges = if sp.closed { n } else { n - 1 };
                for k in 0..edges {
                    let (a, b) = (rest[k], rest[(k + 1) % n]);
                    let (fa, fb) = (*pts.last().expect("started"), moved(map, b)?);
                    adaptive(map, (a, fa), (b, fb), tol, 0, &mut pts)?;
                }
                if sp.closed {
                    pts.pop();
                }
                let pts = simplify(&pts, sp.closed, tol / 4.0);
                total += pts.len();
                if total > MAX_OUTLINE_VERTICES {
                    return Err(over_budget());
                }
                *sp = Subpath::polyline(&pts, sp.closed);
            }
        }
        drop(outlines);
        return Ok(out);
    }
    // Uniform subdivision, one vertex graph for the whole drawing (pull rings follow outlines),
    // counted before anything is allocated.
    let rests: Vec<Vec<Point>> = outlines
        .iter()
        .flat_map(|subs| subs.iter().map(|sp| polyline(sp, tol / 4.0)))
        .collect();
    let mut count = 0f64;
    for rest in &rests {
        for w in rest.windows(2) {
            count += (w[0].distance(w[1]) / PULL_EDGE).ceil().max(1.0);
        }
        count += 1.0
            + rest
                .first()
                .zip(rest.last())
                .map_or(0.0, |(a, b)| (a.distance(*b) / PULL_EDGE).ceil());
    }
    if count.is_nan() || count > MAX_OUTLINE_VERTICES as f64 {
        return Err(over_budget());
    }
    let mut rests = rests.into_iter();
    let mut verts: Vec<Point> = Vec::new();
    let mut neighbours: Vec<Vec<u32>> = Vec::new();
    let mut ranges = Vec::new();
    for subs in outlines.iter() {
        for sp in subs.iter() {
            let rest = rests.next().expect("one per subpath");
            let first = verts.len();
            let n = rest.len();
            let edges = if sp.closed { n } else { n - 1 };
            verts.push(rest[0]);
            for k in 0..edges {
                let (a, b) = (rest[k], rest[(k + 1) % n]);
                let pieces = ((a.distance(b) / PULL_EDGE).ceil() as usize).max(1);
                for i in 1..=pieces {
                    verts.push(a.lerp(b, i as f64 / pieces as f64));
                }
            }
            if sp.closed {
                verts.pop();
            }
            let count = verts.len() - first;
            for i in 0..count {
                let mut nb = Vec::new();
                if i > 0 || sp.closed {
                    nb.push((first + (i + count - 1) % count) as u32);
                }
                if i + 1 < count || sp.closed {
                    nb.push((first + (i + 1) % count) as u32);
                }
                nb.dedup();
                neighbours.push(nb);
            }
            ranges.push((first, count));
        }
    }
    map.apply_vertices(&mut verts, &neighbours)?;
    let mut r = ranges.into_iter();
    for subs in outlines.iter_mut() {
        for sp in subs.iter_mut() {
            let (first, count) = r.next().expect("one range per subpath");
            *sp = Subpath::polyline(&verts[first..first + count], sp.closed);
        }
    }
    drop(outlines);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Seg, Shape, Style};
    use warpmorph_core::deform::{Chain, PolylineDeform, Pull};
    use warpmorph_core::geom::Vec2;

    fn square() -> Drawing {
        let sp = Subpath {
            start: Point::new(10.0, 10.0),
            segs: vec![
                Seg::Line(Point::new(90.0, 10.0)),
                Seg::Line(Point::new(90.0, 30.0)),
                Seg::Line(Point::new(10.0, 30.0)),
            ],
            closed: true,
        };
        Drawing::new(
            100.0,
            40.0,
            vec![Shape {
                subpaths: vec![sp],
                style: Style::filled([0.0, 0.0, 0.0, 1.0]),
                ..Shape::default()
            }],
        )
    }

    #[test]
    fn identity_maps_leave_shapes_exactly_as_they_were() {
        let d = square();
        let line = vec![Point::new(0.0, 20.0), Point::new(100.0, 20.0)];
        let chain = Chain::new().with(PolylineDeform::new(line.clone(), line).unwrap());
        assert_eq!(deform_drawing(&d, &chain, 0.25).unwrap(), d);
    }

    #[test]
    fn bending_splits_straight_edges_until_they_follow_the_map() {
        let d = square();
        let rest = vec![
            Point::new(0.0, 20.0),
            Point::new(50.0, 20.0),
            Point::new(100.0, 20.0),
        ];
        let moved = vec![
            Point::new(0.0, 20.0),
            Point::new(50.0, 0.0),
            Point::new(100.0, 20.0),
        ];
        let bend = PolylineDeform::new(rest, moved).unwrap();
        let out = deform_drawing(&d, &bend, 0.25).unwrap();
        let sp = &out.shapes[0].subpaths[0];
        assert!(sp.segs.len() > 4, "{} segments", sp.segs.len());
        // The top edge (10 above the polyline) follows the bend up to about y = -10.
        let top = sp
            .segs
            .iter()
            .map(|s| s.end().y)
            .fold(f64::INFINITY, f64::min);
        assert!((-11.0..-9.0).contains(&top), "{top}");
    }

    #[test]
    fn a_pull_moves_the_nearest_outline_vertex_by_d() {
        let d = square();
        let pull = Pull::new(
            Point::new(50.0, 10.0),
            Vec2::new(0.0, -8.0),
            3.0,
            1.0,
            false,
        )
        .unwrap();
        let out = deform_drawing(&d, &pull, 0.25).unwrap();
        let pts: Vec<Point> = std::iter::once(out.shapes[0].subpaths[0].start)
            .chain(out.shapes[0].subpaths[0].segs.iter().map(|s| s.end()))
            .collect();
        assert!(pts.contains(&Point::new(50.0, 2.0)), "{pts:?}");
    }
}
