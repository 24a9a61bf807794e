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
    /// Path or point data that does not parse.
    #[error(
        "{file}:{line}:{column}: the {attribute} data of <{element}{id}> is not valid: {reason}"
    )]
    Data {
        /// The file.
        file: String,
        /// 1-based line of the error.
        line: u32,
        /// 1-based column of the error.
        column: u32,
        /// The element's name.
        element: String,
        /// ` id="…"` when it has one.
        id: String,
        /// The attribute (`d`, `points`).
        attribute: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A canvas larger than the pixel limit, or of no size.
    #[error("{file}: the SVG canvas is {} x {} user units ({} pixels), over the limit of {limit} pixels (raise it with --max-pixels)", crate::fmt::Num(*width), crate::fmt::Num(*height), crate::fmt::Num(*width * *height))]
    Canvas {
        /// The file.
        file: String,
        /// Canvas width.
        width: f64,
        /// Canvas height.
        height: f64,
        /// The limit in pixels.
        limit: u64,
    },
}

/// The first error in the path data (`d`) or point lists (`points`) of `text`'s elements, which
/// usvg would silently cut short at the error (as browsers do): `(byte offset in text, element,
/// id, attribute, reason)`.
fn first_data_error(text: &str) -> Option<(usize, String, String, &'static str, String)> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).ok()?;
    for node in doc.descendants().filter(|n| n.is_element()) {
        let name = node.tag_name().name();
        let id = node
            .attribute("id")
            .map(|i| format!(" id=\"{}\"", crate::io::points::shorten(i)))
            .unwrap_or_default();
        for attr in node.attributes() {
            let (value, start) = (attr.value(), attr.range_value().start);
            let problem = match (name, attr.name()) {
                ("path", "d") => path_data_error(value),
                ("polygon" | "polyline", "points") => points_error(value),
                _ => None,
            };
            if let Some((offset, reason)) = problem {
                let attribute = if attr.name() == "d" { "path" } else { "point" };
                return Some((start + offset, name.to_string(), id, attribute, reason));
            }
        }
    }
    None
}

/// Where (byte offset) and why SVG path data does not parse, or holds a number that is not
/// finite.
/// Largest arc radius taken in path data.
const MAX_ARC_RADIUS: f64 = 1e15;

fn path_data_error(d: &str) -> Option<(usize, String)> {
    use svgtypes::PathSegment as P;
    for seg in svgtypes::PathParser::from(d) {
        match seg {
            Err(e) => return Some((error_offset(&e, d), strip_position(&e.to_string()))),
            Ok(seg) => {
                let nums: Vec<f64> = match seg {
                    P::MoveTo { x, y, .. } | P::LineTo { x, y, .. } => vec![x, y],
                    P::HorizontalLineTo { x, .. } => vec![x],
                    P::VerticalLineTo { y, .. } => vec![y],
                    P::CurveTo {
                        x1,
                        y1,
                        x2,
                        y2,
                        x,
                        y,
                        ..
                    } => vec![x1, y1, x2, y2, x, y],
                    P::SmoothCurveTo { x2, y2, x, y, .. } => vec![x2, y2, x, y],
                    P::Quadratic { x1, y1, x, y, .. } => vec![x1, y1, x, y],
                    P::SmoothQuadratic { x, y, .. } => vec![x, y],
                    P::EllipticalArc {
                        rx,
                        ry,
                        x_axis_rotation,
                        x,
                        y,
                        ..
                    } => {
                        // An arc is drawn as cubic pieces whose count grows with its radius:
                        // at 1e29 one arc takes seconds.
                        if let Some(r) = [rx, ry].into_iter().find(|r| r.abs() > MAX_ARC_RADIUS) {
                            return Some((
                                find_number(d, |v| v == r).map_or(0, |(at, _)| at),
                                format!(
                                    "an arc radius of {} is too large (at most 1e15)",
                                    crate::fmt::Num(r)
                                ),
                            ));
                        }
                        vec![rx, ry, x_axis_rotation, x, y]
                    }
                    P::ClosePath { .. } => vec![],
                };
                if nums.iter().any(|v| !v.is_finite()) {
                    let at = find_number(d, |v| !v.is_finite()).map_or(0, |(at, _)| at);
                    return Some((at, "a number is not finite".into()));
                }
            }
        }
    }
    None
}

/// The first number in `d` (byte offset and text) whose value satisfies `pred`.
fn find_number(d: &str, pred: impl Fn(f64) -> bool) -> Option<(usize, &str)> {
    let b = d.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let start = i;
        // A number: sign, digits and point, then an exponent with its own sign.
        let mut j = i;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let mantissa = j;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        if j == mantissa {
            i += 1;
            continue;
        }
        if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let mut k = j + 1;
            if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
                k += 1;
            }
            let digits = k;
            while k < b.len() && b[k].is_ascii_digit() {
                k += 1;
            }
            if k > digits {
                j = k;
            }
        }
        let text = &d[start..j];
        if text.parse::<f64>().is_ok_and(&pred) {
            return Some((start, text));
        }
        i = j.max(i + 1);
    }
    None
}

/// Where and why a point list does not parse: an odd count of numbers or a stray character.
fn points_error(text: &str) -> Option<(usize, String)> {
    let mut count = 0usize;
    let mut s = svgtypes::NumberListParser::from(text);
    for n in &mut s {
        match n {
            Ok(v) if v.is_finite() => count += 1,
            Ok(_) => return Some((0, "a number is not finite".into())),
            Err(e) => return Some((error_offset(&e, text), strip_position(&e.to_string()))),
        }
    }
    (count % 2 == 1).then(|| {
        (
            text.len(),
            "an odd count of numbers (points are pairs)".into(),
        )
    })
}

