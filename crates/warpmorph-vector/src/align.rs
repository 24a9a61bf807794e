//! A picture of how two key drawings correspond: exactly the pairing a tween interpolates
//! ([`pair_shapes`]), drawn as both outlines, lines joining corresponding vertices, and a dot on
//! each outline's start.

use super::tween::{pair_shapes, MatchOptions};
use super::{Drawing, Rgba, Shape, Style, Subpath};
use warpmorph_core::geom::Point;

/// Two drawings as a tween pairs them, and a picture of the pairing.
#[derive(Clone, Debug, PartialEq)]
pub struct Aligned {
    /// The first drawing's shapes as interpolated (outlines rotated or resampled to their
    /// partners' start and vertex count), one per pair.
    pub a: Drawing,
    /// The second's, likewise.
    pub b: Drawing,
    /// Both outlines (A red, B blue), grey lines joining every few corresponding vertices, and
    /// a dot on each start vertex, on the first drawing's canvas.
    pub picture: Drawing,
}

const RED: Rgba = [0.85, 0.1, 0.1, 1.0];
const BLUE: Rgba = [0.1, 0.2, 0.9, 1.0];

fn line(c: Rgba, w: f32) -> Style {
    Style::stroked(c, w)
}

fn dot(p: Point, c: Rgba) -> Shape {
    let r = 4.0;
    let pts: Vec<Point> = (0..16)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / 16.0;
            Point::new(p.x + r * t.cos(), p.y + r * t.sin())
        })
        .collect();
    Shape {
        id: String::new(),
        subpaths: vec![Subpath::polyline(&pts, true)],
        style: Style::filled(c),
        layer: None,
    }
}

/// The pairing of `a` and `b` under `opts` (see the module documentation).
pub fn align(a: &Drawing, b: &Drawing, opts: MatchOptions) -> Aligned {
    let pairs = pair_shapes(a, b, opts);
    let canvas = |shapes| Drawing::new(a.width, a.height, shapes);
    let layers = super::tween::in_between_layers(a, b);
    let mut picture = Vec::new();
    let (mut sa, mut sb) = (Vec::new(), Vec::new());
    for p in &pairs {
        let (oa, ob): (Vec<Subpath>, Vec<Subpath>) =
            p.subs.iter().map(|s| (s.first(), s.second())).unzip();
        for (s, (oa, ob)) in p.subs.iter().zip(oa.iter().zip(&ob)) {
            picture.push(Shape {
                id: String::new(),
                subpaths: vec![oa.clone()],
                style: line(RED, 1.5),
                layer: None,
            });
            picture.push(Shape {
                id: String::new(),
                subpaths: vec![ob.clone()],
                style: line(BLUE, 1.5),
                layer: None,
            });
            let (va, vb, _) = s.vertices();
            let every = (va.len() / 24).max(1);
            let links: Vec<Subpath> = (0..va.len())
                .step_by(every)
                .map(|i| Subpath::polyline(&[va[i], vb[i]], false))
                .collect();
            picture.push(Shape {
                id: String::new(),
                subpaths: links,
                style: line([0.3, 0.3, 0.3, 0.8], 0.75),
                layer: None,
            });
            picture.push(dot(va[0], RED));
            picture.push(dot(vb[0], BLUE));
        }
        sa.push(Shape {
            id: p.id.clone(),
            subpaths: oa,
            style: p.a.clone(),
            layer: p.layer,
        });
        sb.push(Shape {
            id: p.id.clone(),
            subpaths: ob,
            style: p.b.clone(),
            layer: p.layer,
        });
    }
    Aligned {
        a: Drawing {
            layers: layers.clone(),
            ..canvas(sa)
        },
        b: Drawing {
            layers,
            ..Drawing::new(b.width, b.height, sb)
        },
        picture: canvas(picture),
    }
}
