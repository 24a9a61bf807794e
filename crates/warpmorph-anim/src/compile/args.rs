//! The words, numbers, names, colours, eases and frames commands take, read from a line.

use super::*;

impl Cx {
    /// The rest of the line must be empty.
    pub(super) fn end(&self, p: &Parser) -> Result<(), SceneError> {
        match p.peek() {
            None => Ok(()),
            Some(t) => Err(SceneError::at(
                p_file(p),
                t.span.clone(),
                "unexpected text: the command ends before it",
            )),
        }
    }

    pub(super) fn maybe_word(&self, p: &mut Parser, w: &str) -> bool {
        if matches!(p.peek(), Some(Token { tok: Tok::Word(x), .. }) if x == w) {
            p.pos += 1;
            true
        } else {
            false
        }
    }

    pub(super) fn expect_word(&self, p: &mut Parser, w: &str) -> Result<(), SceneError> {
        if self.maybe_word(p, w) {
            Ok(())
        } else {
            Err(p.error(format!("expected '{w}'")))
        }
    }

    pub(super) fn plain_word(
        &self,
        p: &mut Parser,
        what: &str,
    ) -> Result<(String, Range<usize>), SceneError> {
        match p.peek() {
            Some(Token {
                tok: Tok::Word(w),
                span,
                ..
            }) if !w.contains(['{', '.']) => {
                p.pos += 1;
                Ok((w.clone(), span.clone()))
            }
            _ => Err(p.error(format!("expected {what}"))),
        }
    }

    /// A number: an expression evaluated now (it may not read the frame).
    pub(super) fn num(&mut self, p: &mut Parser) -> Result<f64, SceneError> {
        let at = p.here();
        let e = p.expr()?;
        let e = self.bind(&e, p_file(p))?;
        if e.uses_time() {
            return Err(SceneError::at(
                p_file(p),
                at.start..p.here().start.max(at.end),
                "frame, t and properties (ball.x) can be read only in drive",
            ));
        }
        match e.eval(&Timeless) {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(SceneError::at(
                p_file(p),
                at.start..p.here().start.max(at.end),
                "this expression has no finite value",
            )),
        }
    }

    pub(super) fn point(&mut self, p: &mut Parser) -> Result<Point, SceneError> {
        let x = self.num(p)?;
        let y = self.num(p)?;
        Ok(Point::new(x, y))
    }

    pub(super) fn bind(&mut self, e: &Expr, file: usize) -> Result<Expr, SceneError> {
        let scopes = &self.scopes;
        let lookup = |n: &str| scopes.iter().rev().find_map(|s| s.get(n).copied());
        let scene = &self.scene;
        let prefixes = &self.prefixes;
        let mut resolve = |name: &str, span: Range<usize>| -> Result<usize, SceneError> {
            let name = expand(name, span.clone(), file, &lookup)?;
            find_object(scene, prefixes, &name, file, span)
        };
        e.bind(file, &lookup, &mut resolve)
    }

    /// A name, with `{…}` parts evaluated.
    pub(super) fn name(&mut self, p: &mut Parser) -> Result<String, SceneError> {
        match p.peek() {
            Some(Token {
                tok: Tok::Word(w),
                span,
                ..
            }) if !w.contains('.') => {
                p.pos += 1;
                let lookup = |n: &str| self.lookup(n);
                expand(w, span.clone(), p_file(p), &lookup)
            }
            _ => Err(p.error("expected a name")),
        }
    }

    pub(super) fn full_name(&self, name: &str) -> String {
        match self.prefixes.last() {
            Some(pre) => format!("{pre}::{name}"),
            None => name.to_string(),
        }
    }

    /// An existing object, by name.
    pub(super) fn object(&mut self, p: &mut Parser) -> Result<usize, SceneError> {
        let at = p.here();
        let name = self.name(p)?;
        find_object(&self.scene, &self.prefixes, &name, p_file(p), at)
    }

    pub(super) fn string(&self, p: &mut Parser) -> Result<(String, Range<usize>), SceneError> {
        match p.peek() {
            Some(Token {
                tok: Tok::Str(s),
                span,
                ..
            }) => {
                p.pos += 1;
                Ok((s.clone(), span.clone()))
            }
            _ => Err(p.error("expected a string in double quotes")),
        }
    }

    pub(super) fn colour(&self, p: &mut Parser) -> Result<[f32; 4], SceneError> {
        match p.peek() {
            Some(Token {
                tok: Tok::Colour(c) | Tok::Word(c),
                span,
                ..
            }) => {
                let r = warpmorph_vector::parse_colour(c)
                    .map_err(|e| SceneError::at(p_file(p), span.clone(), e));
                p.pos += 1;
                r
            }
            _ => Err(p.error("expected a colour (#rrggbb or a CSS name)")),
        }
    }

