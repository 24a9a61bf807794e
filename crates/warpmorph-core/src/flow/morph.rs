//! The morph by optical flow: no points, each side carried by its dense flow.

use super::Flow;
use crate::geom::Point;
use crate::map::{ImageMesh, MapError, Plan};
use crate::morph::{MorphGeometry, Need};
use crate::raster::{Drawing, PairPlan, Source};
use image::RgbaImage;
use std::borrow::Cow;

/// Dense optical flow both ways as a morph geometry: A is carried forward by t·F(A→B) and B
/// back by (1 - t)·F(B→A), each by a fine mesh over its image, and where only one side sees a
/// pixel (forward-backward consistency) that side is favoured.
pub struct FlowMorph {
    forward: Flow,
    backward: Flow,
    /// Per pixel of A, whether its flow is consistent with the way back (else occluded), as a
    /// picture: opaque white where seen, opaque black where not.
    seen_a: Source<'static>,
    /// Per pixel of B, the same.
    seen_b: Source<'static>,
    /// The share of pixels of A and B whose flow fails the consistency check.
    inconsistent: f64,
    /// Node spacing of the carrying meshes, pixels.
    step: usize,
}

impl FlowMorph {
    /// The morph of two flows (A to B and back, of one size), carried by meshes with nodes
    /// `step` pixels apart (at least 1).
    ///
    /// ```
    /// use warpmorph_core::flow::{Flow, FlowMorph};
    /// let still = Flow::zero(8, 8);
    /// let fm = FlowMorph::new(still.clone(), still, 2).unwrap();
    /// assert_eq!(fm.inconsistent(), 0.0);
    /// assert!(FlowMorph::new(Flow::zero(4, 4), Flow::zero(8, 8), 2).is_err());
    /// ```
    pub fn new(forward: Flow, backward: Flow, step: usize) -> Result<FlowMorph, super::FlowError> {
        if (forward.w, forward.h) != (backward.w, backward.h) {
            return Err(super::FlowError::Sizes {
                a: (forward.w as u32, forward.h as u32),
                b: (backward.w as u32, backward.h as u32),
            });
        }
        let seen_a = forward.consistent(&backward);
        let seen_b = backward.consistent(&forward);
        let bad = seen_a.iter().chain(&seen_b).filter(|s| !**s).count();
        let inconsistent = bad as f64 / (seen_a.len() + seen_b.len()).max(1) as f64;
        let (w, h) = (forward.w as u32, forward.h as u32);
        Ok(FlowMorph {
            seen_a: Source::owned(seen_picture(&seen_a, w, h)),
            seen_b: Source::owned(seen_picture(&seen_b, w, h)),
            forward,
            backward,
            inconsistent,
            step: step.max(1),
        })
    }

    /// The share of pixels of A and of B whose flow fails the consistency check.
    pub fn inconsistent(&self) -> f64 {
        self.inconsistent
    }

    /// The plan that carries the image of `flow` by `k`·flow: a mesh over it whose nodes are
    /// the source positions, moved to the destination.
    fn carried(&self, flow: &Flow, k: f64) -> Plan {
        let mesh = ImageMesh::new(flow.w, flow.h, self.step);
        let dst = mesh
            .points
            .iter()
            .map(|p| {
                let (u, v) = flow.sample(p.x as f32, p.y as f32);
                Point::new(p.x + k * u as f64, p.y + k * v as f64)
            })
            .collect();
        Plan {
            dst,
            src: mesh.points,
            triangles: mesh.triangles,
            lattice: None,
        }
    }
}

/// A picture of which pixels are seen: opaque white where seen, opaque black where not.
fn seen_picture(seen: &[bool], w: u32, h: u32) -> RgbaImage {
    let mut img = RgbaImage::new(w, h);
    for (p, s) in img.pixels_mut().zip(seen) {
        let v = if *s { 255 } else { 0 };
        *p = image::Rgba([v, v, v, 255]);
    }
    img
}

impl MorphGeometry for FlowMorph {
    fn kind(&self) -> &'static str {
        "flow"
    }

    fn plan(&self, t: f64, _size: (u32, u32), need: Need) -> Result<PairPlan<'_>, MapError> {
        let a = need
            .a
            .then(|| Drawing::Plan(Cow::Owned(self.carried(&self.forward, t))));
        let b = need
            .b
            .then(|| Drawing::Plan(Cow::Owned(self.carried(&self.backward, 1.0 - t))));
        Ok(PairPlan::Apart {
            a,
            b,
            seen: Some([&self.seen_a, &self.seen_b]),
        })
    }
}
