//! Variables, blocks and files: `let`, `group { … }`, `repeat VAR from A to B { … }`,
//! `def NAME(PARAMS) { … }` with `use NAME INSTANCE(ARGS)`, and `include "FILE"`. Each reads to
//! its line's end itself and runs the blocks it opens.

use super::{blocks, closest, lex, Block, Cx, MAX_INCLUDE_DEPTH};
use crate::error::SceneError;
use crate::expr::Parser;
use crate::lex::{Tok, Token};
use crate::scene::Kind;
use crate::track::Place;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

/// Whether the next token is the operator `op`.
fn at_op(p: &Parser, op: char) -> bool {
    matches!(p.peek(), Some(Token { tok: Tok::Op(o), .. }) if *o == op)
}

impl Cx {
    /// `let NAME = VALUE`: a variable of the current scope.
    pub(super) fn let_(&mut self, p: &mut Parser) -> Result<(), SceneError> {
        let (name, at) = self.plain_word(p, "a variable name")?;
        if matches!(name.as_str(), "frame" | "t" | "pi")
            || crate::expr::KEYWORDS.contains(&name.as_str())
        {
            return Err(SceneError::at(
                p.file(),
                at,
                format!("'{name}' is built in and cannot be set"),
            ));
        }
        p.expect_op('=')?;
        let v = self.num(p)?;
        self.end(p)?;
        self.scopes.last_mut().expect("a scope").insert(name, v);
        Ok(())
    }

    /// `group NAME [pivot X Y] { … }`: an object holding the block's objects.
    pub(super) fn group(
        &mut self,
        p: &mut Parser,
        b: &Block,
        place: Place,
    ) -> Result<(), SceneError> {
        let name = self.name(p)?;
        let pivot = if self.maybe_word(p, "pivot") {
            Some(self.point(p)?)
        } else {
            None
        };
        self.end(p)?;
        let Some(body) = &b.body else {
            return Err(p.error("a group opens a block: end the line with '{'"));
        };
        let id = self
            .scene
            .add(&name, Kind::Group, self.parent, pivot, place)?;
        let saved = self.parent.replace(id);
        self.scopes.push(HashMap::new());
        let r = self.run(body);
        self.scopes.pop();
        self.parent = saved;
        r
    }

    /// `repeat VAR from A to B { … }`: the block once per whole step from A to B.
    pub(super) fn repeat(
        &mut self,
        p: &mut Parser,
        b: &Block,
        span: Range<usize>,
    ) -> Result<(), SceneError> {
        let (var, _) = self.plain_word(p, "the loop's variable")?;
        self.expect_word(p, "from")?;
        let a = self.num(p)?;
        self.expect_word(p, "to")?;
        let bv = self.num(p)?;
        self.end(p)?;
        let Some(body) = &b.body else {
            return Err(p.error("repeat opens a block: end the line with '{'"));
        };
        if (bv - a).abs() > self.max_commands as f64 {
            return Err(SceneError::at(
                p.file(),
                span,
                format!(
                    "the script expands to more than {} commands",
                    self.max_commands
                ),
            ));
        }
        let mut i = a;
        while i <= bv {
            self.scopes.push(HashMap::from([(var.clone(), i)]));
            let r = self.run(body);
            self.scopes.pop();
            r?;
            i += 1.0;
        }
        Ok(())
    }

    /// `def NAME(PARAMS) { … }`: a block kept to be expanded by `use`.
    pub(super) fn def(
        &mut self,
        p: &mut Parser,
        b: &Block,
        place: Place,
    ) -> Result<(), SceneError> {
        let (name, _) = self.plain_word(p, "the definition's name")?;
        let mut params = Vec::new();
        if at_op(p, '(') {
            p.pos += 1;
            loop {
                if at_op(p, ')') {
                    p.pos += 1;
                    break;
                }
                let (w, _) = self.plain_word(p, "a parameter name")?;
                params.push(w);
                if at_op(p, ',') {
                    p.pos += 1;
                } else if !at_op(p, ')') {
                    return Err(p.error("expected ',' or ')'"));
                }
            }
        }
        self.end(p)?;
        let Some(body) = &b.body else {
            return Err(p.error("def opens a block: end the line with '{'"));
        };
        if let Some((_, _, other)) = self.defs.get(&name) {
            return Err(SceneError::at(
                place.0,
                place.1.clone(),
                format!("'{name}' is already defined"),
            )
            .also(other.0, other.1.clone(), "first defined here"));
        }
        self.defs.insert(name, (params, body.clone(), place));
        Ok(())
    }

