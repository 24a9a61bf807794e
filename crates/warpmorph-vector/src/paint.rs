//! Paints and strokes as SVG has them (solid colours, linear and radial gradients, raster
//! images; caps, joins, miter limits, dashes, stroke transforms), and how a tween interpolates
//! them.
//!
//! The in-between rules, for a paint at time `t` between key paints `a` and `b`:
//! - two colours mix in straight RGBA;
//! - two gradients of one kind interpolate their geometry and transforms, and their stops over
//!   the union of both offset lists (each gradient sampled at every offset);
//! - a colour and a gradient: the colour acts as a gradient of the other's kind and geometry
//!   whose every stop is that colour, then as above;
//! - a linear and a radial gradient: the kind and geometry of `a` until t = 0.5, of `b` from
//!   then, with the stops interpolated throughout;
//! - two raster images: the placement interpolates (the image moves with its outline), the
//!   pixels are those of the nearer key;
//! - a raster image and anything else: `a` until t = 0.5, `b` from then;
//! - a paint and no paint: the paint fades (its alpha scaled by the weight of its side).

use super::Rgba;
use image::RgbaImage;
use std::sync::Arc;
use warpmorph_core::geom::{Affine, Point};

/// A colour stop of a gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// Where, in [0, 1].
    pub offset: f32,
    /// Its colour (stop opacity and paint opacity folded in).
    pub colour: Rgba,
}

/// What a gradient does beyond its ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spread {
    /// The end colours continue.
    Pad,
    /// The gradient repeats mirrored.
    Reflect,
    /// The gradient repeats.
    Repeat,
}

/// A linear or radial gradient.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    /// Its stops, offsets increasing.
    pub stops: Vec<Stop>,
    /// Beyond the ends.
    pub spread: Spread,
    /// Linear: the start of the gradient line. Radial: the focal point.
    pub start: Point,
    /// Linear: the end of the line. Radial: the centre of the end circle.
    pub end: Point,
    /// Radial: the focal radius.
    pub start_radius: f32,
    /// Radial: the end circle's radius.
    pub radius: f32,
    /// From the gradient's coordinates to the canvas.
    pub transform: Affine,
}

/// How a raster image is resampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageQuality {
    /// Nearest pixel (`image-rendering: pixelated`, `optimizeSpeed`).
    Nearest,
    /// Bilinear.
    Bilinear,
    /// Bicubic (the default, as resvg).
    Bicubic,
}

/// A raster image as a paint: its pixels and where they land on the canvas.
#[derive(Clone, Debug)]
pub struct ImagePaint {
    /// The pixels (straight alpha).
    pub pixels: Arc<RgbaImage>,
    /// From image pixel coordinates (pixel (0, 0) covers [0, 1]²) to the canvas.
    pub to_canvas: Affine,
    /// Resampling.
    pub quality: ImageQuality,
    /// Opacity.
    pub opacity: f32,
}

impl PartialEq for ImagePaint {
    fn eq(&self, other: &Self) -> bool {
        (Arc::ptr_eq(&self.pixels, &other.pixels) || self.pixels == other.pixels)
            && self.to_canvas == other.to_canvas
            && self.quality == other.quality
            && self.opacity == other.opacity
    }
}

/// What fills a shape or its stroke.
#[derive(Clone, Debug, PartialEq)]
pub enum Paint {
    /// A colour.
    Solid(Rgba),
    /// A linear gradient.
    Linear(Gradient),
    /// A radial gradient.
    Radial(Gradient),
    /// A raster image (the `<image>` element: its shape is the image's rectangle).
    Image(ImagePaint),
}

impl Paint {
    /// The paint with its alpha scaled by `f`.
    pub fn faded(&self, f: f32) -> Paint {
        match self {
            Paint::Solid(c) => Paint::Solid([c[0], c[1], c[2], c[3] * f]),
            Paint::Linear(g) => Paint::Linear(g.faded(f)),
            Paint::Radial(g) => Paint::Radial(g.faded(f)),
            Paint::Image(i) => Paint::Image(ImagePaint {
                opacity: i.opacity * f,
                ..i.clone()
            }),
        }
    }

