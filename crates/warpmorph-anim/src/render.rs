//! Frames of a scene: the graph evaluated at a frame, static nodes once per render.
//!
//! Vectors are moved by their world maps and drawn by the shape renderer (tiny-skia); images
//! are drawn by the raster engine through their world maps onto a canvas-sized layer (bilinear,
//! transparent beyond their edge, so turned edges are anti-aliased; prefiltered when shrunk,
//! so a quarter-size image does not alias), then composited in premultiplied sRGB. An object or
//! group with opacity below 1 is one layer, composited as a whole (as SVG's group opacity).

use super::content::morphed;
use super::eval::FrameEval;
use super::graph::SceneGraph;
use super::scene::{value_colour, Kind, Prop, Scene};
use image::RgbaImage;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use tiny_skia::Pixmap;
use warpmorph_core::deform::Chain;
use warpmorph_core::error::{Error, Invalid};
use warpmorph_core::geom::{Affine, Point, Vec2};
use warpmorph_core::map::{Map, MapError, Plan, PlanRequest};
use warpmorph_core::raster::{EdgeMode, Filter, Sampling, Source};
use warpmorph_vector::deform::deform_drawing;
use warpmorph_vector::paint::{ImagePaint, Paint};
use warpmorph_vector::{Drawing, Layer, Shape, Style, Subpath};

/// How far (scene units) a deformed outline may stray from the exact deformed shape.
const SHAPE_TOLERANCE: f64 = 0.05;

/// What a node draws, in canvas pixels.
#[derive(Clone, Debug)]
pub enum Item {
    /// Vector shapes.
    Shapes(Vec<Shape>),
    /// Raster pixels (premultiplied), their top-left corner at canvas pixel (x, y).
    Raster {
        /// The pixels, premultiplied.
        pixels: Arc<Pixmap>,
        /// Left column on the canvas.
        x: i32,
        /// Top row on the canvas.
        y: i32,
    },
    /// Items composited as one layer with an opacity (shared, so a cached static item is
    /// never copied to be drawn).
    Layer(f32, Vec<Arc<Item>>),
}

