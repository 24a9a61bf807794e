//! SVG in (usvg) and out.

use super::{Drawing, Seg, Subpath};
use std::path::Path;
use std::sync::{Arc, OnceLock};
use warpmorph_core::geom::{Affine, Point};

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
    #[error("{file}: the SVG canvas is {} x {} user units ({} pixels), over the limit of {limit} pixels (raise it with --max-pixels)", warpmorph_core::fmt::Num(*width), warpmorph_core::fmt::Num(*height), warpmorph_core::fmt::Num(*width * *height))]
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
            .map(|i| format!(" id=\"{}\"", warpmorph_core::fmt::shorten(i)))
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
                                    warpmorph_core::fmt::Num(r)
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

/// The font text is drawn with when a file names none that is bundled: DejaVu Sans (its
/// licence is in src/shape/fonts/DejaVuSans.LICENSE). Only this font is used, so text draws the
/// same on every machine.
pub const FONT_FAMILY: &str = "DejaVu Sans";

static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_serif_family(FONT_FAMILY);
        db.set_sans_serif_family(FONT_FAMILY);
        db.set_monospace_family(FONT_FAMILY);
        db.set_cursive_family(FONT_FAMILY);
        db.set_fantasy_family(FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// Largest file an `<image>` reference may name (bytes).
const MAX_IMAGE_FILE: u64 = 1 << 28;

/// usvg's options here: the bundled font; `<image>` data URLs, and references to regular files
/// (relative to `dir`) of at most [`MAX_IMAGE_FILE`] bytes, so that a reference to a device
/// such as /dev/zero is never read.
fn usvg_options(dir: Option<&Path>) -> usvg::Options<'static> {
    let default_string = usvg::ImageHrefResolver::default_string_resolver();
    usvg::Options {
        resources_dir: dir.map(Path::to_path_buf),
        font_family: FONT_FAMILY.into(),
        fontdb: fonts(),
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: usvg::ImageHrefResolver::default_data_resolver(),
            resolve_string: Box::new(move |href, opts| {
                let path = opts.get_abs_path(Path::new(href));
                let meta = std::fs::metadata(&path).ok()?;
                (meta.is_file() && meta.len() <= MAX_IMAGE_FILE)
                    .then(|| default_string(href, opts))
                    .flatten()
            }),
        },
        ..usvg::Options::default()
    }
}

/// usvg's tree of `data`, a panic inside usvg or tiny-skia included as an error.
fn parse_tree(data: &[u8], dir: Option<&Path>) -> Result<usvg::Tree, String> {
    match crate::guard::quietly(|| usvg::Tree::from_data(data, &usvg_options(dir))) {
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
                warpmorph_core::fmt::shorten(text)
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
    let tree = parse_tree(doc.as_bytes(), None)?;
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

/// Reads an SVG file into a drawing (paths, basic shapes, transforms, fill, stroke, opacity),
/// refusing a canvas of more than [`warpmorph_core::limits::DEFAULT_MAX_PIXELS`] pixels.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("dot.svg");
/// std::fs::write(&path, r#"<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"><circle cx="4" cy="4" r="2"/></svg>"#).unwrap();
/// let d = warpmorph_vector::read_svg(&path).unwrap();
/// assert_eq!((d.width, d.height), (8.0, 8.0));
/// let e = warpmorph_vector::read_svg(&dir.path().join("none.svg")).unwrap_err();
/// assert!(e.to_string().contains("none.svg"));
/// ```
pub fn read_svg(path: &Path) -> Result<Drawing, SvgError> {
    read_svg_limited(path, warpmorph_core::limits::DEFAULT_MAX_PIXELS)
}

/// [`read_svg`] with a canvas limit of `max_pixels` (width x height in user units, one pixel
/// each when rendered): checked before anything is drawn or allocated.
pub fn read_svg_limited(path: &Path, max_pixels: u64) -> Result<Drawing, SvgError> {
    let file = warpmorph_core::fmt::display_name(path);
    let data = warpmorph_io::read_bytes(path).map_err(|e| SvgError::Read {
        file: file.clone(),
        reason: warpmorph_core::fmt::io_reason(&e),
    })?;
    parse_svg_in(&data, &file, max_pixels, path.parent())
}

/// Parses the bytes of an SVG file (`file` names it in messages), with a canvas limit of
/// `max_pixels`.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "r.svg", 1 << 20).unwrap();
/// assert_eq!(d.shapes.len(), 1);
/// assert!(warpmorph_vector::parse_svg(b"<svg", "bad.svg", 1 << 20).is_err());
/// ```
pub fn parse_svg(data: &[u8], file: &str, max_pixels: u64) -> Result<Drawing, SvgError> {
    parse_svg_in(data, file, max_pixels, None)
}

/// [`parse_svg`], `<image>` references resolved relative to `dir`.
fn parse_svg_in(
    data: &[u8],
    file: &str,
    max_pixels: u64,
    dir: Option<&Path>,
) -> Result<Drawing, SvgError> {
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
    let tree = parse_tree(data, dir).map_err(|reason| SvgError::Read {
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
    if !warpmorph_core::limits::can_allocate(need) {
        return Err(SvgError::Read {
            file,
            reason: format!(
                "drawing its {} x {} canvas needs {} of memory, which cannot be had",
                warpmorph_core::fmt::Num(width),
                warpmorph_core::fmt::Num(height),
                warpmorph_core::fmt::gigabytes(need)
            ),
        });
    }
    let mut reader =
        super::svg_tree::Reader::new(tree.size().width(), tree.size().height(), max_pixels);
    reader.children(tree.root(), &Affine::IDENTITY, None);
    if reader.drawing.shapes.is_empty() {
        return Err(SvgError::Empty { file });
    }
    Ok(reader.drawing)
}

pub use super::svg_write::{write_svg, write_svg_on};
