//! A drawing written as SVG: paths in canvas coordinates, gradients, strokes (in their
//! element's coordinates when those differ from the canvas), layers as groups with opacity,
//! clip paths and masks, raster images embedded as PNG data.

use super::paint::{Gradient, ImagePaint, ImageQuality, LineCap, LineJoin, Spread};
use super::{Clip, Drawing, Mask, Paint, Rgba, Seg, Shape, Subpath};
use std::fmt::Write;
use warpmorph_core::geom::Affine;

/// The drawing as SVG text.
///
/// ```
/// let svg = br##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="5" y="5" width="10" height="10" fill="#ff0000"/></svg>"##;
/// let d = warpmorph_vector::parse_svg(svg, "r.svg", 1 << 20).unwrap();
/// let text = warpmorph_vector::write_svg(&d);
/// let back = warpmorph_vector::parse_svg(text.as_bytes(), "back.svg", 1 << 20).unwrap();
/// assert_eq!(back.shapes.len(), 1);
/// ```
pub fn write_svg(d: &Drawing) -> String {
    write_svg_on(d, None)
}

/// The drawing as SVG text, over a canvas-filling rectangle of `background` when given.
pub fn write_svg_on(d: &Drawing, background: Option<Rgba>) -> String {
    let mut w = Writer::default();
    let body = w.drawing(d, "  ");
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n",
        w = d.width,
        h = d.height
    );
    if !w.defs.is_empty() {
        s.push_str("  <defs>\n");
        s.push_str(&w.defs);
        s.push_str("  </defs>\n");
    }
    if let Some(c) = background {
        let opacity = if c[3] < 1.0 {
            format!(" fill-opacity=\"{}\"", c[3])
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "  <rect width=\"{}\" height=\"{}\" fill=\"{}\"{opacity}/>",
            d.width,
            d.height,
            hex(c)
        );
    }
    s.push_str(&body);
    s.push_str("</svg>\n");
    s
}

#[derive(Default)]
struct Writer {
    defs: String,
    next: usize,
}

fn hex(c: Rgba) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

fn matrix(t: &Affine) -> String {
    let [a, c, e, b, d, f] = t.m;
    format!("matrix({a} {b} {c} {d} {e} {f})")
}

/// A coordinate written to 1/1000 unit (shortest form that rounds back to it).
struct C(f64);

