//! What an object shows at a frame, before its transform: key shapes in-betweened by the tween
//! machinery, morphs of an image into others, and the deformers bound to it, each with keys of
//! its own.
//!
//! A deformer's keys hold point sets (moved lattices, FFD control lattices, bent spines, pull
//! displacements). They are blended as AL's articulated variables are: the value at a frame is
//! Σ w_j · basis_j, where the weights are tracks keyed with the indicator of the set each key
//! names, so before the first key the deformer holds the first key, a `change` starts from
//! whatever the deformer holds at its first frame, and conflicts are refused naming both lines,
//! exactly as for numbers.

use super::error::SceneError;
use super::track::{Event, Place, Target, Track};
use image::RgbaImage;
use std::sync::Arc;
use warpmorph_core::deform::{Deformer, Ffd, Frame, Lattice, PolylineDeform, Pull};
use warpmorph_core::ease::Ease;
use warpmorph_core::geom::{Grid, Point, Vec2};
use warpmorph_core::map::Timed;
use warpmorph_core::morph::Morph;
use warpmorph_vector::tween::{MatchOptions, Tween};
use warpmorph_vector::{Drawing, Shape};

/// Weights over a basis of point sets, keyed like a track.
#[derive(Clone, Debug, Default)]
pub struct Blend {
    events: Vec<(BlendEvent, Place)>,
    tracks: Vec<Track>,
}

#[derive(Clone, Debug)]
enum BlendEvent {
    Set {
        frame: f64,
        j: usize,
        ease: Ease,
    },
    Change {
        a: f64,
        b: f64,
        j: usize,
        ease: Ease,
    },
}

impl Blend {
    /// `set … at frame N`: set `j` of the basis from `frame` on.
    pub fn set(&mut self, j: usize, frame: f64, ease: Ease, place: Place) {
        self.events
            .push((BlendEvent::Set { frame, j, ease }, place));
    }

    /// `change … to … from frame A to frame B`: from what is held at A to set `j` at B.
    pub fn change(&mut self, j: usize, a: f64, b: f64, ease: Ease, place: Place) {
        self.events
            .push((BlendEvent::Change { a, b, j, ease }, place));
    }

    /// Resolves the keys over a basis of `count` sets (set 0 is the one held with no keys).
    pub fn resolve(&mut self, count: usize) -> Result<(), SceneError> {
        let groups = count.div_ceil(4).max(1);
        let indicator = |g: usize, j: usize| -> [f64; 4] {
            std::array::from_fn(|k| if 4 * g + k == j { 1.0 } else { 0.0 })
        };
        self.tracks = (0..groups)
            .map(|g| {
                let mut t = Track::new(indicator(g, 0), 4);
                for (e, place) in &self.events {
                    let event = match *e {
                        BlendEvent::Set { frame, j, ease } => Event::Set {
                            frame,
                            value: indicator(g, j),
                            ease,
                        },
                        BlendEvent::Change { a, b, j, ease } => Event::Change {
                            a,
                            b,
                            target: Target::To(indicator(g, j)),
                            ease,
                        },
                    };
                    t.push(event, place.clone());
                }
                t
            })
            .collect();
        for t in &mut self.tracks {
            t.resolve()?;
        }
        Ok(())
    }

    /// The weight of each set of the basis at `frame` (they sum to 1).
    pub fn weights(&self, frame: f64, count: usize) -> Vec<f64> {
        let mut w: Vec<f64> = self.tracks.iter().flat_map(|t| t.at(frame)).collect();
        w.resize(count, 0.0);
        if self.tracks.is_empty() && count > 0 {
            w[0] = 1.0;
        }
        w
    }

    /// Whether the weights change from frame to frame.
    pub fn varies(&self) -> bool {
        self.tracks.iter().any(Track::varies)
    }

    /// Whether any key was given.
    pub fn keyed(&self) -> bool {
        !self.events.is_empty()
    }
}