/// The byte offset an svgtypes error names (its position is a character position, 1-based in
/// some variants), or the end of the text.
fn error_offset(e: &svgtypes::Error, text: &str) -> usize {
    use svgtypes::Error as E;
    let pos = match e {
        E::UnexpectedData(p)
        | E::InvalidChar(_, p)
        | E::InvalidNumber(p)
        | E::InvalidString(_, p) => *p,
        _ => return text.len(),
    };
    text.char_indices()
        .nth(pos.saturating_sub(1))
        .map_or(text.len(), |(i, _)| i)
}

/// svgtypes' message without its own "at position N" (the line and column say where).
fn strip_position(msg: &str) -> String {
    match msg.find(" at position") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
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

/// usvg's options here: `<image>` references are not resolved (images are not drawn, and a
/// reference to a local file such as /dev/zero must not be read).
fn usvg_options() -> usvg::Options<'static> {
    usvg::Options {
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(|_, _, _| None),
            resolve_string: Box::new(|_, _| None),
        },
        ..usvg::Options::default()
    }
}

/// usvg's tree of `data`, a panic inside usvg or tiny-skia included as an error.
fn parse_tree(data: &[u8]) -> Result<usvg::Tree, String> {
    match crate::guard::quietly(|| usvg::Tree::from_data(data, &usvg_options())) {
        Ok(Ok(tree)) => Ok(tree),
        Ok(Err(e)) => Err(e.to_string()),
        Err(panic) => Err(format!("the SVG library failed on it ({panic})")),
    }
}

/// The outlines of SVG path data (`d` attribute syntax) of a motion path, parsed by usvg; an
/// error says where the data stops being valid (character position, 1-based). Numbers beyond
/// ±1e9 are refused: no frame reaches that far.
pub fn parse_path_data(d: &str) -> Result<Vec<Subpath>, String> {
    let huge = find_number(d, |v| v.is_nan() || v.abs() > 1e9).map(|(at, text)| {
        (
            at,
            format!(
                "the number {} is too large (a motion path stays within ±1e9)",
                crate::io::points::shorten(text)
            ),
        )
    });
    if let Some((offset, reason)) = path_data_error(d).or(huge) {
        let column = d[..offset].chars().count() + 1;
        return Err(format!("{reason} at character {column}"));
    }
    let doc = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1\" height=\"1\"><path d=\"{}\" fill=\"none\" stroke=\"black\"/></svg>",
        d.replace(['"', '<', '&'], "")
    );
    let tree = parse_tree(doc.as_bytes())?;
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

/// Reads an SVG file into a drawing (paths, basic shapes, transforms, fill, stroke, opacity),
/// refusing a canvas of more than [`crate::io::image::DEFAULT_MAX_PIXELS`] pixels.
pub fn read_svg(path: &Path) -> Result<Drawing, SvgError> {
    read_svg_limited(path, crate::io::image::DEFAULT_MAX_PIXELS)
}

/// [`read_svg`] with a canvas limit of `max_pixels` (width x height in user units, one pixel
/// each when rendered): checked before anything is drawn or allocated.
pub fn read_svg_limited(path: &Path, max_pixels: u64) -> Result<Drawing, SvgError> {
    let file = crate::io::display_name(path);
    let data = crate::io::read_bytes(path).map_err(|e| SvgError::Read {
        file: file.clone(),
        reason: crate::io::io_reason(&e),
    })?;
    parse_svg(&data, &file, max_pixels)
}

/// Parses the bytes of an SVG file (`file` names it in messages), with a canvas limit of
/// `max_pixels`.
pub fn parse_svg(data: &[u8], file: &str, max_pixels: u64) -> Result<Drawing, SvgError> {
    let file = file.to_string();
    if let Ok(text) = std::str::from_utf8(data) {
        if let Some((offset, element, id, attribute, reason)) = first_data_error(text) {
            let before = &text[..offset];
            let line = before.matches('\n').count() as u32 + 1;
            let column = before.rsplit('\n').next().unwrap_or("").chars().count() as u32 + 1;
            return Err(SvgError::Data {
                file,
                line,
                column,
                element,
                id,
                attribute,
                reason,
            });
        }
    }
    let tree = parse_tree(data).map_err(|reason| SvgError::Read {
        file: file.clone(),
        reason,
    })?;
    let (width, height) = (tree.size().width() as f64, tree.size().height() as f64);
    let too_big = !(width.is_finite() && height.is_finite())
        || width.ceil() * height.ceil() > max_pixels as f64;
    if too_big {
        return Err(SvgError::Canvas {
            file,
            width,
            height,
            limit: max_pixels,
        });
    }
    // A frame is drawn in a premultiplied pixmap and copied out as RGBA: 8 bytes a pixel.
    let need = (width.ceil().max(1.0) * height.ceil().max(1.0) * 8.0) as u64;
    if !crate::io::can_allocate(need) {
        return Err(SvgError::Read {
            file,
            reason: format!(
                "drawing its {} x {} canvas needs {} of memory, which cannot be had",
                crate::fmt::Num(width),
                crate::fmt::Num(height),
                crate::io::gigabytes(need)
            ),
        });
    }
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