/// Renders frames of a compiled scene.
///
/// ```
/// let script = "canvas 64 32\nframes 11\nshape box rect 0 8 16 16 fill #ff0000\n\
///               change position box to 56 16 from frame 0 to frame 10\n";
/// let c = warpmorph_anim::compile_str("box.wm", script, std::path::Path::new(".")).unwrap();
/// let g = warpmorph_anim::SceneGraph::build(&c.scene, &c.lines);
/// let r = warpmorph_anim::Renderer::new(&c.scene, &g, 1.0, true);
/// let last = r.frame(10).unwrap();
/// assert_eq!(last.get_pixel(60, 16).0, [255, 0, 0, 255]);
/// assert_eq!(last.get_pixel(4, 16).0[3], 0);
/// ```
pub struct Renderer<'a> {
    scene: &'a Scene,
    graph: &'a SceneGraph,
    /// Output scale (previews): canvas and content.
    scale: f64,
    cache: bool,
    cached: Vec<OnceLock<Arc<Item>>>,
    counts: Vec<AtomicUsize>,
    /// The background with the leading static top-level objects drawn on it, and how many
    /// objects that is (made by the first frame drawn).
    base: OnceLock<(usize, Pixmap)>,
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
            base: OnceLock::new(),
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

    /// Frame `k` as a drawing (raster layers as image paints). Fails only where a deformer
    /// cannot move its object at that frame (a point outside a lattice, say).
    pub fn drawing(&self, k: usize) -> Result<Drawing, Error> {
        let ev = FrameEval::new(self.scene, k);
        let items = self.children(&ev, &self.scene.roots().collect::<Vec<_>>())?;
        let (w, h) = self.size();
        let mut d = Drawing::new(w as f32, h as f32, Vec::new());
        flatten(&items, None, &mut d);
        Ok(d)
    }

    /// Frame `k` as pixels: the items composited in order over the background (the same
    /// pixels as rendering [`Renderer::drawing`]). With the cache, the background and the
    /// leading static top-level objects are drawn once per render and copied.
    pub fn frame(&self, k: usize) -> Result<RgbaImage, Error> {
        let ev = FrameEval::new(self.scene, k);
        let roots: Vec<usize> = self.scene.roots().collect();
        let items = self.children(&ev, &roots)?;
        let (w, h) = self.size();
        let blank = || {
            let mut pm = Pixmap::new(w, h).expect("a canvas of checked size");
            if let Some(b) = self.scene.background {
                pm.fill(warpmorph_vector::render::colour(b));
            }
            pm
        };
        // Top-level objects with static depth keep their order; the leading static ones are
        // the same pixels on every frame.
        let fixed_order = roots
            .iter()
            .all(|&r| !self.scene.objects[r].track(Prop::Depth).varies());
        let mut pm;
        let mut from = 0;
        if self.cache && fixed_order {
            let (n, base) = self.base.get_or_init(|| {
                let mut order: Vec<usize> = roots.clone();
                order.sort_by(|a, b| {
                    let d = |i: usize| self.scene.objects[i].track(Prop::Depth).at(0.0)[0];
                    d(*a).total_cmp(&d(*b)).then(a.cmp(b))
                });
                let n = order
                    .iter()
                    .take_while(|&&i| !self.graph.graph[self.graph.output[i]].timed)
                    .count();
                let mut pm = blank();
                paint_items(&items[..n], &mut pm);
                (n, pm)
            });
            pm = base.clone();
            from = *n;
        } else {
            pm = blank();
        }
        paint_items(&items[from..], &mut pm);
        Ok(warpmorph_vector::render::to_image(&pm))
    }

    /// Frame `k` as an SVG document (vector scenes).
    pub fn svg(&self, k: usize) -> Result<String, Error> {
        Ok(warpmorph_vector::svg::write_svg_on(
            &self.drawing(k)?,
            self.scene.background,
        ))
    }

    fn children(&self, ev: &FrameEval, ids: &[usize]) -> Result<Vec<Arc<Item>>, Error> {
        let mut order: Vec<(f64, usize)> = ids
            .iter()
            .map(|&i| (ev.value(i, Prop::Depth)[0], i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        order.into_iter().map(|(_, i)| self.output(ev, i)).collect()
    }

    /// An object's drawing: from the cache when its node is static.
    fn output(&self, ev: &FrameEval, id: usize) -> Result<Arc<Item>, Error> {
        let node = self.graph.output[id];
        let fixed = self.cache && !self.graph.graph[node].timed;
        if fixed {
            if let Some(it) = self.cached[node.index()].get() {
                return Ok(it.clone());
            }
        }
        self.counts[node.index()].fetch_add(1, Ordering::Relaxed);
        let it = Arc::new(self.make(ev, id)?);
        if fixed {
            return Ok(self.cached[node.index()].get_or_init(|| it).clone());
        }
        Ok(it)
    }

    fn to_canvas(&self, ev: &FrameEval, id: usize) -> Affine {
        ev.world(id)
            .then(&Affine::new([self.scale, 0.0, 0.0, 0.0, self.scale, 0.0]))
    }

    /// The object's deformers at this frame, in order (`None` when it has none or they all
    /// rest).
    fn chain(&self, ev: &FrameEval, id: usize) -> Result<Option<Chain>, Error> {
        let o = &self.scene.objects[id];
        let mut chain = Chain::new();
        for &d in &o.deformers {
            let def = &self.scene.deformers[d];
            let m = def.map_at(ev.frame()).map_err(|e| {
                Error::from(Invalid::Combination(format!(
                    "{}: the {} '{}' of '{}' at frame {}: {e}",
                    def.line,
                    def.kind.name(),
                    def.name,
                    o.name,
                    ev.frame()
                )))
            })?;
            chain.push(m);
        }
        Ok((!chain.is_identity()).then_some(chain))
    }

    fn make(&self, ev: &FrameEval, id: usize) -> Result<Item, Error> {
        let o = &self.scene.objects[id];
        let opacity = ev.opacity(id);
        if opacity <= 0.0 {
            return Ok(Item::Layer(1.0, Vec::new()));
        }
        let deform_error = |e: MapError| {
            Error::from(e).within(format!(
                "{}: the deformers of '{}' at frame {}",
                self.graph.graph[self.graph.output[id]].line,
                o.name,
                ev.frame()
            ))
        };
        let inner = match &o.kind {
            Kind::Group => Item::Layer(1.0, self.children(ev, &o.children)?),
            Kind::Shapes(shapes) => {
                let t = self.to_canvas(ev, id);
                let mut out = match &o.keys {
                    Some(k) => k.at(ev.frame()),
                    None => shapes.clone(),
                };
                self.paint(ev, id, &mut out);
                if let Some(chain) = self.chain(ev, id)? {
                    let (w, h) = (self.scene.width as f32, self.scene.height as f32);
                    out = deform_drawing(&Drawing::new(w, h, out), &chain, SHAPE_TOLERANCE)
                        .map_err(deform_error)?
                        .shapes;
                }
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
            } => {
                let px = morphed(pixels, &o.morphs, ev.frame()).map_err(deform_error)?;
                let chain = self.chain(ev, id)?;
                match self
                    .raster(&px, *centre, *size, self.to_canvas(ev, id), chain.as_ref())
                    .map_err(deform_error)?
                {
                    Some((pixels, x, y)) => Item::Raster {
                        pixels: Arc::new(pixels),
                        x,
                        y,
                    },
                    None => Item::Layer(1.0, Vec::new()),
                }
            }
        };
        Ok(if opacity < 1.0 {
            Item::Layer(opacity, vec![Arc::new(inner)])
        } else {
            inner
        })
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
                    .unwrap_or_else(|| warpmorph_vector::paint::StrokeStyle::solid(c, w));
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

    /// The image drawn by the raster engine onto a transparent layer over the part of the
    /// canvas it covers (premultiplied, with its top-left canvas pixel), through its deformers
    /// when it has any (their plan, in the image's pixel coordinates, carried to the canvas by
    /// the object's world map); `None` when it misses the canvas.
    fn raster(
        &self,
        pixels: &RgbaImage,
        centre: Point,
        size: (f64, f64),
        world: Affine,
        chain: Option<&Chain>,
    ) -> Result<Option<(Pixmap, i32, i32)>, MapError> {
        let (w, h) = self.size();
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
        let to_px = place
            .then(&world)
            .then(&Affine::translate(Vec2::new(-0.5, -0.5)));
        // Shrunk: prefilter to about the drawn size (premultiplied), then map the rest;
        // `to_src` carries image pixel coordinates into the prefiltered image's.
        let [a, b, _, d, e, _] = to_px.m;
        let stretch = (a * a + d * d).sqrt().max((b * b + e * e).sqrt());
        let small;
        let mut src: &RgbaImage = pixels;
        let (mut to_src, mut from_src) = (Affine::IDENTITY, to_px);
        if stretch < 0.75 {
            let rw = ((iw * stretch).round() as u32).max(1);
            let rh = ((ih * stretch).round() as u32).max(1);
            small = warpmorph_core::placement::resize_premultiplied(pixels, rw, rh);
            let (kx, ky) = (rw as f64 / iw, rh as f64 / ih);
            to_src = Affine::new([kx, 0.0, 0.5 * kx - 0.5, 0.0, ky, 0.5 * ky - 0.5]);
            let (bx, by) = (iw / rw as f64, ih / rh as f64);
            let back = Affine::new([bx, 0.0, 0.5 * bx - 0.5, 0.0, by, 0.5 * by - 0.5]);
            from_src = back.then(&to_px);
            src = &small;
        }
        let plan = match chain {
            None => {
                // One pixel beyond the edge, read transparent: anti-aliased edges.
                let (sw, sh) = (src.width() as f64, src.height() as f64);
                let corners = [
                    Point::new(-1.0, -1.0),
                    Point::new(sw, -1.0),
                    Point::new(sw, sh),
                    Point::new(-1.0, sh),
                ];
                Plan::new(
                    corners.iter().map(|&c| from_src.apply(c)).collect(),
                    corners.to_vec(),
                    vec![[0, 1, 2], [0, 2, 3]],
                )?
            }
            Some(chain) => {
                let request = PlanRequest {
                    source: (pixels.width(), pixels.height()),
                    target: (pixels.width(), pixels.height()),
                    tolerance: (0.25 / stretch.max(1e-9)).clamp(0.05, 2.0),
                    step: None,
                };
                let p = chain.plan(&request)?;
                p.map_positions(|q| to_px.apply(q), |q| to_src.apply(q))
            }
        };
        // The canvas pixels the plan can touch, whole pixels; the plan shifted onto them.
        let (mut lo, mut hi) = (
            Point::new(f64::INFINITY, f64::INFINITY),
            Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in plan.dst().iter().filter(|p| p.is_finite()) {
            (lo.x, lo.y, hi.x, hi.y) = (lo.x.min(p.x), lo.y.min(p.y), hi.x.max(p.x), hi.y.max(p.y));
        }
        let x0 = (lo.x.floor() - 1.0).clamp(0.0, w as f64);
        let y0 = (lo.y.floor() - 1.0).clamp(0.0, h as f64);
        let x1 = (hi.x.ceil() + 2.0).clamp(0.0, w as f64);
        let y1 = (hi.y.ceil() + 2.0).clamp(0.0, h as f64);
        if !(x1 > x0 && y1 > y0) {
            return Ok(None);
        }
        let shift = Vec2::new(-x0, -y0);
        let plan = plan.map_positions(|p| p + shift, |p| p);
        let mut out = RgbaImage::new((x1 - x0) as u32, (y1 - y0) as u32);
        let sampling = Sampling {
            filter: Filter::Bilinear,
            edge: EdgeMode::Transparent,
        };
        warpmorph_core::raster::draw(&Source::new(src), &plan, sampling, &mut out);
        Ok(Some((premultiplied(&out), x0 as i32, y0 as i32)))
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
            Item::Raster { pixels, x, y } => {
                let img = Arc::new(warpmorph_vector::render::to_image(pixels));
                let (w, h) = (img.width() as f64, img.height() as f64);
                let (x, y) = (*x as f64, *y as f64);
                let rect = Subpath::polyline(
                    &[
                        Point::new(x, y),
                        Point::new(x + w, y),
                        Point::new(x + w, y + h),
                        Point::new(x, y + h),
                    ],
                    true,
                );
                d.shapes.push(Shape {
                    id: String::new(),
                    subpaths: vec![rect],
                    style: Style {
                        fill: Some(Paint::Image(ImagePaint {
                            pixels: img,
                            to_canvas: Affine::translate(Vec2::new(x, y)),
                            quality: warpmorph_vector::paint::ImageQuality::Nearest,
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

/// Straight-alpha pixels premultiplied (rounded as the shape renderer rounds them).
fn premultiplied(img: &RgbaImage) -> Pixmap {
    let mut pm = Pixmap::new(img.width(), img.height()).expect("a layer of checked size");
    for (d, s) in pm.data_mut().chunks_exact_mut(4).zip(img.pixels()) {
        let a = s[3] as u32;
        for k in 0..3 {
            d[k] = ((s[k] as u32 * a + 127) / 255) as u8;
        }
        d[3] = s[3];
    }
    pm
}

/// x / 255, rounded to nearest, for x in 0..=255·255.
fn div255(x: u32) -> u32 {
    (x + 128 + ((x + 128) >> 8)) >> 8
}

/// Premultiplied `src` composited over `dst` (source-over) with its top-left corner at (x, y).
fn composite(dst: &mut Pixmap, src: &Pixmap, x: i32, y: i32) {
    let (dw, dh) = (dst.width() as i32, dst.height() as i32);
    let (sw, sh) = (src.width() as i32, src.height() as i32);
    let (c0, c1) = (x.max(0), (x + sw).min(dw));
    if c1 <= c0 {
        return;
    }
    let data = dst.data_mut();
    let sdata = src.data();
    for row in y.max(0)..(y + sh).min(dh) {
        let d0 = ((row * dw + c0) * 4) as usize;
        let s0 = (((row - y) * sw + (c0 - x)) * 4) as usize;
        let n = ((c1 - c0) * 4) as usize;
        for (d, s) in data[d0..d0 + n]
            .chunks_exact_mut(4)
            .zip(sdata[s0..s0 + n].chunks_exact(4))
        {
            match s[3] {
                255 => d.copy_from_slice(s),
                0 => {}
                a => {
                    let inv = 255 - a as u32;
                    for k in 0..4 {
                        d[k] = (s[k] as u32 + div255(d[k] as u32 * inv)) as u8;
                    }
                }
            }
        }
    }
}

/// Items drawn in order onto `pm`: shapes by the shape renderer, raster pixels composited,
/// layers with an opacity drawn apart and composited as one (as the shape renderer does).
fn paint_items(items: &[Arc<Item>], pm: &mut Pixmap) {
    for it in items {
        match &**it {
            Item::Shapes(shapes) => warpmorph_vector::render::draw_shapes_onto(shapes, pm),
            Item::Raster { pixels, x, y } => composite(pm, pixels, *x, *y),
            Item::Layer(op, inner) if *op >= 1.0 => paint_items(inner, pm),
            Item::Layer(op, inner) => {
                let Some(mut layer) = Pixmap::new(pm.width(), pm.height()) else {
                    continue;
                };
                paint_items(inner, &mut layer);
                warpmorph_vector::render::composite_layer(pm, &layer, *op);
            }
        }
    }
}
