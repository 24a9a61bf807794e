//! A scene: a canvas, a frame count and a tree of objects (shapes, images, groups), each with
//! tracks for its animatable properties. Scripts compile to it ([`super::compile`]); Rust code
//! can build one directly.

use super::content::{MorphStep, SceneDeformer, ShapeKeys};
use super::error::SceneError;
use super::track::{Event, Place, Track, Value};
use image::RgbaImage;
use std::sync::Arc;
use warpmorph_core::geom::{Affine, Point};
use warpmorph_vector::{Rgba, Shape};

/// An animatable property.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Prop {
    /// Where the pivot goes (x, y).
    Position,
    /// Degrees, positive clockwise on screen (SVG's rotate()).
    Rotation,
    /// Factors (sx, sy).
    Scale,
    /// 0..1, the object as one layer.
    Opacity,
    /// Fill colour of a shape (linear-light RGBA).
    Fill,
    /// Stroke colour of a shape (linear-light RGBA).
    Stroke,
    /// Stroke width of a shape.
    Width,
    /// Draw order within the parent (higher on top; ties in declaration order).
    Depth,
}

/// Every property, in track order.
pub const PROPS: [Prop; 8] = [
    Prop::Position,
    Prop::Rotation,
    Prop::Scale,
    Prop::Opacity,
    Prop::Fill,
    Prop::Stroke,
    Prop::Width,
    Prop::Depth,
];

impl Prop {
    /// Its name in scripts.
    pub fn name(self) -> &'static str {
        match self {
            Prop::Position => "position",
            Prop::Rotation => "rotation",
            Prop::Scale => "scale",
            Prop::Opacity => "opacity",
            Prop::Fill => "fill",
            Prop::Stroke => "stroke",
            Prop::Width => "width",
            Prop::Depth => "depth",
        }
    }

    /// The property named `s`.
    pub fn parse(s: &str) -> Option<Prop> {
        PROPS.into_iter().find(|p| p.name() == s)
    }

    /// Whether only shapes have it.
    pub fn shapes_only(self) -> bool {
        matches!(self, Prop::Fill | Prop::Stroke | Prop::Width)
    }

    /// Whether it holds a colour.
    pub fn is_colour(self) -> bool {
        matches!(self, Prop::Fill | Prop::Stroke)
    }
}

/// What an object is.
#[derive(Clone, Debug)]
pub enum Kind {
    /// Vector shapes, in the parent's coordinates as defined.
    Shapes(Vec<Shape>),
    /// A raster image: its pixels, where its centre goes and its size in scene units.
    Image {
        /// The pixels.
        pixels: Arc<RgbaImage>,
        /// Where its centre is.
        centre: Point,
        /// Its size in scene units.
        size: (f64, f64),
        /// The file it was read from, for the graph.
        file: String,
    },
    /// A container: its children move with it.
    Group,
}

/// An object of the scene.
#[derive(Clone, Debug)]
pub struct Object {
    /// Its name.
    pub name: String,
    /// What it is.
    pub kind: Kind,
    /// Its group, if any.
    pub parent: Option<usize>,
    /// Its children (groups), in declaration order.
    pub children: Vec<usize>,
    /// The point it turns and scales about.
    pub pivot: Point,
    /// One track per property, in [`PROPS`] order.
    pub tracks: Vec<Track>,
    /// Where it is defined.
    pub place: Place,
    /// Key shapes (a shape object), in-betweened.
    pub keys: Option<Arc<ShapeKeys>>,
    /// Morphs into other images (an image object), in frame order.
    pub morphs: Vec<MorphStep>,
    /// Its deformers (indices into [`Scene::deformers`]), in the order declared.
    pub deformers: Vec<usize>,
}

impl Object {
    /// The track of `prop`.
    pub fn track(&self, prop: Prop) -> &Track {
        &self.tracks[prop as usize]
    }

    /// The track of `prop`, to add events to.
    pub fn track_mut(&mut self, prop: Prop) -> &mut Track {
        &mut self.tracks[prop as usize]
    }
}

