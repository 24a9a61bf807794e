//! The commands that bind the library's operations to objects: `key` (key shapes, the tween
//! machinery) and `morph` (an image into another, the morph machinery); the deformers are in
//! [`super::deformers`] and the bodies of rubber sheets and simulations in [`super::bodies`].
//! Files are read and checked as the lines are met; keys are put in frame order once the whole
//! script is read.

use super::{closest, p_file, Cx, Parser, SceneError};
use crate::content::{KeyEvent, MorphStep, ShapeKeys};
use crate::scene::Kind;
use crate::track::Place;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use warpmorph_core::ease::Ease;
use warpmorph_core::method::Method;
use warpmorph_core::morph::MorphSettings;
use warpmorph_io::inputs::{Correspond, MorphFiles, Resize};
use warpmorph_vector::{Drawing, Shape};

/// One `morph` line, kept until the script is read (morphs chain in frame order).
#[derive(Clone, Debug)]
pub(super) struct MorphLine {
    a: f64,
    b: f64,
    target: PathBuf,
    target_rel: String,
    correspond: Correspond,
    method: Option<Method>,
    warp_ease: Ease,
    dissolve_ease: Ease,
    resize: Resize,
    place: Place,
}

impl Cx {
    /// `file:line` of a place.
    pub(super) fn line_of(&self, place: &Place) -> String {
        let (l, _) = self.sources.line_col(place.0, place.1.start);
        format!("{}:{l}", self.sources.name(place.0))
    }

    /// The shapes of an SVG file (decoded once per path), its layers flattened; what it
    /// holds that is not drawn becomes a warning.
    pub(super) fn svg_shapes(
        &mut self,
        file: usize,
        rel: &str,
        at: Range<usize>,
    ) -> Result<Vec<Shape>, SceneError> {
        let path = self.dirs[file].join(rel);
        let d = match self.svgs.get(&path) {
            Some(d) => d.clone(),
            None => {
                let d = Arc::new(
                    warpmorph_vector::svg::read_svg(&path)
                        .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?,
                );
                self.svgs.insert(path.clone(), d.clone());
                d
            }
        };
        for u in &d.unsupported {
            let w = format!("{}: {u}", warpmorph_core::fmt::display_name(&path));
            if !self.warnings.contains(&w) {
                self.warnings.push(w);
            }
        }
        let mut shapes = d.shapes.clone();
        for s in &mut shapes {
            s.layer = None;
        }
        if shapes.is_empty() {
            return Err(SceneError::at(file, at, format!("'{rel}' draws nothing")));
        }
        Ok(shapes)
    }

    /// An object of the kind `want` ("shape", "image"), else an error naming what it is.
    pub(super) fn object_of(
        &mut self,
        p: &mut Parser,
        want: &str,
        what: &str,
    ) -> Result<usize, SceneError> {
        let at = p.here();
        let id = self.object(p)?;
        let o = &self.scene.objects[id];
        let is = match o.kind {
            Kind::Shapes(_) => "a shape",
            Kind::Image { .. } => "an image",
            Kind::Group => "a group",
        };
        let ok = match want {
            "shape" => matches!(o.kind, Kind::Shapes(_)),
            "image" => matches!(o.kind, Kind::Image { .. }),
            _ => !matches!(o.kind, Kind::Group),
        };
        if !ok {
            return Err(SceneError::at(
                p_file(p),
                at,
                format!("{what}, and '{}' is {is}", o.name),
            ));
        }
        Ok(id)
    }

    /// `key NAME "k.svg" at frame N [ease E]`.
    pub(super) fn key(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let id = self.object_of(p, "shape", "key shapes belong to shape objects")?;
        let (rel, at) = self.string(p)?;
        let shapes = self.svg_shapes(place.0, &rel, at.clone())?;
        self.expect_word(p, "at")?;
        let frame = self.frame(p)?;
        let ease_at = p.here();
        let ease = self.optional_ease(p)?;
        if ease == Ease::Spline {
            return Err(SceneError::at(
                place.0,
                ease_at.start..p.here().start.max(ease_at.end),
                "spline eases run through number keys; key shapes take the other eases",
            ));
        }
        self.end(p)?;
        let (w, h) = (self.scene.width as f32, self.scene.height as f32);
        let event: KeyEvent = (
            frame,
            Arc::new(Drawing::new(w, h, shapes)),
            ease,
            rel,
            place,
        );
        self.key_events.entry(id).or_default().push(event);
        Ok(())
    }