    /// `use DEF INSTANCE(ARGS)`: the def's block as a group named INSTANCE, its parameters set.
    pub(super) fn use_(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
        let file = place.0;
        let (def, def_span) = self.plain_word(p, "the name of a def")?;
        let instance = self.name(p)?;
        let mut args = Vec::new();
        if at_op(p, '(') {
            p.pos += 1;
            if !at_op(p, ')') {
                loop {
                    args.push(self.num(p)?);
                    if !at_op(p, ',') {
                        break;
                    }
                    p.pos += 1;
                }
            }
            p.expect_op(')')?;
        }
        self.end(p)?;
        let Some((params, body, _)) = self.defs.get(&def).cloned() else {
            let e = SceneError::at(file, def_span, format!("no def named '{def}'"));
            return Err(match closest(&def, self.defs.keys().map(String::as_str)) {
                Some(c) => e.label(format!("did you mean '{c}'?")),
                None => e,
            });
        };
        if params.len() != args.len() {
            return Err(SceneError::at(
                file,
                place.1.clone(),
                format!(
                    "'{def}' takes {} value(s), {} given",
                    params.len(),
                    args.len()
                ),
            ));
        }
        let full = self.full_name(&instance);
        let id = self
            .scene
            .add(&full, Kind::Group, self.parent, None, place)?;
        let saved = self.parent.replace(id);
        self.scopes.push(params.into_iter().zip(args).collect());
        self.prefixes.push(full);
        let r = self.run(&body);
        self.prefixes.pop();
        self.scopes.pop();
        self.parent = saved;
        r
    }

    /// `include "FILE"`: another script's commands, here (its names relative to itself).
    pub(super) fn include(&mut self, p: &mut Parser, file: usize) -> Result<(), SceneError> {
        let (rel, at) = self.string(p)?;
        self.end(p)?;
        if self.include_depth >= MAX_INCLUDE_DEPTH {
            return Err(SceneError::at(
                file,
                at,
                format!(
                    "includes nest more than {MAX_INCLUDE_DEPTH} deep (does a file include itself?)"
                ),
            ));
        }
        let path = self.dirs[file].join(&rel);
        let text = std::fs::read(&path)
            .map_err(|e| SceneError::at(file, at.clone(), format!("cannot read '{rel}': {e}")))
            .and_then(|b| {
                String::from_utf8(b).map_err(|_| {
                    SceneError::at(file, at.clone(), format!("'{rel}' is not UTF-8 text"))
                })
            })?;
        let f = self
            .sources
            .add(warpmorph_core::fmt::display_name(&path), text);
        self.dirs
            .push(path.parent().map(Path::to_path_buf).unwrap_or_default());
        let lines = lex(f, self.sources.text(f))?;
        let inner = blocks(f, lines)?;
        self.include_depth += 1;
        let r = self.run(&inner);
        self.include_depth -= 1;
        r
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{compiled, error, value};
    use crate::scene::Prop;

    #[test]
    fn variables_repeats_defs_and_groups_expand() {
        let c = compiled(
            "canvas 100 100\nlet n = 3\nrepeat i from 1 to n {\n  shape dot{i} circle i * 10 50 r 2 fill #000000\n}\n\
             def pair(x) {\n  shape left circle x 10 r 1 fill #000000\n  shape right circle x + 5 10 r 1 fill #000000\n}\n\
             use pair p(40)\ngroup g pivot 5 5 {\n  shape inner rect 0 0 4 4 fill #000000\n}\n",
        );
        for name in ["dot1", "dot2", "dot3", "p::left", "p::right", "g", "inner"] {
            assert!(c.scene.find(name).is_some(), "{name}");
        }
        assert!(c.scene.find("dot4").is_none());
        let p = c.scene.find("p").unwrap();
        assert_eq!(
            c.scene.objects[p].children.len(),
            2,
            "the use is a group of the def's objects"
        );
        // A group's pivot is its children's centre: (40 + 45) / 2.
        assert!((value(&c, "p", Prop::Position, 0)[0] - 42.5).abs() < 1e-9);
        assert!(error("let frame = 3\n").contains("'frame' is built in"));
        assert!(error("use nope x\n").contains("no def named 'nope'"));
        assert!(error("def d(a) {\n}\nuse d x(1, 2)\n").contains("'d' takes 1 value(s), 2 given"));
        assert!(error("repeat i from 0 to 1\n").contains("repeat opens a block"));
        assert!(error("include \"missing.wm\"\n").contains("cannot read 'missing.wm'"));
    }
}
