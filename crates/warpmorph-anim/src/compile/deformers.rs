//! The deformers bound to objects: `lattice`, `ffd`, `bend`, `pull`, `rubber` and `simulate`,
//! with their `set` and `change` keys; every key set is tried on its object's content once the
//! script is read.

use super::*;
use crate::content::{DeformKind, SceneDeformer};
use warpmorph_core::deform::Frame;
use warpmorph_core::geom::Vec2;
use warpmorph_core::map::Map;
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::records::points::PointFile;
use warpmorph_io::ReadRecord;

/// The deformer words of `set` and `change`.
pub(super) const DEFORMER_KEYS: [&str; 4] = ["lattice", "ffd", "bend", "rubber"];

impl Cx {
    /// `lattice|ffd|bend|pull|rubber|simulate NAME on OBJECT …`: a deformer of the object, its
    /// rest key set read here (each kind's words by its own reader below).
    pub(super) fn deformer(
        &mut self,
        cmd: &str,
        p: &mut Parser,
        place: Place,
    ) -> Result<(), SceneError> {
        let name = self.name(p)?;
        self.expect_word(p, "on")?;
        let object = self.object_of(p, "content", "deformers act on shapes and images")?;
        let file = place.0;
        let mut pull_keys = None;
        let (kind, set, what) = match cmd {
            "lattice" | "bend" => self.rest_file(cmd, p, file)?,
            "rubber" => self.rubber_words(object, p, file)?,
            "simulate" => {
                let (kind, rest) = self.simulation(object, p, file)?;
                (kind, rest, "rest".to_string())
            }
            "ffd" => self.ffd_words(p, file)?,
            _ => {
                let (kind, keys) = self.pull_words(p, file)?;
                pull_keys = Some(keys);
                (kind, vec![Point::new(0.0, 0.0)], "rest".to_string())
            }
        };
        self.end(p)?;
        let mut d = SceneDeformer {
            name: self.full_name(&name),
            object,
            kind,
            basis: vec![Arc::new(set)],
            files: vec![what],
            blend: Default::default(),
            line: self.line_of(&place),
            place: place.clone(),
        };
        if let Some((by, a, b, ease)) = pull_keys {
            d.basis.push(Arc::new(vec![by]));
            d.files.push(format!(
                "by {} {}",
                warpmorph_core::fmt::Num(by.x),
                warpmorph_core::fmt::Num(by.y)
            ));
            d.blend.change(1, a, b, ease, place.clone());
            self.set_places
                .push((self.scene.deformers.len(), 1, place.clone()));
        }
        self.set_places.push((self.scene.deformers.len(), 0, place));
        self.scene.add_deformer(d)?;
        Ok(())
    }

    /// `rest "FILE"` of a lattice (a grid file) or a bend (a point file: the spine).
    fn rest_file(
        &mut self,
        cmd: &str,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, Vec<Point>, String), SceneError> {
        self.expect_word(p, "rest")?;
        let (rel, at) = self.string(p)?;
        let path = self.dirs[file].join(&rel);
        let err = |e: String| SceneError::at(file, at.clone(), e);
        if cmd == "lattice" {
            let g = GridFile::read(&path).map_err(|e| err(e.to_string()))?;
            let pts = g.grid.points().to_vec();
            Ok((DeformKind::Lattice { rest: g.grid }, pts, rel))
        } else {
            let f = PointFile::read(&path).map_err(|e| err(e.to_string()))?;
            let pts = f.points.clone();
            Ok((DeformKind::Bend { rest: f.points }, pts, rel))
        }
    }

    /// `handles "FILE" [mesh-size PX]` of a rubber sheet.
    fn rubber_words(
        &mut self,
        object: usize,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, Vec<Point>, String), SceneError> {
        self.expect_word(p, "handles")?;
        let (rel, at) = self.string(p)?;
        let f = PointFile::read(&self.dirs[file].join(&rel))
            .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?;
        let size = if self.maybe_word(p, "mesh-size") {
            let s_at = p.here();
            let s = self.num(p)?;
            if s <= 0.0 {
                return Err(SceneError::at(file, s_at, "a mesh size is positive"));
            }
            Some(s)
        } else {
            None
        };
        let kind = self.rubber_sheet(object, &f.points, size).map_err(|e| {
            SceneError::at(
                file,
                at.clone(),
                format!("the rubber sheet of '{rel}': {e}"),
            )
        })?;
        Ok((kind, f.points, rel))
    }