    /// `morph NAME to "b.png" points "a.txt" "b.txt" from frame A to frame B [method M]
    /// [warp-ease E] [dissolve-ease E] [resize stretch|fit|fill]` (or `grids "a" "b"`, or `lines "a" "b"`).
    pub(super) fn morph(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let file = place.0;
        let id = self.object_of(p, "image", "morphs belong to image objects")?;
        self.expect_word(p, "to")?;
        let (target_rel, _) = self.string(p)?;
        let kind = if self.maybe_word(p, "grids") {
            "grids"
        } else if self.maybe_word(p, "lines") {
            "lines"
        } else {
            self.expect_word(p, "points")?;
            "points"
        };
        let (a_rel, _) = self.string(p)?;
        let (b_rel, _) = self.string(p)?;
        let dir = self.dirs[file].clone();
        let (ca, cb) = (dir.join(a_rel), dir.join(b_rel));
        let correspond = match kind {
            "grids" => Correspond::Grids { a: ca, b: cb },
            "lines" => Correspond::Lines { a: ca, b: cb },
            _ => Correspond::Points { a: ca, b: cb },
        };
        let (a, b) = self.frames_from_to(p)?;
        let (mut method, mut warp_ease, mut dissolve_ease, mut resize) =
            (None, Ease::Linear, Ease::Linear, Resize::No);
        loop {
            if self.maybe_word(p, "method") {
                let (m, at) = self.plain_word(p, "a method")?;
                method = Some(Method::parse(&m).ok_or_else(|| {
                    let e = SceneError::at(file, at, format!("unknown method '{m}'"));
                    match closest(&m, Method::NAMES.into_iter()) {
                        Some(c) => e.label(format!("did you mean '{c}'?")),
                        None => e.label(format!("expected {}", Method::NAMES.join(", "))),
                    }
                })?);
            } else if self.maybe_word(p, "warp-ease") {
                warp_ease = self.ease(p)?;
            } else if self.maybe_word(p, "dissolve-ease") {
                dissolve_ease = self.ease(p)?;
            } else if self.maybe_word(p, "resize") {
                let (r, at) = self.plain_word(p, "stretch, fit or fill")?;
                resize = match r.as_str() {
                    "stretch" => Resize::Stretch,
                    "fit" => Resize::Fit,
                    "fill" => Resize::Fill,
                    _ => {
                        return Err(SceneError::at(
                            file,
                            at,
                            format!("unknown resize '{r}': expected stretch, fit or fill"),
                        ))
                    }
                };
            } else {
                break;
            }
        }
        self.end(p)?;
        for e in [warp_ease, dissolve_ease] {
            if e == Ease::Spline {
                return Err(SceneError::at(
                    file,
                    place.1.clone(),
                    "spline eases run through number keys; a morph takes the other eases",
                ));
            }
        }
        self.morph_lines.entry(id).or_default().push(MorphLine {
            a,
            b,
            target: dir.join(&target_rel),
            target_rel,
            correspond,
            method,
            warp_ease,
            dissolve_ease,
            resize,
            place,
        });
        Ok(())
    }

    /// Key shapes in-betweened, morphs chained in frame order, and every deformer's key sets
    /// tried on its object's content: run once the whole script is read.
    pub(super) fn finish_nodes(&mut self) -> Result<(), SceneError> {
        for (id, keys) in std::mem::take(&mut self.key_events) {
            self.scene.objects[id].keys = Some(Arc::new(ShapeKeys::new(keys)?));
        }
        for (id, mut lines) in std::mem::take(&mut self.morph_lines) {
            lines.sort_by(|x, y| {
                x.a.total_cmp(&y.a)
                    .then((x.place.0, x.place.1.start).cmp(&(y.place.0, y.place.1.start)))
            });
            let mut steps: Vec<MorphStep> = Vec::new();
            let mut from = self.image_paths[&id].clone();
            let size = match &self.scene.objects[id].kind {
                Kind::Image { pixels, .. } => pixels.dimensions(),
                _ => unreachable!("morphs are checked to be of images"),
            };
            for (k, m) in lines.iter().enumerate() {
                let at = |msg: String| SceneError::at(m.place.0, m.place.1.clone(), msg);
                if m.b <= m.a {
                    return Err(at(format!(
                        "this morph ends (frame {}) at or before it starts (frame {})",
                        m.b, m.a
                    )));
                }
                if k > 0 && m.a < lines[k - 1].b {
                    let o = &lines[k - 1].place;
                    return Err(at("this morph overlaps another morph of the image".into())
                        .label("overlaps")
                        .also(o.0, o.1.clone(), "the other one"));
                }
                let files = MorphFiles {
                    a: from.clone(),
                    b: m.target.clone(),
                    correspond: m.correspond.clone(),
                    method: m.method,
                    options: Default::default(),
                    border: true,
                    resize: m.resize,
                    settings: MorphSettings {
                        warp_ease: m.warp_ease,
                        dissolve_ease: m.dissolve_ease,
                        ..MorphSettings::default()
                    },
                    max_pixels: warpmorph_core::limits::DEFAULT_MAX_PIXELS,
                };
                let report = warpmorph_core::report::Collect::default();
                let (morph, _) = files.load(&report).map_err(|e| at(e.to_string()))?;
                for w in report.0.into_inner().unwrap_or_default() {
                    self.warnings.push(format!("{}: {w}", m.target_rel));
                }
                if morph.size() != size {
                    return Err(at(format!(
                        "this morph starts from {} ({}x{}), and the image is {}x{}: chained morphs need images of one size",
                        warpmorph_core::fmt::display_name(&from),
                        morph.size().0,
                        morph.size().1,
                        size.0,
                        size.1
                    )));
                }
                let end = Arc::new(morph.target().clone());
                steps.push(MorphStep {
                    a: m.a,
                    b: m.b,
                    morph: Arc::new(morph),
                    end,
                    file: m.target_rel.clone(),
                    line: self.line_of(&m.place),
                    place: m.place.clone(),
                });
                from = m.target.clone();
            }
            self.scene.objects[id].morphs = steps;
        }
        self.try_deformers()
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error};

    #[test]
    fn keys_and_morphs_bind_to_their_objects() {
        let c = compiled(
            "canvas 512 512\nframes 10\nshape m \"mouth-smile.svg\"\nkey m \"mouth-o.svg\" at frame 5\n\
             image p \"../astronaut.png\"\nmorph p to \"../cat.png\" points \"../astronaut.txt\" \"../cat.txt\" from frame 2 to frame 8\n",
        );
        let m = &c.scene.objects[c.scene.find("m").unwrap()];
        assert!(m.keys.is_some());
        let p = &c.scene.objects[c.scene.find("p").unwrap()];
        assert_eq!(p.morphs.len(), 1);
        let e = error("canvas 8 8\nshape s rect 0 0 1 1 fill #000000\nmorph s to \"../cat.png\" points \"a\" \"b\" from frame 0 to frame 1\n");
        assert!(e.contains("t.wm:3"), "{e}");
    }
}
