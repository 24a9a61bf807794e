//! SVG in (usvg) and out.

use super::{Drawing, Rgba, Seg, Shape, Style, Subpath};
use crate::geom::Point;
use std::fmt::Write;
use std::path::Path;

/// An SVG that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SvgError {
    /// Unreadable or unparsable.
    #[error("{file}: cannot read SVG: {reason}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
    /// Nothing to draw.
    #[error("{file}: the SVG has no drawable path (paths, polygons, rects, circles...)")]
    Empty {
        /// The file.
        file: String,
    },
}

fn colour(paint: &usvg::Paint, opacity: f32) -> Rgba {
    let c = match paint {
        usvg::Paint::Color(c) => *c,
        // Gradients and patterns: their first stop stands in (shapes are flat-coloured here).
        usvg::Paint::LinearGradient(g) => g
            .stops()
            .first()
            .map(|s| s.color())
            .unwrap_or(usvg::Color::black()),
        usvg::Paint::RadialGradient(g) => g
            .stops()
            .first()
            .map(|s| s.color())
            .unwrap_or(usvg::Color::black()),
        usvg::Paint::Pattern(_) => usvg::Color::black(),
    };
    [
        c.red as f32 / 255.0,
        c.green as f32 / 255.0,
        c.blue as f32 / 255.0,
        opacity,
    ]
}

/// The outlines of tiny-skia path data: quadratics raised to cubics, empty subpaths dropped.
pub fn subpaths_of(data: &tiny_skia::Path) -> Vec<Subpath> {
    let mut subpaths: Vec<Subpath> = Vec::new();
    let pt = |q: tiny_skia::Point| Point::new(q.x as f64, q.y as f64);
    let mut last = Point::new(0.0, 0.0);
    for seg in data.segments() {
        use tiny_skia::PathSegment as S;
        let end = match seg {
            S::MoveTo(q) => {
                last = pt(q);
                subpaths.push(Subpath {
                    start: last,
                    segs: Vec::new(),
                    closed: false,
                });
                continue;
            }
            S::LineTo(q) => Seg::Line(pt(q)),
            S::QuadTo(c, q) => {
                // Degree elevation: the same curve as a cubic.
                let (c, e) = (pt(c), pt(q));
                Seg::Cubic(
                    last + (c - last) * (2.0 / 3.0),
                    e + (c - e) * (2.0 / 3.0),
                    e,
                )
            }
            S::CubicTo(c1, c2, q) => Seg::Cubic(pt(c1), pt(c2), pt(q)),
            S::Close => {
                if let Some(s) = subpaths.last_mut() {
                    s.closed = true;
                    last = s.start;
                }
                continue;
            }
        };
        last = end.end();
        if let Some(s) = subpaths.last_mut() {
            s.segs.push(end);
        }
    }
    subpaths.retain(|s| !s.segs.is_empty());
    subpaths
}

/// The outlines of SVG path data (`d` attribute syntax), parsed by usvg.
pub fn parse_path_data(d: &str) -> Result<Vec<Subpath>, String> {
    let doc = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1\" height=\"1\"><path d=\"{}\" fill=\"none\" stroke=\"black\"/></svg>",
        d.replace(['"', '<', '&'], "")
    );
    let tree = usvg::Tree::from_str(&doc, &usvg::Options::default()).map_err(|e| e.to_string())?;
    Ok(tree
        .root()
        .children()
        .iter()
        .filter_map(|n| match n {
            usvg::Node::Path(p) => Some(subpaths_of(p.data())),
            _ => None,
        })
        .flatten()
        .collect())
}

fn collect(group: &usvg::Group, opacity: f32, out: &mut Vec<Shape>) {
    let opacity = opacity * group.opacity().get();
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => collect(g, opacity, out),
            usvg::Node::Path(p) if p.is_visible() => {
                let Some(data) = p.data().clone().transform(p.abs_transform()) else {
                    continue;
                };
                let subpaths = subpaths_of(&data);
                if subpaths.is_empty() {
                    continue;
                }
                let style = Style {
                    fill: p
                        .fill()
                        .map(|f| colour(f.paint(), f.opacity().get() * opacity)),
                    even_odd: p
                        .fill()
                        .is_some_and(|f| f.rule() == usvg::FillRule::EvenOdd),
                    stroke: p.stroke().map(|s| {
                        (
                            colour(s.paint(), s.opacity().get() * opacity),
                            s.width().get(),
                        )
                    }),
                };
                out.push(Shape {
                    id: p.id().to_string(),
                    subpaths,
                    style,
                });
            }
            _ => {}
        }
    }
}

/// Reads an SVG file into a drawing (paths, basic shapes, transforms, fill, stroke, opacity).
pub fn read_svg(path: &Path) -> Result<Drawing, SvgError> {
    let file = crate::io::display_name(path);
    let data = crate::io::read_bytes(path).map_err(|e| SvgError::Read {
        file: file.clone(),
        reason: crate::io::io_reason(&e),
    })?;
    let tree =
        usvg::Tree::from_data(&data, &usvg::Options::default()).map_err(|e| SvgError::Read {
            file: file.clone(),
            reason: e.to_string(),
        })?;
    let mut shapes = Vec::new();
    collect(tree.root(), 1.0, &mut shapes);
    if shapes.is_empty() {
        return Err(SvgError::Empty { file });
    }
    Ok(Drawing {
        width: tree.size().width(),
        height: tree.size().height(),
        shapes,
    })
}

fn hex(c: Rgba) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

/// The drawing as SVG text.
pub fn write_svg(d: &Drawing) -> String {
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n",
        w = d.width,
        h = d.height
    );
    for shape in &d.shapes {
        let mut path = String::new();
        for sp in &shape.subpaths {
            let _ = write!(path, "M{} {}", sp.start.x, sp.start.y);
            for seg in &sp.segs {
                let _ = match seg {
                    Seg::Line(p) => write!(path, " L{} {}", p.x, p.y),
                    Seg::Cubic(a, b, p) => {
                        write!(path, " C{} {} {} {} {} {}", a.x, a.y, b.x, b.y, p.x, p.y)
                    }
                };
            }
            if sp.closed {
                path.push_str(" Z");
            }
            path.push(' ');
        }
        let st = &shape.style;
        let fill = st.fill.map_or("fill=\"none\"".to_string(), |c| {
            format!("fill=\"{}\" fill-opacity=\"{}\"", hex(c), c[3])
        });
        let rule = if st.even_odd {
            " fill-rule=\"evenodd\""
        } else {
            ""
        };
        let stroke = st.stroke.map_or(String::new(), |(c, w)| {
            format!(
                " stroke=\"{}\" stroke-opacity=\"{}\" stroke-width=\"{w}\"",
                hex(c),
                c[3]
            )
        });
        let id = if shape.id.is_empty() {
            String::new()
        } else {
            format!(" id=\"{}\"", shape.id)
        };
        let _ = writeln!(
            s,
            "  <path{id} d=\"{}\" {fill}{rule}{stroke}/>",
            path.trim_end()
        );
    }
    s.push_str("</svg>\n");
    s
}