    /// `frame X0,Y0,SX,SY,TX,TY grid "FILE"` of an FFD.
    fn ffd_words(
        &mut self,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, Vec<Point>, String), SceneError> {
        self.expect_word(p, "frame")?;
        let at = p.here();
        let mut v = [0.0; 6];
        for (k, x) in v.iter_mut().enumerate() {
            if k > 0 {
                p.expect_op(',')?;
            }
            *x = self.num(p)?;
        }
        let frame = Frame::new(
            Point::new(v[0], v[1]),
            Vec2::new(v[2], v[3]),
            Vec2::new(v[4], v[5]),
        )
        .map_err(|e| SceneError::at(file, at.start..p.here().start.max(at.end), e.to_string()))?;
        self.expect_word(p, "grid")?;
        let (rel, at) = self.string(p)?;
        let g = GridFile::read(&self.dirs[file].join(&rel))
            .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?;
        let kind = DeformKind::Ffd {
            frame,
            l: g.grid.cols() - 1,
            m: g.grid.rows() - 1,
        };
        Ok((kind, g.grid.into_points(), rel))
    }

    /// `at X Y by DX DY range R power K from frame A to frame B [ease E]` of a pull: the pull and
    /// its one key (the displacement, changed from A to B).
    #[allow(clippy::type_complexity)]
    fn pull_words(
        &mut self,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, (Point, f64, f64, Ease)), SceneError> {
        self.expect_word(p, "at")?;
        let at = self.point(p)?;
        self.expect_word(p, "by")?;
        let by = self.point(p)?;
        self.expect_word(p, "range")?;
        let range_at = p.here();
        let range = self.num(p)?;
        self.expect_word(p, "power")?;
        let power_at = p.here();
        let power = self.num(p)?;
        if range <= 0.0 {
            return Err(SceneError::at(file, range_at, "a pull's range is positive"));
        }
        if power <= 0.0 {
            return Err(SceneError::at(file, power_at, "a pull's power is positive"));
        }
        let (a, b) = self.frames_from_to(p)?;
        let ease = self.optional_ease(p)?;
        Ok((DeformKind::Pull { at, range, power }, (by, a, b, ease)))
    }

    /// A deformer by name (the word before it names its kind).
    pub(super) fn deformer_named(
        &mut self,
        p: &mut Parser,
        kind: &str,
    ) -> Result<usize, SceneError> {
        let at = p.here();
        let name = self.name(p)?;
        let found = self
            .prefixes
            .iter()
            .rev()
            .find_map(|pre| self.scene.find_deformer(&format!("{pre}::{name}")))
            .or_else(|| self.scene.find_deformer(&name));
        let Some(d) = found else {
            let e = SceneError::at(p_file(p), at, format!("unknown deformer '{name}'"));
            return Err(
                match closest(&name, self.scene.deformers.iter().map(|d| d.name.as_str())) {
                    Some(c) => e.label(format!("did you mean '{c}'?")),
                    None => {
                        e.label("deformers are defined (lattice, ffd, bend) before they are keyed")
                    }
                },
            );
        };
        let is = self.scene.deformers[d].kind.name();
        if is != kind {
            return Err(SceneError::at(
                p_file(p),
                at,
                format!(
                    "'{name}' is a {is}, not a{} {kind}",
                    if kind == "ffd" { "n" } else { "" }
                ),
            ));
        }
        Ok(d)
    }

    /// The point set of a deformer key file, checked against the deformer's first set.
    pub(super) fn deformer_set(
        &mut self,
        d: usize,
        p: &mut Parser,
    ) -> Result<(usize, Place), SceneError> {
        let file = p_file(p);
        let (rel, at) = self.string(p)?;
        let path = self.dirs[file].join(&rel);
        let place: Place = (file, at.clone());
        if let Some(&j) = self.deformer_files.get(&(d, path.clone())) {
            return Ok((j, place));
        }
        let def = &self.scene.deformers[d];
        let err = |m: String| SceneError::at(file, at.clone(), m);
        let pts = match &def.kind {
            DeformKind::Lattice { rest } => {
                let g = GridFile::read(&path).map_err(|e| err(e.to_string()))?;
                if (g.grid.cols(), g.grid.rows()) != (rest.cols(), rest.rows()) {
                    return Err(err(format!(
                        "'{rel}' is a {}x{} grid and the lattice '{}' rests on {}x{}",
                        g.grid.cols(),
                        g.grid.rows(),
                        def.name,
                        rest.cols(),
                        rest.rows()
                    )));
                }
                g.grid.into_points()
            }
            DeformKind::Ffd { l, m, .. } => {
                let g = GridFile::read(&path).map_err(|e| err(e.to_string()))?;
                if (g.grid.cols(), g.grid.rows()) != (l + 1, m + 1) {
                    return Err(err(format!(
                        "'{rel}' is a {}x{} grid and the FFD '{}' has {}x{} control points",
                        g.grid.cols(),
                        g.grid.rows(),
                        def.name,
                        l + 1,
                        m + 1
                    )));
                }
                g.grid.into_points()
            }
            DeformKind::Bend { rest } => {
                let f = PointFile::read(&path).map_err(|e| err(e.to_string()))?;
                if f.points.len() != rest.len() {
                    return Err(err(format!(
                        "'{rel}' holds {} points and the spine of '{}' {}",
                        f.points.len(),
                        def.name,
                        rest.len()
                    )));
                }
                f.points
            }
            DeformKind::Rubber { .. } => {
                let f = PointFile::read(&path).map_err(|e| err(e.to_string()))?;
                if f.points.len() != def.basis[0].len() {
                    return Err(err(format!(
                        "'{rel}' holds {} handles and the rubber sheet '{}' {}",
                        f.points.len(),
                        def.name,
                        def.basis[0].len()
                    )));
                }
                f.points
            }
            DeformKind::Pull { .. } | DeformKind::Simulate { .. } => {
                return Err(err(format!(
                    "'{}' is a {}: it is not keyed with files",
                    def.name,
                    def.kind.name()
                )))
            }
        };
        let def = &mut self.scene.deformers[d];
        def.basis.push(Arc::new(pts));
        def.files.push(rel);
        let j = def.basis.len() - 1;
        self.deformer_files.insert((d, path), j);
        self.set_places.push((d, j, place.clone()));
        Ok((j, place))
    }