    pub(super) fn ease(&self, p: &mut Parser) -> Result<Ease, SceneError> {
        let Some(Token {
            tok: Tok::Word(_),
            span,
            ..
        }) = p.peek().cloned()
        else {
            return Err(p.error("expected an ease (linear, smooth, bounce-out, …)"));
        };
        p.pos += 1;
        let mut end = span.end;
        if matches!(
            p.peek(),
            Some(Token {
                tok: Tok::Op('('),
                space_before: false,
                ..
            })
        ) {
            while let Some(t) = p.peek() {
                p.pos += 1;
                end = t.span.end;
                if t.tok == Tok::Op(')') {
                    break;
                }
            }
        }
        let text = &self.sources.text(p_file(p))[span.start..end];
        text.parse::<Ease>()
            .map_err(|e| SceneError::at(p_file(p), span.start..end, e.to_string()))
    }

    pub(super) fn optional_ease(&self, p: &mut Parser) -> Result<Ease, SceneError> {
        if self.maybe_word(p, "ease") {
            self.ease(p)
        } else {
            Ok(Ease::Linear)
        }
    }

    /// `frame N`, recorded for the range check.
    pub(super) fn frame(&mut self, p: &mut Parser) -> Result<f64, SceneError> {
        self.expect_word(p, "frame")?;
        let at = p.here();
        let f = self.num(p)?;
        self.frame_checks
            .push((f, (p_file(p), at.start..p.here().start.max(at.end))));
        Ok(f)
    }

    /// `from frame A to frame B`.
    pub(super) fn frames_from_to(&mut self, p: &mut Parser) -> Result<(f64, f64), SceneError> {
        self.expect_word(p, "from")?;
        let a = self.frame(p)?;
        self.expect_word(p, "to")?;
        Ok((a, self.frame(p)?))
    }
}

pub(super) fn starts_number(p: &Parser) -> bool {
    match p.peek() {
        Some(Token {
            tok: Tok::Num(_) | Tok::Op('('),
            ..
        }) => true,
        Some(Token {
            tok: Tok::Op('-'),
            space_before,
            ..
        }) => *space_before,
        Some(Token {
            tok: Tok::Word(w), ..
        }) => !matches!(w.as_str(), "at" | "from" | "ease" | "to"),
        _ => false,
    }
}

/// Whether a `set` or `change` keys a deformer (`set lattice L …`).
pub(super) fn is_deformer_key(p: &Parser) -> bool {
    matches!(p.peek(), Some(Token { tok: Tok::Word(w), .. }) if deformers::DEFORMER_KEYS.contains(&w.as_str()))
}

pub(super) fn p_file(p: &Parser) -> usize {
    p.file()
}

/// `dot{i}` with `{…}` parts evaluated (integers without a decimal point).
pub(super) fn expand(
    word: &str,
    span: Range<usize>,
    file: usize,
    lookup: &dyn Fn(&str) -> Option<f64>,
) -> Result<String, SceneError> {
    if !word.contains('{') {
        return Ok(word.to_string());
    }
    let mut out = String::new();
    let mut rest = word;
    let mut offset = span.start;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let mut depth = 0;
        let mut close = None;
        for (i, c) in rest[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        close = Some(open + i);
                        break;
                    }
                }
                _ => {}
            }
        }
        let close = close.ok_or_else(|| {
            SceneError::at(file, span.clone(), "a '{' in this name is never closed")
        })?;
        let inner = &rest[open + 1..close];
        let base = offset + open + 1;
        let toks = lex_line(file, base, inner)?;
        if toks.is_empty() {
            return Err(SceneError::at(
                file,
                base - 1..base + 1,
                "an empty '{}' in a name",
            ));
        }
        let mut p = Parser::new(&toks, file, base + inner.len());
        let e = p.expr()?;
        if let Some(t) = p.peek() {
            return Err(SceneError::at(
                file,
                t.span.clone(),
                "one expression goes between '{' and '}'",
            ));
        }
        let e = e.bind(file, lookup, &mut |_, s| {
            Err(SceneError::at(file, s, "a name cannot read properties"))
        })?;
        let v = e.eval(&Timeless).filter(|v| v.is_finite()).ok_or_else(|| {
            SceneError::at(
                file,
                base..base + inner.len(),
                "this part of the name has no finite value",
            )
        })?;
        out.push_str(&number_name(v));
        offset += close + 1;
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

pub(super) fn number_name(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

pub(super) fn find_object(
    scene: &Scene,
    prefixes: &[String],
    name: &str,
    file: usize,
    span: Range<usize>,
) -> Result<usize, SceneError> {
    for pre in prefixes.iter().rev() {
        if let Some(id) = scene.find(&format!("{pre}::{name}")) {
            return Ok(id);
        }
    }
    if let Some(id) = scene.find(name) {
        return Ok(id);
    }
    let e = SceneError::at(file, span, format!("unknown object '{name}'"));
    Err(
        match closest(name, scene.objects.iter().map(|o| o.name.as_str())) {
            Some(c) => e.label(format!("did you mean '{c}'?")),
            None => e.label("objects are defined before they are animated"),
        },
    )
}