/// A whole scene.
///
/// ```
/// use warpmorph_anim::scene::{Kind, Prop};
/// use warpmorph_anim::track::{Event, Target};
/// use warpmorph_core::{Ease, Point};
/// use warpmorph_vector::{Shape, Style, Subpath};
/// let mut scene = warpmorph_anim::Scene::new(32, 16, 5);
/// let pts = [Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(4.0, 4.0)];
/// let shape = Shape { subpaths: vec![Subpath::polyline(&pts, true)], style: Style::filled([0.0, 0.0, 1.0, 1.0]), ..Shape::default() };
/// let id = scene.add("tri", Kind::Shapes(vec![shape]), None, None, (0, 0..0)).unwrap();
/// let change = Event::Change { a: 0.0, b: 4.0, target: Target::To([20.0, 8.0, 0.0, 0.0]), ease: Ease::Linear };
/// scene.push(id, Prop::Position, change, (0, 0..0));
/// scene.finish().unwrap();
/// assert_eq!(scene.frames, 5);
/// ```
#[derive(Clone, Debug)]
pub struct Scene {
    /// Canvas width (pixels = scene units).
    pub width: u32,
    /// Canvas height.
    pub height: u32,
    /// Frames, numbered 0..frames-1.
    pub frames: usize,
    /// Frames per second (for GIF timing).
    pub fps: f64,
    /// The background, or transparent.
    pub background: Option<Rgba>,
    /// The objects in declaration order.
    pub objects: Vec<Object>,
    /// The deformers, in declaration order.
    pub deformers: Vec<SceneDeformer>,
    /// Object names to indices.
    index: std::collections::HashMap<String, usize>,
    /// Deformer names to indices.
    deformer_index: std::collections::HashMap<String, usize>,
}

/// Most frames a scene may have.
pub const MAX_FRAMES: usize = 1_000_000;

/// Largest canvas side.
pub const MAX_SIDE: u32 = 16384;

/// sRGB colour (straight alpha) to the linear-light value tracks hold.
pub fn colour_value(c: Rgba) -> Value {
    let lin = |v: f32| warpmorph_core::raster::srgb_to_linear(v) as f64;
    [lin(c[0]), lin(c[1]), lin(c[2]), c[3] as f64]
}

/// A track's linear-light value back to sRGB.
pub fn value_colour(v: Value) -> Rgba {
    let s = |x: f64| warpmorph_core::raster::linear_to_srgb(x.clamp(0.0, 1.0) as f32);
    [s(v[0]), s(v[1]), s(v[2]), v[3].clamp(0.0, 1.0) as f32]
}

impl Scene {
    /// An empty scene of `width` x `height` and `frames` frames at 30 frames per second.
    pub fn new(width: u32, height: u32, frames: usize) -> Scene {
        Scene {
            width,
            height,
            frames,
            fps: 30.0,
            background: None,
            objects: Vec::new(),
            deformers: Vec::new(),
            index: std::collections::HashMap::new(),
            deformer_index: std::collections::HashMap::new(),
        }
    }

    /// The object named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// Adds an object under `parent` (defined at `place`, for errors); returns its index.
    /// Its pivot: the shapes' centroid, the image's centre, or `pivot` for a group (the mean
    /// of its children's pivots when `None`, fixed by [`Scene::finish`]).
    pub fn add(
        &mut self,
        name: &str,
        kind: Kind,
        parent: Option<usize>,
        pivot: Option<Point>,
        place: Place,
    ) -> Result<usize, SceneError> {
        if let Some(other) = self.find(name) {
            let o = &self.objects[other];
            return Err(SceneError::at(
                place.0,
                place.1,
                format!("an object named '{name}' is already defined"),
            )
            .also(o.place.0, o.place.1.clone(), "first defined here"));
        }
        let pivot = pivot.unwrap_or_else(|| match &kind {
            Kind::Shapes(s) => {
                warpmorph_vector::tween::shapes_centroid(s.iter()).unwrap_or_default()
            }
            Kind::Image { centre, .. } => *centre,
            Kind::Group => Point::new(f64::NAN, f64::NAN),
        });
        let (fill, stroke, width) = match &kind {
            Kind::Shapes(s) => {
                let first = s.first();
                let solid = |p: Option<&warpmorph_vector::paint::Paint>| match p {
                    Some(warpmorph_vector::paint::Paint::Solid(c)) => *c,
                    _ => [0.0, 0.0, 0.0, 1.0],
                };
                (
                    solid(first.and_then(|s| s.style.fill.as_ref())),
                    solid(first.and_then(|s| s.style.stroke.as_ref().map(|k| &k.paint))),
                    first
                        .and_then(|s| s.style.stroke.as_ref())
                        .map_or(1.0, |k| k.width as f64),
                )
            }
            _ => ([0.0; 4], [0.0; 4], 1.0),
        };
        let tracks = PROPS
            .iter()
            .map(|p| match p {
                Prop::Position => Track::new([pivot.x, pivot.y, 0.0, 0.0], 2),
                Prop::Rotation => Track::new([0.0; 4], 1),
                Prop::Scale => Track::new([1.0, 1.0, 0.0, 0.0], 2),
                Prop::Opacity => Track::new([1.0, 0.0, 0.0, 0.0], 1),
                Prop::Fill => Track::new(colour_value(fill), 4),
                Prop::Stroke => Track::new(colour_value(stroke), 4),
                Prop::Width => Track::new([width, 0.0, 0.0, 0.0], 1),
                Prop::Depth => Track::new([0.0; 4], 1),
            })
            .collect();
        let id = self.objects.len();
        self.index.insert(name.to_string(), id);
        self.objects.push(Object {
            name: name.to_string(),
            kind,
            parent,
            children: Vec::new(),
            pivot,
            tracks,
            place,
            keys: None,
            morphs: Vec::new(),
            deformers: Vec::new(),
        });
        if let Some(p) = parent {
            self.objects[p].children.push(id);
        }
        Ok(id)
    }

