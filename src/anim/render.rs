//! Frames of a scene: the graph evaluated at a frame, static nodes once per render.
//!
//! Vectors are moved by their world maps and drawn by the shape renderer (tiny-skia); images
//! are drawn by the raster engine through their world maps onto a canvas-sized layer (bilinear,
//! transparent beyond their edge, so turned edges are anti-aliased; prefiltered when shrunk,
//! so a quarter-size image does not alias), then composited in premultiplied sRGB. An object or
//! group with opacity below 1 is one layer, composited as a whole (as SVG's group opacity).

use super::eval::FrameEval;
use super::graph::SceneGraph;
use super::scene::{value_colour, Kind, Prop, Scene};
use crate::geom::{Affine, Point, Vec2};
use crate::map::Plan;
use crate::raster::{EdgeMode, Filter, Sampling, Source};
use crate::shape::{Drawing, ImagePaint, Layer, Paint, Shape, Style, Subpath};
use image::RgbaImage;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// What a node draws, in canvas pixels.
#[derive(Clone, Debug)]
pub enum Item {
    /// Vector shapes.
    Shapes(Vec<Shape>),
    /// A canvas-sized raster layer (straight alpha).
    Raster(Arc<RgbaImage>),
    /// Items composited as one layer with an opacity (shared, so a cached static item is
    /// never copied to be drawn).
    Layer(f32, Vec<Arc<Item>>),
}

/// Renders frames of a compiled scene.
pub struct Renderer<'a> {
    scene: &'a Scene,
    graph: &'a SceneGraph,
    /// Output scale (previews): canvas and content.
    scale: f64,
    cache: bool,
    cached: Vec<OnceLock<Arc<Item>>>,
    counts: Vec<AtomicUsize>,
}