/// What a deformer of a scene is, beyond its keyed point sets.
#[derive(Clone, Debug)]
pub enum DeformKind {
    /// 2D grid deformation of a rest lattice; the keys are moved lattices of its size.
    Lattice {
        /// The rest lattice.
        rest: Grid,
    },
    /// Free-form deformation on a frame; the keys are control lattices of (l+1) x (m+1).
    Ffd {
        /// The frame (origin, S, T).
        frame: Frame,
        /// Degree along S.
        l: usize,
        /// Degree along T.
        m: usize,
    },
    /// Polyline deformation (bending along a spine); the keys are moved spines.
    Bend {
        /// The spine at rest.
        rest: Vec<Point>,
    },
    /// A rubber sheet (ARAP) over the object's body; the keys are handle positions.
    Rubber {
        /// The body mesh, in the object's own coordinates.
        mesh: Arc<warpmorph_core::physics::BodyMesh>,
        /// Its factored sheet.
        sheet: Arc<warpmorph_core::physics::Rubber>,
    },
    /// Mass-spring dynamics (XPBD) of the object's body from a frame on; no keys.
    Simulate {
        /// The body mesh, in the object's own coordinates.
        mesh: Arc<warpmorph_core::physics::BodyMesh>,
        /// The run: states computed in frame order, shared by the frames drawn.
        run: Arc<warpmorph_core::physics::SimRun>,
        /// The frame it starts at (at rest until then).
        from: f64,
    },
    /// Picking and pulling; the keys are the seed's displacement (one point).
    Pull {
        /// The pick.
        at: Point,
        /// Range (rings of the outline or mesh).
        range: f64,
        /// Falloff power.
        power: f64,
    },
}

impl DeformKind {
    /// Its name in scripts.
    pub fn name(&self) -> &'static str {
        match self {
            DeformKind::Lattice { .. } => "lattice",
            DeformKind::Ffd { .. } => "ffd",
            DeformKind::Bend { .. } => "bend",
            DeformKind::Pull { .. } => "pull",
            DeformKind::Rubber { .. } => "rubber",
            DeformKind::Simulate { .. } => "simulate",
        }
    }
}

/// A deformer bound to an object, with keys of its own.
#[derive(Clone, Debug)]
pub struct SceneDeformer {
    /// Its name.
    pub name: String,
    /// The object it deforms (in the object's own coordinates, before its transform).
    pub object: usize,
    /// What it is.
    pub kind: DeformKind,
    /// The point sets its keys name; set 0 is held with no keys.
    pub basis: Vec<Arc<Vec<Point>>>,
    /// The file (or words) each set comes from, for the graph.
    pub files: Vec<String>,
    /// The keys, as weights over the basis.
    pub blend: Blend,
    /// Where it is defined.
    pub place: Place,
    /// Where it is defined, as `file:line` (for the graph and errors; may be empty).
    pub line: String,
}

impl SceneDeformer {
    /// The point set held at `frame`.
    pub fn points_at(&self, frame: f64) -> Vec<Point> {
        let w = self.blend.weights(frame, self.basis.len());
        let n = self.basis[0].len();
        (0..n)
            .map(|i| {
                let (mut x, mut y) = (0.0, 0.0);
                for (b, &wj) in self.basis.iter().zip(&w) {
                    if wj != 0.0 {
                        x += wj * b[i].x;
                        y += wj * b[i].y;
                    }
                }
                Point::new(x, y)
            })
            .collect()
    }

    /// The deformer holding `points` (a set of the basis, or a blend of them).
    pub fn map_of(&self, points: Vec<Point>) -> Result<Box<dyn Deformer>, String> {
        Ok(match &self.kind {
            DeformKind::Lattice { rest } => {
                let moved =
                    Grid::new(rest.cols(), rest.rows(), points).map_err(|e| e.to_string())?;
                Box::new(Lattice::new(rest.clone(), moved).map_err(|e| e.to_string())?)
            }
            DeformKind::Ffd { frame, l, m } => {
                Box::new(Ffd::new(*frame, *l, *m, points).map_err(|e| e.to_string())?)
            }
            DeformKind::Bend { rest } => {
                Box::new(PolylineDeform::new(rest.clone(), points).map_err(|e| e.to_string())?)
            }
            DeformKind::Rubber { mesh, sheet } => {
                let moved = if points == self.basis[0][..] {
                    mesh.points.clone()
                } else {
                    sheet.solve(&points).points
                };
                Box::new(
                    warpmorph_core::physics::Carry::new(
                        mesh.points.clone(),
                        moved,
                        mesh.triangles.clone(),
                    )
                    .map_err(|e| e.to_string())?,
                )
            }
            DeformKind::Simulate { mesh, .. } => Box::new(
                warpmorph_core::physics::Carry::new(
                    mesh.points.clone(),
                    points,
                    mesh.triangles.clone(),
                )
                .map_err(|e| e.to_string())?,
            ),
            DeformKind::Pull { at, range, power } => {
                let by = Vec2::new(points[0].x, points[0].y);
                Box::new(Pull::new(*at, by, *range, *power, false).map_err(|e| e.to_string())?)
            }
        })
    }