    /// The deformer named `name`.
    pub fn find_deformer(&self, name: &str) -> Option<usize> {
        self.deformer_index.get(name).copied()
    }

    /// Binds a deformer to its object (after the deformers bound before it); returns its
    /// index. Its keys are resolved by [`Scene::finish`].
    pub fn add_deformer(&mut self, d: SceneDeformer) -> Result<usize, SceneError> {
        if let Some(other) = self.find_deformer(&d.name) {
            let o = &self.deformers[other];
            return Err(SceneError::at(
                d.place.0,
                d.place.1.clone(),
                format!("a deformer named '{}' is already defined", d.name),
            )
            .also(o.place.0, o.place.1.clone(), "first defined here"));
        }
        let id = self.deformers.len();
        self.deformer_index.insert(d.name.clone(), id);
        self.objects[d.object].deformers.push(id);
        self.deformers.push(d);
        Ok(id)
    }

    /// Simulations write and read their checkpoints in `dir`, named by `salt` (what the script
    /// is) and their own names.
    pub fn use_checkpoints(&self, dir: &std::path::Path, salt: u64) {
        for d in &self.deformers {
            if let super::content::DeformKind::Simulate { run, .. } = &d.kind {
                use std::hash::Hasher;
                // FNV-1a of the name, from the script's fingerprint.
                let mut hasher = fnv::FnvHasher::with_key(salt ^ 0xcbf2_9ce4_8422_2325);
                hasher.write(d.name.as_bytes());
                let h = hasher.finish();
                run.use_checkpoints(std::sync::Arc::new(
                    warpmorph_io::checkpoints::DirStore::new(dir, h),
                ));
            }
        }
    }

    /// Adds an event to a track of object `id`.
    pub fn push(&mut self, id: usize, prop: Prop, event: Event, place: Place) {
        self.objects[id].track_mut(prop).push(event, place);
    }

    /// Fixes group pivots left open and resolves every track into keys (refusing conflicts).
    /// Call once, after the last object and event.
    pub fn finish(&mut self) -> Result<(), SceneError> {
        for id in (0..self.objects.len()).rev() {
            if self.objects[id].pivot.x.is_nan() {
                let kids = &self.objects[id].children;
                let n = kids.len().max(1) as f64;
                let (sx, sy) = kids.iter().fold((0.0, 0.0), |(x, y), &k| {
                    let p = self.objects[k].pivot;
                    (x + p.x, y + p.y)
                });
                let p = Point::new(sx / n, sy / n);
                let o = &mut self.objects[id];
                o.pivot = p;
                o.tracks[Prop::Position as usize].default = [p.x, p.y, 0.0, 0.0];
            }
        }
        for o in &mut self.objects {
            for t in &mut o.tracks {
                t.resolve()?;
            }
        }
        for d in &mut self.deformers {
            d.blend.resolve(d.basis.len())?;
        }
        Ok(())
    }

    /// The top-level objects, in declaration order.
    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.objects.len()).filter(|&i| self.objects[i].parent.is_none())
    }
}

/// The local map of an object: p -> position + R(rotation) S(scale) (p - pivot).
pub fn local_map(pivot: Point, position: [f64; 2], rotation_deg: f64, scale: [f64; 2]) -> Affine {
    let (s, c) = rotation_deg.to_radians().sin_cos();
    let (sx, sy) = (scale[0], scale[1]);
    // R·S = [c·sx, -s·sy; s·sx, c·sy].
    let (a, b, d, e) = (c * sx, -s * sy, s * sx, c * sy);
    Affine::new([
        a,
        b,
        position[0] - (a * pivot.x + b * pivot.y),
        d,
        e,
        position[1] - (d * pivot.x + e * pivot.y),
    ])
}