impl<'a> Renderer<'a> {
    /// A renderer of `scene` through `graph`, at `scale` (1 = full size), caching static
    /// nodes unless `cache` is false.
    pub fn new(scene: &'a Scene, graph: &'a SceneGraph, scale: f64, cache: bool) -> Renderer<'a> {
        let n = graph.graph.node_count();
        Renderer {
            scene,
            graph,
            scale,
            cache,
            cached: (0..n).map(|_| OnceLock::new()).collect(),
            counts: (0..n).map(|_| AtomicUsize::new(0)).collect(),
        }
    }

    /// The output size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let s = |v: u32| ((v as f64 * self.scale).round() as u32).max(1);
        (s(self.scene.width), s(self.scene.height))
    }

    /// How many times each object's draw (or group) node was evaluated so far.
    pub fn evaluations(&self, object: usize) -> usize {
        self.counts[self.graph.output[object].index()].load(Ordering::Relaxed)
    }

    /// Frame `k` as a drawing (raster layers as image paints).
    pub fn drawing(&self, k: usize) -> Drawing {
        let ev = FrameEval::new(self.scene, k);
        let items = self.children(&ev, &self.scene.roots().collect::<Vec<_>>());
        let (w, h) = self.size();
        let mut d = Drawing::new(w as f32, h as f32, Vec::new());
        flatten(&items, None, &mut d);
        d
    }

    /// Frame `k` as pixels.
    pub fn frame(&self, k: usize) -> RgbaImage {
        crate::shape::render::render(&self.drawing(k), self.scene.background)
    }

    /// Frame `k` as an SVG document (vector scenes).
    pub fn svg(&self, k: usize) -> String {
        crate::shape::svg::write_svg_on(&self.drawing(k), self.scene.background)
    }

    fn children(&self, ev: &FrameEval, ids: &[usize]) -> Vec<Arc<Item>> {
        let mut order: Vec<(f64, usize)> = ids
            .iter()
            .map(|&i| (ev.value(i, Prop::Depth)[0], i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        order.into_iter().map(|(_, i)| self.output(ev, i)).collect()
    }

    /// An object's drawing: from the cache when its node is static.
    fn output(&self, ev: &FrameEval, id: usize) -> Arc<Item> {
        let node = self.graph.output[id];
        let fixed = self.cache && !self.graph.graph[node].timed;
        if fixed {
            if let Some(it) = self.cached[node.index()].get() {
                return it.clone();
            }
        }
        self.counts[node.index()].fetch_add(1, Ordering::Relaxed);
        let it = Arc::new(self.make(ev, id));
        if fixed {
            return self.cached[node.index()].get_or_init(|| it).clone();
        }
        it
    }

    fn to_canvas(&self, ev: &FrameEval, id: usize) -> Affine {
        ev.world(id)
            .then(&Affine::new([self.scale, 0.0, 0.0, 0.0, self.scale, 0.0]))
    }

    fn make(&self, ev: &FrameEval, id: usize) -> Item {
        let o = &self.scene.objects[id];
        let opacity = ev.opacity(id);
        if opacity <= 0.0 {
            return Item::Layer(1.0, Vec::new());
        }
        let inner = match &o.kind {
            Kind::Group => Item::Layer(1.0, self.children(ev, &o.children)),
            Kind::Shapes(shapes) => {
                let t = self.to_canvas(ev, id);
                let mut out = shapes.clone();
                self.paint(ev, id, &mut out);
                for s in &mut out {
                    s.transform(&t);
                }
                Item::Shapes(out)
            }
            Kind::Image {
                pixels,
                centre,
                size,
                ..
            } => Item::Raster(Arc::new(self.raster(
                pixels,
                *centre,
                *size,
                self.to_canvas(ev, id),
            ))),
        };
        if opacity < 1.0 {
            Item::Layer(opacity, vec![Arc::new(inner)])
        } else {
            inner
        }
    }

    /// Colour and width tracks that have keys or drives override the shapes' own paint.
    fn paint(&self, ev: &FrameEval, id: usize, shapes: &mut [Shape]) {
        let o = &self.scene.objects[id];
        let keyed = |p: Prop| !o.track(p).keys().is_empty() || !o.track(p).drives().is_empty();
        for s in shapes {
            if keyed(Prop::Fill) {
                s.style.fill = Some(Paint::Solid(value_colour(ev.value(id, Prop::Fill))));
            }
            if keyed(Prop::Stroke) || keyed(Prop::Width) {
                let c = value_colour(ev.value(id, Prop::Stroke));
                let w = ev.value(id, Prop::Width)[0].max(0.0) as f32;
                let mut k = s
                    .style
                    .stroke
                    .clone()
                    .unwrap_or_else(|| crate::shape::StrokeStyle::solid(c, w));
                if keyed(Prop::Stroke) {
                    k.paint = Paint::Solid(c);
                }
                if keyed(Prop::Width) {
                    k.width = w;
                }
                s.style.stroke = Some(k);
            }
        }
    }

    /// The image drawn by the raster engine onto a transparent canvas-sized layer.
    fn raster(
        &self,
        pixels: &RgbaImage,
        centre: Point,
        size: (f64, f64),
        world: Affine,
    ) -> RgbaImage {
        let (w, h) = self.size();
        let mut out = RgbaImage::new(w, h);
        let (iw, ih) = (pixels.width() as f64, pixels.height() as f64);
        let (sx, sy) = (size.0 / iw, size.1 / ih);
        // Image pixel centres (at integers) to scene units, to canvas pixel centres.
        let place = Affine::new([
            sx,
            0.0,
            centre.x - size.0 / 2.0 + 0.5 * sx,
            0.0,
            sy,
            centre.y - size.1 / 2.0 + 0.5 * sy,
        ]);
        let mut to_px = place
            .then(&world)
            .then(&Affine::translate(Vec2::new(-0.5, -0.5)));
        // Shrunk: prefilter to about the drawn size (premultiplied), then map the rest.
        let [a, b, _, d, e, _] = to_px.m;
        let stretch = (a * a + d * d).sqrt().max((b * b + e * e).sqrt());
        let small;
        let mut src: &RgbaImage = pixels;
        if stretch < 0.75 {
            let rw = ((iw * stretch).round() as u32).max(1);
            let rh = ((ih * stretch).round() as u32).max(1);
            small = crate::ops::resize_premultiplied(pixels, rw, rh);
            let (kx, ky) = (iw / rw as f64, ih / rh as f64);
            let back = Affine::new([kx, 0.0, 0.5 * kx - 0.5, 0.0, ky, 0.5 * ky - 0.5]);
            to_px = back.then(&to_px);
            src = &small;
        }
        let (sw, sh) = (src.width() as f64, src.height() as f64);
        // One pixel beyond the edge, read transparent: anti-aliased edges.
        let corners = [
            Point::new(-1.0, -1.0),
            Point::new(sw, -1.0),
            Point::new(sw, sh),
            Point::new(-1.0, sh),
        ];
        let plan = Plan {
            dst: corners.iter().map(|&c| to_px.apply(c)).collect(),
            src: corners.to_vec(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            lattice: None,
        };
        let sampling = Sampling {
            filter: Filter::Bilinear,
            edge: EdgeMode::Transparent,
        };
        crate::raster::draw(&Source::new(src), &plan, sampling, &mut out);
        out
    }
}

/// Items into a drawing's shapes and layers (a raster layer as a full-canvas image paint).
fn flatten(items: &[Arc<Item>], layer: Option<usize>, d: &mut Drawing) {
    for it in items {
        match &**it {
            Item::Shapes(shapes) => d.shapes.extend(shapes.iter().cloned().map(|mut s| {
                s.layer = layer;
                s
            })),
            Item::Raster(img) => {
                let (w, h) = (img.width() as f64, img.height() as f64);
                let rect = Subpath::polyline(
                    &[
                        Point::new(0.0, 0.0),
                        Point::new(w, 0.0),
                        Point::new(w, h),
                        Point::new(0.0, h),
                    ],
                    true,
                );
                d.shapes.push(Shape {
                    id: String::new(),
                    subpaths: vec![rect],
                    style: Style {
                        fill: Some(Paint::Image(ImagePaint {
                            pixels: img.clone(),
                            to_canvas: Affine::IDENTITY,
                            quality: crate::shape::paint::ImageQuality::Nearest,
                            opacity: 1.0,
                        })),
                        anti_alias: false,
                        ..Style::default()
                    },
                    layer,
                });
            }
            Item::Layer(op, inner) if *op >= 1.0 => flatten(inner, layer, d),
            Item::Layer(op, inner) => {
                d.layers.push(Layer {
                    parent: layer,
                    id: String::new(),
                    opacity: *op,
                    clip: None,
                    mask: None,
                });
                let l = d.layers.len() - 1;
                flatten(inner, Some(l), d);
            }
        }
    }
}