    /// `set lattice|ffd|bend L "file" at frame N [ease E]`, or with `change`: `change
    /// lattice|ffd|bend L to "file" from frame A to frame B [ease E]`.
    pub(super) fn deformer_key(
        &mut self,
        p: &mut Parser,
        place: Place,
        change: bool,
    ) -> Result<(), SceneError> {
        let (kind, _) = self.plain_word(p, "lattice, ffd, bend or rubber")?;
        let d = self.deformer_named(p, &kind)?;
        if change {
            self.expect_word(p, "to")?;
        }
        let (j, _) = self.deformer_set(d, p)?;
        if change {
            let (a, b) = self.frames_from_to(p)?;
            let ease = self.optional_ease(p)?;
            self.end(p)?;
            self.scene.deformers[d].blend.change(j, a, b, ease, place);
        } else {
            self.expect_word(p, "at")?;
            let frame = self.frame(p)?;
            let ease = self.optional_ease(p)?;
            self.end(p)?;
            self.scene.deformers[d].blend.set(j, frame, ease, place);
        }
        Ok(())
    }

    /// Every key set of every deformer moves its object's content (a lattice that does not
    /// cover it, an FFD or spine that cannot be built, is refused at the line that names it).
    pub(super) fn try_deformers(&self) -> Result<(), SceneError> {
        for (d, j, place) in &self.set_places {
            let def = &self.scene.deformers[*d];
            let o = &self.scene.objects[def.object];
            let at = |m: String| {
                SceneError::at(
                    place.0,
                    place.1.clone(),
                    format!("the {} '{}': {m}", def.kind.name(), def.name),
                )
            };
            let map = def.map_of(def.basis[*j].to_vec()).map_err(at)?;
            let mut pts: Vec<Point> = match &o.kind {
                Kind::Image { pixels, .. } => {
                    let (w, h) = (pixels.width() as f64 - 1.0, pixels.height() as f64 - 1.0);
                    (0..=8)
                        .flat_map(|i| {
                            (0..=8).map(move |k| Point::new(w * i as f64 / 8.0, h * k as f64 / 8.0))
                        })
                        .collect()
                }
                Kind::Shapes(shapes) => {
                    let keyed = o
                        .keys
                        .iter()
                        .flat_map(|k| k.frames.iter().map(|&f| k.at(f)));
                    std::iter::once(shapes.clone())
                        .chain(keyed)
                        .flatten()
                        .flat_map(|s| {
                            s.subpaths
                                .iter()
                                .flat_map(|sp| sp.flatten(1.0))
                                .collect::<Vec<_>>()
                        })
                        .collect()
                }
                Kind::Group => Vec::new(),
            };
            if map.follows_graph() || map.is_identity() {
                continue;
            }
            map.apply_all(&mut pts)
                .map_err(|e| at(format!("it cannot move '{}': {e}", o.name)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error};

    #[test]
    fn deformers_read_their_rest_and_keys() {
        let c = compiled(
            "canvas 512 512\nframes 10\nimage p \"../astronaut.png\"\n\
             lattice l on p rest \"../astronaut-lattice.txt\"\n\
             change lattice l to \"../astronaut-lattice-moved.txt\" from frame 2 to frame 8\n\
             pull q on p at 250 180 by 10 -30 range 8 power 2 from frame 0 to frame 9\n\
             ffd f on p frame 150,10,160,0,0,180 grid \"../astronaut-ffd.txt\"\n",
        );
        let d = &c.scene.deformers;
        assert_eq!(d.len(), 3);
        assert_eq!(d[0].basis.len(), 2, "the lattice's rest and moved sets");
        assert_eq!(d[1].basis.len(), 2, "the pull's rest and displacement");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\npull q on p at 1 1 by 1 1 range 0 power 1 from frame 0 to frame 1\n");
        assert!(e.contains("a pull's range is positive"), "{e}");
        let e = error("canvas 8 8\nimage p \"../cat.png\"\nffd f on p frame 0,0,1,0,2,0 grid \"../astronaut-ffd.txt\"\n");
        assert!(e.contains("degenerate"), "{e}");
    }
}
