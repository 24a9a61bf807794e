//! The tracks of objects: `set`, `change`, `move` (along a path) and `drive` (an expression of
//! the frame), each on a property of an object.

use super::*;

impl Cx {
    /// The property word and its object, checked against each other.
    pub(super) fn target(
        &mut self,
        p: &mut Parser,
    ) -> Result<(Prop, usize, Range<usize>), SceneError> {
        let at = p.here();
        let (w, _) = self.plain_word(
            p,
            "a property (position, rotation, scale, opacity, fill, stroke, width, depth)",
        )?;
        let Some(prop) = Prop::parse(&w) else {
            let names = crate::scene::PROPS.map(|p| p.name());
            let e = SceneError::at(p_file(p), at, format!("unknown property '{w}'"));
            return Err(match closest(&w, names.into_iter()) {
                Some(c) => e.label(format!("did you mean '{c}'?")),
                None => e.label(
                    "expected position, rotation, scale, opacity, fill, stroke, width or depth",
                ),
            });
        };
        let obj_at = p.here();
        let id = self.object(p)?;
        let o = &self.scene.objects[id];
        if prop.shapes_only() && !matches!(o.kind, Kind::Shapes(_)) {
            let kind = if matches!(o.kind, Kind::Group) {
                "a group"
            } else {
                "an image"
            };
            return Err(SceneError::at(
                p_file(p),
                obj_at,
                format!(
                    "'{}' is a property of shapes, and '{}' is {kind}",
                    prop.name(),
                    o.name
                ),
            ));
        }
        Ok((prop, id, at))
    }

    /// The values of `prop`: two numbers for a position, a colour, one number otherwise (one
    /// or two for a scale).
    pub(super) fn values(&mut self, p: &mut Parser, prop: Prop) -> Result<[f64; 4], SceneError> {
        if prop.is_colour() {
            return Ok(colour_value(self.colour(p)?));
        }
        let at = p.here();
        let a = self.num(p)?;
        let b = match prop {
            Prop::Position => self.num(p)?,
            Prop::Scale if starts_number(p) => self.num(p)?,
            Prop::Scale => a,
            _ => 0.0,
        };
        if prop == Prop::Opacity && !(0.0..=1.0).contains(&a) {
            return Err(SceneError::at(p_file(p), at, "an opacity lies in 0..1"));
        }
        if prop == Prop::Width && a < 0.0 {
            return Err(SceneError::at(p_file(p), at, "a stroke width is 0 or more"));
        }
        Ok([a, b, 0.0, 0.0])
    }

    pub(super) fn set(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        if is_deformer_key(p) {
            return self.deformer_key(p, place, false);
        }
        let (prop, id, _) = self.target(p)?;
        let value = self.values(p, prop)?;
        self.expect_word(p, "at")?;
        let frame = self.frame(p)?;
        let ease = if prop == Prop::Depth {
            Ease::Hold
        } else {
            self.optional_ease(p)?
        };
        self.end(p)?;
        self.scene
            .push(id, prop, Event::Set { frame, value, ease }, place);
        Ok(())
    }

    pub(super) fn change(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        if is_deformer_key(p) {
            return self.deformer_key(p, place, true);
        }
        let (prop, id, _) = self.target(p)?;
        if prop == Prop::Depth {
            return Err(SceneError::at(
                place.0,
                place.1,
                "depth changes in steps: use set depth … at frame N",
            ));
        }
        let at = p.here();
        let target = if self.maybe_word(p, "to") {
            Target::To(self.values(p, prop)?)
        } else if self.maybe_word(p, "by") {
            if prop.is_colour() || prop == Prop::Scale {
                return Err(SceneError::at(
                    place.0,
                    at,
                    format!(
                        "{} changes by a factor or to a value, not by an amount",
                        prop.name()
                    ),
                )
                .label(if prop == Prop::Scale {
                    "use by-factor S or to S"
                } else {
                    "use to C"
                }));
            }
            let a = self.num(p)?;
            let b = if prop == Prop::Position {
                self.num(p)?
            } else {
                0.0
            };
            Target::By([a, b, 0.0, 0.0])
        } else if self.maybe_word(p, "by-factor") {
            if prop.is_colour() {
                return Err(SceneError::at(
                    place.0,
                    at,
                    "a colour changes to a value: use to C",
                ));
            }
            let a = self.num(p)?;
            let b = if matches!(prop, Prop::Position | Prop::Scale) && starts_number(p) {
                self.num(p)?
            } else {
                a
            };
            Target::Factor([a, b, 1.0, 1.0])
        } else {
            return Err(p.error("expected to, by or by-factor"));
        };
        let (a, b) = self.frames_from_to(p)?;
        let ease = self.optional_ease(p)?;
        self.end(p)?;
        self.scene
            .push(id, prop, Event::Change { a, b, target, ease }, place);
        Ok(())
    }