    /// The paint moved by the affine map `t` (a colour stays as it is).
    pub fn transform(&mut self, t: &Affine) {
        match self {
            Paint::Solid(_) => {}
            Paint::Linear(g) | Paint::Radial(g) => g.transform = g.transform.then(t),
            Paint::Image(i) => i.to_canvas = i.to_canvas.then(t),
        }
    }

    /// A colour standing in for the paint where one colour must do (the first stop of a
    /// gradient, grey for an image).
    pub fn representative(&self) -> Rgba {
        match self {
            Paint::Solid(c) => *c,
            Paint::Linear(g) | Paint::Radial(g) => {
                g.stops.first().map_or([0.0, 0.0, 0.0, 1.0], |s| s.colour)
            }
            Paint::Image(i) => [0.5, 0.5, 0.5, i.opacity],
        }
    }
}

impl Gradient {
    fn faded(&self, f: f32) -> Gradient {
        Gradient {
            stops: self
                .stops
                .iter()
                .map(|s| Stop {
                    offset: s.offset,
                    colour: [s.colour[0], s.colour[1], s.colour[2], s.colour[3] * f],
                })
                .collect(),
            ..self.clone()
        }
    }

    /// The gradient's colour at offset `o` (stops interpolated in straight RGBA, ends padded).
    pub fn colour_at(&self, o: f32) -> Rgba {
        let Some(first) = self.stops.first() else {
            return [0.0, 0.0, 0.0, 0.0];
        };
        if o <= first.offset {
            return first.colour;
        }
        for w in self.stops.windows(2) {
            if o <= w[1].offset {
                let span = w[1].offset - w[0].offset;
                let f = if span > 0.0 {
                    (o - w[0].offset) / span
                } else {
                    1.0
                };
                return lerp_rgba(w[0].colour, w[1].colour, f);
            }
        }
        self.stops.last().expect("not empty").colour
    }

    /// A gradient of this one's kind and geometry whose every stop is `c`.
    fn solid_like(&self, c: Rgba) -> Gradient {
        Gradient {
            stops: vec![
                Stop {
                    offset: 0.0,
                    colour: c,
                },
                Stop {
                    offset: 1.0,
                    colour: c,
                },
            ],
            ..self.clone()
        }
    }
}

/// Line ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineCap {
    /// Cut at the end.
    Butt,
    /// A half disc.
    Round,
    /// A half square.
    Square,
}

/// Corners.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineJoin {
    /// Sharp, bevelled beyond the miter limit.
    Miter,
    /// Sharp, clipped at the miter limit.
    MiterClip,
    /// Rounded.
    Round,
    /// Cut.
    Bevel,
}

/// A stroke: paint, width and the geometry of its ends, corners and dashes. Widths and dash
/// lengths are measured in the element's own coordinates, which `transform` takes to the canvas
/// (so a stroke under a viewBox or a scale is scaled with it, as SVG draws it).
#[derive(Clone, Debug, PartialEq)]
pub struct StrokeStyle {
    /// Its paint (opacity folded in).
    pub paint: Paint,
    /// Width in the element's units.
    pub width: f32,
    /// Line ends.
    pub cap: LineCap,
    /// Corners.
    pub join: LineJoin,
    /// Miter limit (ratio of miter length to width).
    pub miter_limit: f32,
    /// Dash lengths (empty: solid), in the element's units.
    pub dash: Vec<f32>,
    /// Where the dash pattern starts.
    pub dash_offset: f32,
    /// From the element's coordinates to the canvas.
    pub transform: Affine,
}

impl StrokeStyle {
    /// A plain stroke of colour `c` and width `w` in canvas units.
    pub fn solid(c: Rgba, w: f32) -> StrokeStyle {
        StrokeStyle {
            paint: Paint::Solid(c),
            width: w,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
            miter_limit: 4.0,
            dash: Vec::new(),
            dash_offset: 0.0,
            transform: Affine::IDENTITY,
        }
    }

    /// The width as drawn on the canvas (the element's width scaled by the square root of its
    /// transform's area scale).
    pub fn canvas_width(&self) -> f32 {
        (self.width as f64 * self.transform.determinant().abs().sqrt()) as f32
    }
}