    /// The deformer at `frame`.
    pub fn map_at(&self, frame: f64) -> Result<Box<dyn Deformer>, String> {
        if let DeformKind::Simulate { run, from, .. } = &self.kind {
            let k = (frame - from).round().max(0.0) as usize;
            let x = run.positions(k).map_err(|e| e.to_string())?;
            return self.map_of(x.to_vec());
        }
        self.map_of(self.points_at(frame))
    }

    /// Whether it changes from frame to frame.
    pub fn varies(&self) -> bool {
        self.blend.varies() || matches!(self.kind, DeformKind::Simulate { .. })
    }
}

/// Key shapes of a shape object: in-betweened by the tween machinery (correspondence, holes,
/// curves), the ease given on a key governing the segment that follows it.
#[derive(Clone, Debug)]
pub struct ShapeKeys {
    /// The key frames, increasing.
    pub frames: Vec<f64>,
    /// The files, in frame order, for the graph.
    pub files: Vec<String>,
    first: Vec<Shape>,
    tween: Option<Tween>,
}

/// One `key` line: its frame, drawing, ease, file name and place.
pub type KeyEvent = (f64, Arc<Drawing>, Ease, String, Place);

impl ShapeKeys {
    /// The keys of one object; two at one frame are refused, naming both lines.
    pub fn new(mut keys: Vec<KeyEvent>) -> Result<ShapeKeys, SceneError> {
        keys.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then((a.4 .0, a.4 .1.start).cmp(&(b.4 .0, b.4 .1.start)))
        });
        for w in keys.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(SceneError::at(
                    w[1].4 .0,
                    w[1].4 .1.clone(),
                    format!(
                        "a second key shape at frame {}",
                        warpmorph_core::fmt::Num(w[1].0)
                    ),
                )
                .label("two keys at one frame")
                .also(w[0].4 .0, w[0].4 .1.clone(), "the other one"));
            }
        }
        let frames: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let files = keys.iter().map(|k| k.3.clone()).collect();
        let first = keys[0].1.shapes.clone();
        let tween = if keys.len() >= 2 {
            let (f0, f1) = (frames[0], frames[frames.len() - 1]);
            let mut times: Vec<f64> = frames.iter().map(|f| (f - f0) / (f1 - f0)).collect();
            let last = times.len() - 1;
            (times[0], times[last]) = (0.0, 1.0);
            let eases = keys[..last].iter().map(|k| k.2).collect();
            let drawings = keys.iter().map(|k| (*k.1).clone()).collect();
            Some(
                Tween::new(drawings, times, eases, MatchOptions::default()).map_err(|e| {
                    SceneError::at(keys[0].4 .0, keys[0].4 .1.clone(), e.to_string())
                })?,
            )
        } else {
            None
        };
        Ok(ShapeKeys {
            frames,
            files,
            first,
            tween,
        })
    }

    /// The shapes at `frame`: the first key before it, the last after it.
    pub fn at(&self, frame: f64) -> Vec<Shape> {
        match &self.tween {
            None => self.first.clone(),
            Some(t) => {
                let (f0, f1) = (self.frames[0], self.frames[self.frames.len() - 1]);
                t.at(((frame - f0) / (f1 - f0)).clamp(0.0, 1.0)).shapes
            }
        }
    }

    /// Whether the shapes change from frame to frame.
    pub fn varies(&self) -> bool {
        self.tween.is_some()
    }
}

/// A morph of an image object into another image over a span of frames.
#[derive(Clone)]
pub struct MorphStep {
    /// First frame (the image as it was).
    pub a: f64,
    /// Last frame (the target image, byte for byte).
    pub b: f64,
    /// The morph.
    pub morph: Arc<Morph>,
    /// The target image.
    pub end: Arc<RgbaImage>,
    /// The target's file, for the graph.
    pub file: String,
    /// Where it is written.
    pub place: Place,
    /// Where it is written, as `file:line` (for the graph; may be empty).
    pub line: String,
}

impl std::fmt::Debug for MorphStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MorphStep")
            .field("a", &self.a)
            .field("b", &self.b)
            .field("file", &self.file)
            .finish()
    }
}

/// The pixels of an image object at `frame`, through its morphs (in frame order, none
/// overlapping): the image before the first, each morph's target after it.
pub fn morphed(
    defined: &Arc<RgbaImage>,
    morphs: &[MorphStep],
    frame: f64,
) -> Result<Arc<RgbaImage>, warpmorph_core::map::MapError> {
    let mut now = defined.clone();
    for m in morphs {
        if frame <= m.a {
            break;
        }
        if frame >= m.b {
            now = m.end.clone();
            continue;
        }
        return Ok(Arc::new(m.morph.at((frame - m.a) / (m.b - m.a))?));
    }
    Ok(now)
}
