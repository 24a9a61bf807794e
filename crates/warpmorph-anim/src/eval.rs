//! A scene at one frame: every property's value (keys, eases, paths, drives) and every
//! object's world map. A pure function of the frame number: nothing is carried between frames.

use super::expr::{Context, RefProp};
use super::scene::{local_map, Prop, Scene};
use super::track::Value;
use std::cell::RefCell;
use std::collections::HashMap;
use warpmorph_core::geom::Affine;

/// The scene at one frame.
pub struct FrameEval<'a> {
    scene: &'a Scene,
    frame: f64,
    memo: RefCell<HashMap<(usize, Prop), Value>>,
    worlds: RefCell<HashMap<usize, Affine>>,
}

impl<'a> FrameEval<'a> {
    /// The scene at `frame`.
    pub fn new(scene: &'a Scene, frame: usize) -> FrameEval<'a> {
        FrameEval {
            scene,
            frame: frame as f64,
            memo: RefCell::new(HashMap::new()),
            worlds: RefCell::new(HashMap::new()),
        }
    }

    /// The frame.
    pub fn frame(&self) -> f64 {
        self.frame
    }

    /// The value of `prop` of object `id` (a drive's value where one covers the frame; its
    /// non-finite results fall back to the keyed value).
    pub fn value(&self, id: usize, prop: Prop) -> Value {
        if let Some(v) = self.memo.borrow().get(&(id, prop)) {
            return *v;
        }
        let track = self.scene.objects[id].track(prop);
        let keyed = track.at(self.frame);
        let v = match track.drive_at(self.frame) {
            Some(exprs) => {
                let mut v = keyed;
                for (k, e) in exprs.iter().enumerate().take(track.dim) {
                    if let Some(x) = e.eval(self).filter(|x| x.is_finite()) {
                        v[k] = x;
                    }
                }
                v
            }
            None => keyed,
        };
        self.memo.borrow_mut().insert((id, prop), v);
        v
    }

    /// The object's own map (in its parent's coordinates).
    pub fn local(&self, id: usize) -> Affine {
        let o = &self.scene.objects[id];
        let pos = self.value(id, Prop::Position);
        let turn = o.track(Prop::Position).orient_turn(self.frame).to_degrees();
        let rot = self.value(id, Prop::Rotation)[0] + turn;
        let sc = self.value(id, Prop::Scale);
        local_map(o.pivot, [pos[0], pos[1]], rot, [sc[0], sc[1]])
    }

    /// The object's map to the canvas: its parents' maps after its own.
    pub fn world(&self, id: usize) -> Affine {
        if let Some(w) = self.worlds.borrow().get(&id) {
            return *w;
        }
        let local = self.local(id);
        let w = match self.scene.objects[id].parent {
            Some(p) => local.then(&self.world(p)),
            None => local,
        };
        self.worlds.borrow_mut().insert(id, w);
        w
    }

    /// The object's opacity, in 0..1.
    pub fn opacity(&self, id: usize) -> f32 {
        self.value(id, Prop::Opacity)[0].clamp(0.0, 1.0) as f32
    }
}

impl Context for FrameEval<'_> {
    fn frame(&self) -> Option<f64> {
        Some(self.frame)
    }

    fn t(&self) -> Option<f64> {
        let n = self.scene.frames;
        Some(if n > 1 {
            self.frame / (n - 1) as f64
        } else {
            0.0
        })
    }

    fn property(&self, id: usize, prop: RefProp) -> f64 {
        let v = self.value(id, super::graph::prop_of(prop));
        match prop {
            RefProp::Y => v[1],
            _ => v[0],
        }
    }
}