pub(crate) fn lerp_rgba(a: Rgba, b: Rgba, t: f32) -> Rgba {
    [0, 1, 2, 3].map(|i| a[i] + (b[i] - a[i]) * t)
}

fn lerp32(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

fn lerp_affine(a: &Affine, b: &Affine, t: f64) -> Affine {
    let mut m = [0.0; 6];
    for (i, v) in m.iter_mut().enumerate() {
        *v = a.m[i] + (b.m[i] - a.m[i]) * t;
    }
    Affine::new(m)
}

/// Two gradients' stops over the union of their offsets, mixed.
fn lerp_stops(a: &Gradient, b: &Gradient, t: f32) -> Vec<Stop> {
    let mut offsets: Vec<f32> = a
        .stops
        .iter()
        .chain(&b.stops)
        .map(|s| s.offset.clamp(0.0, 1.0))
        .collect();
    offsets.sort_by(f32::total_cmp);
    offsets.dedup();
    offsets
        .into_iter()
        .map(|o| Stop {
            offset: o,
            colour: lerp_rgba(a.colour_at(o), b.colour_at(o), t),
        })
        .collect()
}

fn lerp_gradient(a: &Gradient, b: &Gradient, t: f64) -> Gradient {
    let t32 = t as f32;
    Gradient {
        stops: lerp_stops(a, b, t32),
        spread: if t < 0.5 { a.spread } else { b.spread },
        start: a.start.lerp(b.start, t),
        end: a.end.lerp(b.end, t),
        start_radius: lerp32(a.start_radius, b.start_radius, t32),
        radius: lerp32(a.radius, b.radius, t32),
        transform: lerp_affine(&a.transform, &b.transform, t),
    }
}

/// The paint at `t` between `a` and `b` (the module documentation gives the rules).
pub fn lerp_paint(a: &Paint, b: &Paint, t: f64) -> Paint {
    use Paint as P;
    let t32 = t as f32;
    match (a, b) {
        (P::Solid(x), P::Solid(y)) => P::Solid(lerp_rgba(*x, *y, t32)),
        (P::Linear(x), P::Linear(y)) => P::Linear(lerp_gradient(x, y, t)),
        (P::Radial(x), P::Radial(y)) => P::Radial(lerp_gradient(x, y, t)),
        (P::Solid(c), P::Linear(g)) => P::Linear(lerp_gradient(&g.solid_like(*c), g, t)),
        (P::Solid(c), P::Radial(g)) => P::Radial(lerp_gradient(&g.solid_like(*c), g, t)),
        (P::Linear(g), P::Solid(c)) => P::Linear(lerp_gradient(g, &g.solid_like(*c), t)),
        (P::Radial(g), P::Solid(c)) => P::Radial(lerp_gradient(g, &g.solid_like(*c), t)),
        (P::Linear(x), P::Radial(y)) | (P::Radial(x), P::Linear(y)) => {
            let stops = lerp_stops(x, y, t32);
            let (kind, g) = if t < 0.5 { (a, x) } else { (b, y) };
            let g = Gradient { stops, ..g.clone() };
            if matches!(kind, P::Linear(_)) {
                P::Linear(g)
            } else {
                P::Radial(g)
            }
        }
        // An image moves with its outline: its placement interpolates, its pixels are the
        // nearer key's.
        (P::Image(x), P::Image(y)) => P::Image(ImagePaint {
            pixels: if t < 0.5 {
                x.pixels.clone()
            } else {
                y.pixels.clone()
            },
            to_canvas: lerp_affine(&x.to_canvas, &y.to_canvas, t),
            quality: if t < 0.5 { x.quality } else { y.quality },
            opacity: lerp32(x.opacity, y.opacity, t32),
        }),
        _ => {
            if t < 0.5 {
                a.clone()
            } else {
                b.clone()
            }
        }
    }
}

/// An optional paint at `t`: a paint on one side only fades in or out.
pub fn lerp_optional(a: Option<&Paint>, b: Option<&Paint>, t: f64) -> Option<Paint> {
    match (a, b) {
        (Some(x), Some(y)) => Some(lerp_paint(x, y, t)),
        (Some(x), None) => Some(x.faded(1.0 - t as f32)),
        (None, Some(y)) => Some(y.faded(t as f32)),
        (None, None) => None,
    }
}

/// A stroke at `t` between `a` and `b`; one on one side only fades, keeping its width.
pub fn lerp_stroke(
    a: Option<&StrokeStyle>,
    b: Option<&StrokeStyle>,
    t: f64,
) -> Option<StrokeStyle> {
    let t32 = t as f32;
    match (a, b) {
        (Some(x), Some(y)) => Some(StrokeStyle {
            paint: lerp_paint(&x.paint, &y.paint, t),
            width: lerp32(x.width, y.width, t32),
            cap: if t < 0.5 { x.cap } else { y.cap },
            join: if t < 0.5 { x.join } else { y.join },
            miter_limit: lerp32(x.miter_limit, y.miter_limit, t32),
            dash: if x.dash.len() == y.dash.len() {
                x.dash
                    .iter()
                    .zip(&y.dash)
                    .map(|(p, q)| lerp32(*p, *q, t32))
                    .collect()
            } else if t < 0.5 {
                x.dash.clone()
            } else {
                y.dash.clone()
            },
            dash_offset: lerp32(x.dash_offset, y.dash_offset, t32),
            transform: lerp_affine(&x.transform, &y.transform, t),
        }),
        (Some(x), None) => Some(StrokeStyle {
            paint: x.paint.faded(1.0 - t32),
            ..x.clone()
        }),
        (None, Some(y)) => Some(StrokeStyle {
            paint: y.paint.faded(t32),
            ..y.clone()
        }),
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(stops: &[(f32, Rgba)]) -> Gradient {
        Gradient {
            stops: stops
                .iter()
                .map(|&(offset, colour)| Stop { offset, colour })
                .collect(),
            spread: Spread::Pad,
            start: Point::new(0.0, 0.0),
            end: Point::new(10.0, 0.0),
            start_radius: 0.0,
            radius: 0.0,
            transform: Affine::IDENTITY,
        }
    }

    const RED: Rgba = [1.0, 0.0, 0.0, 1.0];
    const BLUE: Rgba = [0.0, 0.0, 1.0, 1.0];
    const GREEN: Rgba = [0.0, 1.0, 0.0, 1.0];

    #[test]
    fn gradients_mix_over_the_union_of_their_stops() {
        let a = linear(&[(0.0, RED), (1.0, BLUE)]);
        let b = linear(&[(0.0, RED), (0.5, GREEN), (1.0, BLUE)]);
        let Paint::Linear(m) = lerp_paint(&Paint::Linear(a.clone()), &Paint::Linear(b), 0.5) else {
            panic!("a linear gradient");
        };
        let offsets: Vec<f32> = m.stops.iter().map(|s| s.offset).collect();
        assert_eq!(offsets, [0.0, 0.5, 1.0]);
        // At 0.5: a gives purple (0.5, 0, 0.5), b green; half way between.
        assert_eq!(m.stops[1].colour, [0.25, 0.5, 0.25, 1.0]);
        // The ends give the keys.
        assert_eq!(
            lerp_paint(&Paint::Linear(a.clone()), &Paint::Solid(GREEN), 0.0),
            Paint::Linear(lerp_gradient(&a, &a, 0.0))
        );
    }

    #[test]
    fn a_colour_becomes_a_gradient_of_the_others_kind() {
        let g = linear(&[(0.0, RED), (1.0, BLUE)]);
        let Paint::Linear(m) = lerp_paint(&Paint::Solid(GREEN), &Paint::Linear(g), 0.25) else {
            panic!("a linear gradient");
        };
        assert_eq!(m.stops[0].colour, lerp_rgba(GREEN, RED, 0.25));
        assert_eq!(m.stops[1].colour, lerp_rgba(GREEN, BLUE, 0.25));
    }

    #[test]
    fn a_paint_on_one_side_fades() {
        let p = lerp_optional(Some(&Paint::Solid(RED)), None, 0.75).unwrap();
        assert_eq!(p, Paint::Solid([1.0, 0.0, 0.0, 0.25]));
        assert_eq!(lerp_optional(None, None, 0.5), None);
    }
}
