//! The objects: `shape` (primitives and SVG files, with their paint) and `image`.

use super::*;

impl Cx {
    pub(super) fn style(&mut self, p: &mut Parser) -> Result<Option<Style>, SceneError> {
        let (mut fill, mut stroke, mut width) = (None, None, None);
        loop {
            if self.maybe_word(p, "fill") {
                fill = Some(self.colour(p)?);
            } else if self.maybe_word(p, "stroke") {
                stroke = Some(self.colour(p)?);
            } else if self.maybe_word(p, "width") {
                let at = p.here();
                let w = self.num(p)?;
                if w < 0.0 {
                    return Err(SceneError::at(p_file(p), at, "a stroke width is 0 or more"));
                }
                width = Some(w as f32);
            } else {
                break;
            }
        }
        if fill.is_none() && stroke.is_none() && width.is_none() {
            return Ok(None);
        }
        Ok(Some(Style {
            fill: fill.map(Paint::Solid),
            stroke: stroke
                .or(width.map(|_| [0.0, 0.0, 0.0, 1.0]))
                .map(|c| StrokeStyle::solid(c, width.unwrap_or(1.0))),
            ..Style::default()
        }))
    }

    pub(super) fn shape(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let file = place.0;
        let name = self.name(p)?;
        let at = p.here();
        let outline = |d: &str, at: Range<usize>| -> Result<Vec<Subpath>, SceneError> {
            warpmorph_vector::svg::parse_path_data(d)
                .map_err(|e| SceneError::at(file, at, format!("bad path data: {e}")))
        };
        let shapes: Vec<Shape> = match p.peek().map(|t| t.tok.clone()) {
            Some(Tok::Str(rel)) => {
                p.pos += 1;
                self.svg_shapes(file, &rel, at.clone())?
            }
            Some(Tok::Word(kind)) => {
                p.pos += 1;
                let subpaths = match kind.as_str() {
                    "circle" => {
                        let c = self.point(p)?;
                        self.expect_word(p, "r")?;
                        let r_at = p.here();
                        let r = self.num(p)?;
                        if r <= 0.0 {
                            return Err(SceneError::at(
                                file,
                                r_at,
                                "a circle's radius is positive",
                            ));
                        }
                        vec![Subpath::circle(c, r)]
                    }
                    "rect" => {
                        let o = self.point(p)?;
                        let (w, h) = (self.num(p)?, self.num(p)?);
                        let q = |x: f64, y: f64| Point::new(o.x + x, o.y + y);
                        vec![Subpath::polyline(
                            &[q(0.0, 0.0), q(w, 0.0), q(w, h), q(0.0, h)],
                            true,
                        )]
                    }
                    "polygon" => {
                        let mut pts = Vec::new();
                        while matches!(
                            p.peek().map(|t| &t.tok),
                            Some(Tok::Num(_) | Tok::Op('(' | '-'))
                        ) || matches!(p.peek().map(|t| &t.tok), Some(Tok::Word(w)) if !matches!(w.as_str(), "fill" | "stroke" | "width"))
                        {
                            let x = self.num(p)?;
                            p.expect_op(',')?;
                            let y = self.num(p)?;
                            pts.push(Point::new(x, y));
                        }
                        if pts.len() < 2 {
                            return Err(SceneError::at(
                                file,
                                at,
                                "a polygon takes at least two points x,y",
                            ));
                        }
                        vec![Subpath::polyline(&pts, true)]
                    }
                    "path" => {
                        let (d, at) = self.string(p)?;
                        outline(&d, at.clone())?
                    }
                    other => {
                        return Err(SceneError::at(
                            file,
                            at,
                            format!("unknown shape kind '{other}'"),
                        )
                        .label("expected circle, rect, polygon, path or a file name in quotes"))
                    }
                };

                if subpaths.is_empty() {
                    return Err(SceneError::at(file, at, "this shape has no outline"));
                }
                vec![Shape {
                    id: name.clone(),
                    subpaths,
                    style: Style::filled([0.0, 0.0, 0.0, 1.0]),
                    layer: None,
                }]
            }
            _ => {
                return Err(p.error(
                    "expected a shape: circle, rect, polygon, path or a file name in quotes",
                ))
            }
        };
        let mut shapes = shapes;
        if let Some(style) = self.style(p)? {
            for s in &mut shapes {
                s.style.fill = style.fill.clone();
                s.style.stroke = style.stroke.clone();
            }
        }
        self.end(p)?;
        let full = self.full_name(&name);
        self.scene
            .add(&full, Kind::Shapes(shapes), self.parent, None, place)?;
        Ok(())
    }

    pub(super) fn image(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let file = place.0;
        let name = self.name(p)?;
        let (rel, at) = self.string(p)?;
        let path = self.dirs[file].join(&rel);
        // Decoded once per file, however many objects show it (a repeat, a def).
        let img = match self.images.get(&path) {
            Some(img) => img.clone(),
            None => {
                let loaded = warpmorph_io::image::load(&path)
                    .map_err(|e| SceneError::at(file, at, e.to_string()))?;
                let img = Arc::new(loaded.image);
                self.images.insert(path.clone(), img.clone());
                img
            }
        };
        let mut centre = Point::new(
            self.scene.width as f64 / 2.0,
            self.scene.height as f64 / 2.0,
        );
        let mut size = (img.width() as f64, img.height() as f64);
        loop {
            if self.maybe_word(p, "at") {
                centre = self.point(p)?;
            } else if self.maybe_word(p, "size") {
                let at = p.here();
                size = (self.num(p)?, self.num(p)?);
                if !(size.0 > 0.0 && size.1 > 0.0) {
                    return Err(SceneError::at(file, at, "an image's size is positive"));
                }
            } else {
                break;
            }
        }
        self.end(p)?;
        let full = self.full_name(&name);
        let kind = Kind::Image {
            pixels: img,
            centre,
            size,
            file: rel,
        };
        let id = self.scene.add(&full, kind, self.parent, None, place)?;
        self.image_paths.insert(id, path);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error};
    use crate::scene::Kind;

    #[test]
    fn shapes_and_images_are_objects_with_their_paint() {
        let c = compiled(
            "canvas 100 100\nshape box rect 10 10 20 20 fill #00ff00 stroke #000000 width 2\n\
             shape titles \"titles.svg\"\nimage photo \"../cat.png\" at 50 50 size 40 40\n",
        );
        let kind = |n: &str| &c.scene.objects[c.scene.find(n).unwrap()].kind;
        let Kind::Shapes(s) = kind("box") else {
            panic!("box is shapes")
        };
        assert!(s[0].style.fill.is_some() && s[0].style.stroke.is_some());
        assert!(matches!(kind("titles"), Kind::Shapes(s) if !s.is_empty()));
        assert!(matches!(kind("photo"), Kind::Image { .. }));
        assert!(error("shape a rect 0 0 1 1 fil red\n").contains("t.wm:1"));
        assert!(error("image i \"nope.png\"\n").contains("nope.png"));
    }
}