    pub(super) fn motion(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let id = self.object(p)?;
        self.expect_word(p, "along")?;
        let (d, at) = self.string(p)?;
        let subs = warpmorph_vector::svg::parse_path_data(&d)
            .map_err(|e| SceneError::at(place.0, at.clone(), format!("bad path data: {e}")))?;
        let pts: Vec<Point> = subs.iter().flat_map(|s| s.flatten(0.05)).collect();
        let path = MotionPath::new(pts)
            .ok_or_else(|| SceneError::at(place.0, at, "this path has no length"))?;
        let (a, b) = self.frames_from_to(p)?;
        let (mut orient, mut ease) = (false, Ease::Linear);
        loop {
            if self.maybe_word(p, "orient") {
                orient = true;
            } else if self.maybe_word(p, "ease") {
                ease = self.ease(p)?;
            } else {
                break;
            }
        }
        self.end(p)?;
        let via = Via {
            path: Arc::new(path),
            orient,
        };
        self.scene
            .push(id, Prop::Position, Event::Move { a, b, via, ease }, place);
        Ok(())
    }

    pub(super) fn drive(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let (prop, id, _) = self.target(p)?;
        if prop.is_colour() || prop == Prop::Depth {
            return Err(SceneError::at(
                place.0,
                place.1,
                format!("{} cannot be driven by an expression", prop.name()),
            ));
        }
        let file = place.0;
        let mut exprs = Vec::new();
        let want = if prop == Prop::Position { 2 } else { 1 };
        while exprs.len() < 2
            && p.peek().is_some()
            && !matches!(p.peek().map(|t| &t.tok), Some(Tok::Word(w)) if w == "from")
        {
            let e = p.expr()?;
            exprs.push(self.bind(&e, file)?);
        }
        if exprs.len() == 1 && prop == Prop::Scale {
            exprs.push(exprs[0].clone());
        }
        if exprs.len() != want && !(prop == Prop::Scale && exprs.len() == 2) {
            return Err(p.error(format!("{} takes {want} expression(s)", prop.name())));
        }
        while exprs.len() < 4 {
            exprs.push(Expr::Num(0.0));
        }
        let range = if matches!(p.peek(), Some(Token { tok: Tok::Word(w), .. }) if w == "from") {
            Some(self.frames_from_to(p)?)
        } else {
            None
        };
        self.end(p)?;
        self.drives.push((id, prop, place.clone()));
        self.scene
            .push(id, prop, Event::Drive { range, exprs }, place);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error, value};
    use crate::scene::Prop;

    #[test]
    fn set_change_move_and_drive_key_the_tracks() {
        let c = compiled(
            "canvas 100 100\nframes 21\nshape a rect 0 0 10 10 fill #000000\n\
             set position a 10 10 at frame 0\nchange position a to 30 10 from frame 0 to frame 10\n\
             shape b circle 0 0 r 2 fill #000000\nmove b along \"M 0 50 L 100 50\" from frame 0 to frame 20\n\
             shape c circle 0 0 r 2 fill #000000\ndrive rotation c frame * 2\n",
        );
        assert_eq!(value(&c, "a", Prop::Position, 5)[..2], [20.0, 10.0]);
        assert_eq!(value(&c, "b", Prop::Position, 10)[..2], [50.0, 50.0]);
        assert_eq!(value(&c, "c", Prop::Rotation, 7)[0], 14.0);
        assert!(
            error("shape a rect 0 0 1 1 fill #000000\nset colour a 1 at frame 0\n")
                .contains("t.wm:2")
        );
        assert!(
            error("shape a rect 0 0 1 1 fill #000000\nset position a 1 at frame 0\n")
                .contains("t.wm:2")
        );
    }
}