impl std::fmt::Display for C {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = (self.0 * 1e3).round() / 1e3;
        if r.is_finite() && r.abs() < 1e15 {
            // -0 prints as 0.
            write!(f, "{}", r + 0.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

fn path_data(subpaths: &[Subpath]) -> String {
    let mut path = String::new();
    for sp in subpaths {
        let _ = write!(path, "M{} {}", C(sp.start.x), C(sp.start.y));
        let mut last = sp.start;
        for seg in &sp.segs {
            let quad = match *seg {
                Seg::Cubic(a, b, p) => super::render::elevated_quad(last, a, b, p),
                Seg::Line(_) => None,
            };
            last = seg.end();
            if let Some(q) = quad {
                // Written as the quadratic it is (font outlines), which renders as it did.
                let p = seg.end();
                let _ = write!(path, " Q{} {} {} {}", C(q.x), C(q.y), C(p.x), C(p.y));
                continue;
            }
            let _ = match seg {
                Seg::Line(p) => write!(path, " L{} {}", C(p.x), C(p.y)),
                Seg::Cubic(a, b, p) => write!(
                    path,
                    " C{} {} {} {} {} {}",
                    C(a.x),
                    C(a.y),
                    C(b.x),
                    C(b.y),
                    C(p.x),
                    C(p.y)
                ),
            };
        }
        if sp.closed {
            path.push_str(" Z");
        }
        path.push(' ');
    }
    path.trim_end().to_string()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
}

impl Writer {
    fn id(&mut self, kind: &str) -> String {
        self.next += 1;
        format!("wm-{kind}{}", self.next)
    }

    /// The shapes of `d`, layers opened and closed around them, indented by `ind`.
    fn drawing(&mut self, d: &Drawing, ind: &str) -> String {
        let mut out = String::new();
        let mut open: Vec<usize> = Vec::new();
        for shape in &d.shapes {
            let want = d.layer_chain(shape.layer);
            let keep = open.iter().zip(&want).take_while(|(a, b)| a == b).count();
            while open.len() > keep {
                open.pop();
                let _ = writeln!(out, "{ind}{}</g>", "  ".repeat(open.len()));
            }
            for &l in &want[keep..] {
                let layer = &d.layers[l];
                let mut attrs = String::new();
                if !layer.id.is_empty() {
                    let _ = write!(attrs, " id=\"{}\"", escape(&layer.id));
                }
                if layer.opacity < 1.0 {
                    let _ = write!(attrs, " opacity=\"{}\"", layer.opacity);
                }
                if let Some(c) = &layer.clip {
                    let id = self.clip(c);
                    let _ = write!(attrs, " clip-path=\"url(#{id})\"");
                }
                if let Some(m) = &layer.mask {
                    let id = self.mask(m, d);
                    let _ = write!(attrs, " mask=\"url(#{id})\"");
                }
                let _ = writeln!(out, "{ind}{}<g{attrs}>", "  ".repeat(open.len()));
                open.push(l);
            }
            let pad = format!("{ind}{}", "  ".repeat(open.len()));
            self.shape(shape, &pad, &mut out);
        }
        while !open.is_empty() {
            open.pop();
            let _ = writeln!(out, "{ind}{}</g>", "  ".repeat(open.len()));
        }
        out
    }

    fn clip(&mut self, c: &Clip) -> String {
        let id = self.id("clip");
        let inner = c.clip.as_ref().map(|i| self.clip(i));
        let attr = inner.map_or(String::new(), |i| format!(" clip-path=\"url(#{i})\""));
        let mut s = format!("    <clipPath id=\"{id}\" clipPathUnits=\"userSpaceOnUse\"{attr}>\n");
        for shape in &c.shapes {
            let rule = if shape.even_odd {
                " clip-rule=\"evenodd\""
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "      <path d=\"{}\"{rule}/>",
                path_data(&shape.subpaths)
            );
        }
        s.push_str("    </clipPath>\n");
        self.defs.push_str(&s);
        id
    }

    fn mask(&mut self, m: &Mask, d: &Drawing) -> String {
        let id = self.id("mask");
        let inner = m.mask.as_ref().map(|i| self.mask(i, d));
        // The region as its bounding box (exact for the axis-aligned regions SVG makes).
        let pts: Vec<_> = m.region.iter().flat_map(|s| s.points()).collect();
        let (mut x0, mut y0, mut x1, mut y1) = (0.0f64, 0.0f64, d.width as f64, d.height as f64);
        if !pts.is_empty() {
            x0 = pts.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
            y0 = pts.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
            x1 = pts.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
            y1 = pts.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
        }
        let content = self.drawing(&m.content, "      ");
        let mut s = format!(
            "    <mask id=\"{id}\" maskUnits=\"userSpaceOnUse\" x=\"{x0}\" y=\"{y0}\" width=\"{}\" height=\"{}\"{}{}>\n",
            x1 - x0,
            y1 - y0,
            if m.luminance { "" } else { " mask-type=\"alpha\"" },
            inner.map_or(String::new(), |i| format!(" mask=\"url(#{i})\""))
        );
        s.push_str(&content);
        s.push_str("    </mask>\n");
        self.defs.push_str(&s);
        id
    }

    /// The attributes of a paint (`fill` or `stroke`), its gradient added to the defs;
    /// `to_space` takes canvas coordinates to the element's.
    fn paint(&mut self, what: &str, p: &Paint, to_space: &Affine) -> String {
        match p {
            Paint::Solid(c) => {
                let mut s = format!(" {what}=\"{}\"", hex(*c));
                if c[3] < 1.0 {
                    let _ = write!(s, " {what}-opacity=\"{}\"", c[3]);
                }
                s
            }
            Paint::Linear(g) | Paint::Radial(g) => {
                let id = self.gradient(g, matches!(p, Paint::Radial(_)), to_space);
                format!(" {what}=\"url(#{id})\"")
            }
            // Images are written as <image> elements; as a stroke they have no SVG form.
            Paint::Image(_) => format!(" {what}=\"none\""),
        }
    }

    fn gradient(&mut self, g: &Gradient, radial: bool, to_space: &Affine) -> String {
        let id = self.id("grad");
        let t = matrix(&g.transform.then(to_space));
        let spread = match g.spread {
            Spread::Pad => "",
            Spread::Reflect => " spreadMethod=\"reflect\"",
            Spread::Repeat => " spreadMethod=\"repeat\"",
        };
        let mut s = if radial {
            format!(
                "    <radialGradient id=\"{id}\" gradientUnits=\"userSpaceOnUse\" fx=\"{}\" fy=\"{}\" fr=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\" gradientTransform=\"{t}\"{spread}>\n",
                g.start.x, g.start.y, g.start_radius, g.end.x, g.end.y, g.radius
            )
        } else {
            format!(
                "    <linearGradient id=\"{id}\" gradientUnits=\"userSpaceOnUse\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" gradientTransform=\"{t}\"{spread}>\n",
                g.start.x, g.start.y, g.end.x, g.end.y
            )
        };
        for stop in &g.stops {
            let _ = writeln!(
                s,
                "      <stop offset=\"{}\" stop-color=\"{}\" stop-opacity=\"{}\"/>",
                stop.offset,
                hex(stop.colour),
                stop.colour[3]
            );
        }
        s.push_str(if radial {
            "    </radialGradient>\n"
        } else {
            "    </linearGradient>\n"
        });
        self.defs.push_str(&s);
        id
    }

    fn image(&mut self, shape: &Shape, i: &ImagePaint, pad: &str, out: &mut String) {
        let clip = self.id("clip");
        let _ = writeln!(
            self.defs,
            "    <clipPath id=\"{clip}\" clipPathUnits=\"userSpaceOnUse\"><path d=\"{}\"/></clipPath>",
            path_data(&shape.subpaths)
        );
        let mut png = Vec::new();
        let encoded = image::DynamicImage::ImageRgba8((*i.pixels).clone())
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png);
        if encoded.is_err() {
            return;
        }
        let rendering = match i.quality {
            ImageQuality::Nearest => " image-rendering=\"optimizeSpeed\"",
            ImageQuality::Bilinear => " image-rendering=\"smooth\"",
            ImageQuality::Bicubic => "",
        };
        let opacity = if i.opacity < 1.0 {
            format!(" opacity=\"{}\"", i.opacity)
        } else {
            String::new()
        };
        let id = if shape.id.is_empty() {
            String::new()
        } else {
            format!(" id=\"{}\"", escape(&shape.id))
        };
        let _ = writeln!(
            out,
            "{pad}<g clip-path=\"url(#{clip})\"><image{id} width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" transform=\"{}\"{rendering}{opacity} href=\"data:image/png;base64,{}\"/></g>",
            i.pixels.width(),
            i.pixels.height(),
            matrix(&i.to_canvas),
            base64(&png)
        );
    }

    fn shape(&mut self, shape: &Shape, pad: &str, out: &mut String) {
        let st = &shape.style;
        if let Some(Paint::Image(i)) = &st.fill {
            self.image(shape, i, pad, out);
            if st.stroke.is_none() {
                return;
            }
        }
        let id = if shape.id.is_empty() {
            String::new()
        } else {
            format!(" id=\"{}\"", escape(&shape.id))
        };
        // Strokes are written in their element's coordinates (so widths and dashes are the
        // element's), the path carried there and back by a transform.
        let space = st
            .stroke
            .as_ref()
            .map(|s| s.transform)
            .filter(|t| *t != Affine::IDENTITY)
            .and_then(|t| t.inverse().map(|back| (t, back)));
        let (d, to_space, attr) = match space {
            Some((t, back)) => {
                let mut subs = shape.subpaths.clone();
                for sp in &mut subs {
                    sp.transform(&back);
                }
                (
                    path_data(&subs),
                    back,
                    format!(" transform=\"{}\"", matrix(&t)),
                )
            }
            None => (path_data(&shape.subpaths), Affine::IDENTITY, String::new()),
        };
        let fill = match &st.fill {
            Some(Paint::Image(_)) | None => " fill=\"none\"".to_string(),
            Some(p) => self.paint("fill", p, &to_space),
        };
        let mut attrs = fill;
        if st.even_odd {
            attrs.push_str(" fill-rule=\"evenodd\"");
        }
        if let Some(s) = &st.stroke {
            attrs.push_str(&self.paint("stroke", &s.paint, &to_space));
            let _ = write!(attrs, " stroke-width=\"{}\"", s.width);
            match s.cap {
                LineCap::Butt => {}
                LineCap::Round => attrs.push_str(" stroke-linecap=\"round\""),
                LineCap::Square => attrs.push_str(" stroke-linecap=\"square\""),
            }
            match s.join {
                LineJoin::Miter => {}
                LineJoin::MiterClip => attrs.push_str(" stroke-linejoin=\"miter-clip\""),
                LineJoin::Round => attrs.push_str(" stroke-linejoin=\"round\""),
                LineJoin::Bevel => attrs.push_str(" stroke-linejoin=\"bevel\""),
            }
            if s.miter_limit != 4.0 {
                let _ = write!(attrs, " stroke-miterlimit=\"{}\"", s.miter_limit);
            }
            if !s.dash.is_empty() {
                let dash: Vec<String> = s.dash.iter().map(|v| v.to_string()).collect();
                let _ = write!(attrs, " stroke-dasharray=\"{}\"", dash.join(" "));
                if s.dash_offset != 0.0 {
                    let _ = write!(attrs, " stroke-dashoffset=\"{}\"", s.dash_offset);
                }
            }
        }
        if st.stroke_first {
            attrs.push_str(" paint-order=\"stroke\"");
        }
        if !st.anti_alias {
            attrs.push_str(" shape-rendering=\"crispEdges\"");
        }
        let _ = writeln!(out, "{pad}<path{id} d=\"{d}\"{attrs}{attr}/>");
    }
}

/// Standard base64 (RFC 4648, padded), as a data: URL holds it.
fn base64(data: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(data)
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_the_rfc_examples() {
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (i, o) in cases {
            assert_eq!(super::base64(i.as_bytes()), o);
        }
    }
}
