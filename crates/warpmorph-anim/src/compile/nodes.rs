//! The commands that bind the library's operations to objects: `key` (key shapes, the tween
//! machinery), `morph` (an image into another, the morph machinery) and the deformers
//! `lattice`, `ffd`, `bend` and `pull` with their `set` and `change` keys. Files are read and
//! checked as the lines are met; keys are put in frame order once the whole script is read.

use super::{closest, p_file, Cx, Parser, SceneError};
use crate::content::{DeformKind, KeyEvent, MorphStep, SceneDeformer, ShapeKeys};
use crate::scene::Kind;
use crate::track::Place;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use warpmorph_core::deform::Frame;
use warpmorph_core::ease::Ease;
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::map::Map;
use warpmorph_core::method::Method;
use warpmorph_core::morph::MorphSettings;
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::records::points::PointFile;
use warpmorph_io::inputs::{Correspond, MorphFiles, Resize};
use warpmorph_io::ReadRecord;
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

/// The deformer words of `set` and `change`.
pub(super) const DEFORMER_KEYS: [&str; 4] = ["lattice", "ffd", "bend", "rubber"];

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
    fn object_of(&mut self, p: &mut Parser, want: &str, what: &str) -> Result<usize, SceneError> {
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

    /// `lattice L on NAME rest "g.txt"`, `ffd F on NAME frame x0,y0,sx,sy,tx,ty grid "g.txt"`,
    /// `bend B on NAME rest "spine.txt"`, `pull P on NAME at X Y by DX DY range N power K from
    /// frame A to frame B [ease E]`.
    pub(super) fn deformer(
        &mut self,
        cmd: &str,
        p: &mut Parser,
        place: Place,
    ) -> Result<(), SceneError> {
        let file = place.0;
        let name = self.name(p)?;
        self.expect_word(p, "on")?;
        let object = self.object_of(p, "content", "deformers act on shapes and images")?;
        let mut pull_keys = None;
        let (kind, set, what) = match cmd {
            "lattice" | "bend" => {
                self.expect_word(p, "rest")?;
                let (rel, at) = self.string(p)?;
                let path = self.dirs[file].join(&rel);
                if cmd == "lattice" {
                    let g = GridFile::read(&path)
                        .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?;
                    let pts = g.grid.points().to_vec();
                    (DeformKind::Lattice { rest: g.grid }, pts, rel)
                } else {
                    let f = PointFile::read(&path)
                        .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?;
                    let pts = f.points.clone();
                    (DeformKind::Bend { rest: f.points }, pts, rel)
                }
            }
            "rubber" => {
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
                (kind, f.points, rel)
            }
            "simulate" => {
                let (kind, rest) = self.simulation(object, p, file)?;
                (kind, rest, "rest".to_string())
            }
            "ffd" => {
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
                .map_err(|e| {
                    SceneError::at(file, at.start..p.here().start.max(at.end), e.to_string())
                })?;
                self.expect_word(p, "grid")?;
                let (rel, at) = self.string(p)?;
                let g = GridFile::read(&self.dirs[file].join(&rel))
                    .map_err(|e| SceneError::at(file, at.clone(), e.to_string()))?;
                let kind = DeformKind::Ffd {
                    frame,
                    l: g.grid.cols() - 1,
                    m: g.grid.rows() - 1,
                };
                (kind, g.grid.into_points(), rel)
            }
            _ => {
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
                pull_keys = Some((by, a, b, ease));
                (
                    DeformKind::Pull { at, range, power },
                    vec![Point::new(0.0, 0.0)],
                    "rest".to_string(),
                )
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

    /// The body of an object in its own coordinates (an image's pixels with alpha above 0, a
    /// shape's filled outlines), meshed at `size` (default: about `vertices` vertices) with
    /// `chosen` points as vertices; with the size used and the body's extent.
    fn body_mesh(
        &self,
        object: usize,
        vertices: f64,
        size: Option<f64>,
        chosen: &[Point],
    ) -> Result<(warpmorph_core::physics::BodyMesh, f64, (f64, f64)), String> {
        use warpmorph_core::physics::BodyMesh;
        let (mesh, size, extent) = match &self.scene.objects[object].kind {
            Kind::Image { pixels, .. } => {
                let (w, h) = pixels.dimensions();
                let alpha: Option<Vec<u8>> = pixels
                    .pixels()
                    .any(|q| q[3] < 255)
                    .then(|| pixels.pixels().map(|q| q[3]).collect());
                let size = size.unwrap_or(((w as f64 * h as f64) / vertices).sqrt().max(1.0));
                let m = BodyMesh::from_image(w, h, alpha.as_deref(), size, chosen);
                (m, size, (w as f64, h as f64))
            }
            Kind::Shapes(shapes) => {
                let polys = warpmorph_vector::filled_polygons(shapes);
                let pts: Vec<Point> = polys.iter().flatten().copied().collect();
                let (x0, x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
                    (a.0.min(q.x), a.1.max(q.x))
                });
                let (y0, y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
                    (a.0.min(q.y), a.1.max(q.y))
                });
                let (w, h) = ((x1 - x0).max(1.0), (y1 - y0).max(1.0));
                let size = size.unwrap_or((w * h / vertices).sqrt().max(0.5));
                (BodyMesh::from_polygons(&polys, size, chosen), size, (w, h))
            }
            Kind::Group => unreachable!("deformers are checked to act on content"),
        };
        Ok((mesh.map_err(|e| e.to_string())?, size, extent))
    }

    /// A rubber sheet over an object's body (an image's pixels with alpha above 0, a shape's
    /// filled outlines), held by `handles`.
    fn rubber_sheet(
        &self,
        object: usize,
        handles: &[Point],
        size: Option<f64>,
    ) -> Result<DeformKind, String> {
        use warpmorph_core::physics::{Rubber, RubberSettings};
        let (mesh, _, _) = self.body_mesh(object, 10_000.0, size, handles)?;
        let sheet = Rubber::new(&mesh, &mesh.chosen, RubberSettings::default())
            .map_err(|e| e.to_string())?;
        Ok(DeformKind::Rubber {
            mesh: Arc::new(mesh),
            sheet: Arc::new(sheet),
        })
    }

    /// `simulate S on NAME [gravity GX GY] [pin X Y]… [density D] [stiffness K]
    /// [bend-stiffness K] [damping D] [friction F] [plastic Y] [ground Y] [substeps N]
    /// [mesh-size PX] [from frame A]`: the object's body as a mass-spring system (XPBD) at the
    /// scene's fps, at rest until frame A (default 0).
    fn simulation(
        &mut self,
        object: usize,
        p: &mut Parser,
        file: usize,
    ) -> Result<(DeformKind, Vec<Point>), SceneError> {
        use warpmorph_core::physics::{Sim, SimRun, SimSettings};
        let mut s = SimSettings {
            fps: self.scene.fps,
            ..SimSettings::default()
        };
        let (mut pins, mut size, mut from) = (Vec::new(), None, 0.0);
        let start = p.here();
        while let Some(super::Token {
            tok: super::Tok::Word(word),
            ..
        }) = p.peek().cloned()
        {
            let at = p.here();
            let positive = |v: f64, what: &str| -> Result<f64, SceneError> {
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(SceneError::at(
                        file,
                        at.clone(),
                        format!("{what} is positive"),
                    ))
                }
            };
            match word.as_str() {
                "gravity" => {
                    p.pos += 1;
                    let g = self.point(p)?;
                    s.gravity = Vec2::new(g.x, g.y);
                }
                "pin" => {
                    p.pos += 1;
                    pins.push((self.point(p)?, at));
                }
                "density" => {
                    p.pos += 1;
                    s.density = positive(self.num(p)?, "a density")?;
                }
                "stiffness" => {
                    p.pos += 1;
                    s.stiffness = positive(self.num(p)?, "a stiffness")?;
                }
                "bend-stiffness" => {
                    p.pos += 1;
                    s.bend_stiffness = positive(self.num(p)?, "a stiffness")?;
                }
                "damping" => {
                    p.pos += 1;
                    s.damping = self.num(p)?.max(0.0);
                }
                "friction" => {
                    p.pos += 1;
                    s.friction = self.num(p)?.max(0.0);
                }
                "plastic" => {
                    p.pos += 1;
                    s.plastic = Some(positive(self.num(p)?, "a yield")?);
                }
                "ground" => {
                    p.pos += 1;
                    s.ground = Some(self.num(p)?);
                }
                "substeps" => {
                    p.pos += 1;
                    let n = self.num(p)?;
                    if !((1.0..=10_000.0).contains(&n) && n.fract() == 0.0) {
                        return Err(SceneError::at(
                            file,
                            at,
                            "substeps is a whole number from 1 to 10000",
                        ));
                    }
                    s.substeps = n as usize;
                }
                "mesh-size" => {
                    p.pos += 1;
                    size = Some(positive(self.num(p)?, "a mesh size")?);
                }
                "from" => {
                    p.pos += 1;
                    from = self.frame(p)?;
                }
                _ => break,
            }
        }
        s.check().map_err(|e| {
            SceneError::at(
                file,
                start.start..p.here().start.max(start.end),
                e.to_string(),
            )
        })?;
        let (mesh, size, extent) = self
            .body_mesh(object, 3_000.0, size, &[])
            .map_err(|e| SceneError::at(file, start.clone(), e))?;
        let mut pin_ids = Vec::new();
        for (q, at) in pins {
            let (k, d) = mesh
                .points
                .iter()
                .enumerate()
                .map(|(k, m)| (k, m.distance(q)))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            if d > 2.0 * size {
                return Err(SceneError::at(
                    file,
                    at,
                    format!(
                        "this pin has no vertex of the body within {} (two mesh sizes)",
                        warpmorph_core::fmt::Num(2.0 * size)
                    ),
                ));
            }
            pin_ids.push(k as u32);
        }
        let (w, h) = extent;
        let c = mesh.points.iter().fold(Point::new(0.0, 0.0), |a, q| {
            Point::new(
                a.x + q.x / mesh.points.len() as f64,
                a.y + q.y / mesh.points.len() as f64,
            )
        });
        let bounds = (
            Point::new(c.x - 50.0 * w, c.y - 50.0 * h),
            Point::new(c.x + 50.0 * w, c.y + 50.0 * h),
        );
        s.radius = warpmorph_core::physics::sim::contact_radius(size);
        let body = vec![0; mesh.points.len()];
        let sim = Sim::from_mesh(&mesh, body, &pin_ids, s, bounds)
            .map_err(|e| SceneError::at(file, start.clone(), e.to_string()))?;
        let rest = mesh.points.clone();
        Ok((
            DeformKind::Simulate {
                mesh: Arc::new(mesh),
                run: Arc::new(SimRun::new(sim)),
                from,
            },
            rest,
        ))
    }

    /// A deformer by name (the word before it names its kind).
    fn deformer_named(&mut self, p: &mut Parser, kind: &str) -> Result<usize, SceneError> {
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
    fn deformer_set(&mut self, d: usize, p: &mut Parser) -> Result<(usize, Place), SceneError> {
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

    /// Every key set of every deformer moves its object's content (a lattice that does not
    /// cover it, an FFD or spine that cannot be built, is refused at the line that names it).
    fn try_deformers(&self) -> Result<(), SceneError> {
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
