//! Expressions of the scene language: numbers, variables, `pi`, `frame`, `t`, property
//! references (`ball.x`), `+ - * / ^` (^ binds tightest and to the right), unary minus,
//! parentheses and the functions below.
//!
//! An expression ends where no operator joins it to the next token, and a `+` or `-` with a
//! space before it and none after starts a new argument: `by 0 -40` is two arguments,
//! `10 + i * 20 60` is two, `10 -2` is two, `10 - 2` is one.

use super::error::SceneError;
use super::lex::{Tok, Token};
use std::ops::Range;

/// A property an expression can read from an object (its value at the current frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RefProp {
    /// Position x.
    X,
    /// Position y.
    Y,
    /// Rotation, degrees.
    Rotation,
    /// Scale (x factor).
    Scale,
    /// Opacity.
    Opacity,
}

impl RefProp {
    fn parse(s: &str) -> Option<RefProp> {
        Some(match s {
            "x" => RefProp::X,
            "y" => RefProp::Y,
            "rotation" => RefProp::Rotation,
            "scale" => RefProp::Scale,
            "opacity" => RefProp::Opacity,
            _ => return None,
        })
    }

    /// Its name in scripts.
    pub fn name(self) -> &'static str {
        match self {
            RefProp::X => "x",
            RefProp::Y => "y",
            RefProp::Rotation => "rotation",
            RefProp::Scale => "scale",
            RefProp::Opacity => "opacity",
        }
    }
}

/// The built-in functions, with their argument counts.
const FUNCS: [(&str, usize); 17] = [
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("asin", 1),
    ("acos", 1),
    ("atan2", 2),
    ("sqrt", 1),
    ("abs", 1),
    ("min", 2),
    ("max", 2),
    ("floor", 1),
    ("ceil", 1),
    ("round", 1),
    ("clamp", 3),
    ("lerp", 3),
    ("rand", 1),
    ("atan", 1),
];

/// Words of commands, never variables: an expression that meets one is missing a value.
pub const KEYWORDS: [&str; 9] = [
    "at",
    "from",
    "to",
    "by",
    "by-factor",
    "ease",
    "along",
    "orient",
    "pivot",
];

/// Deepest nesting of parentheses and operators an expression may have.
const MAX_DEPTH: usize = 64;

/// An expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// A variable (of `let`, `repeat` or a `def`'s parameters), replaced by its value when bound.
    Var(String, Range<usize>),
    /// The frame number.
    Frame,
    /// frame / (frames - 1).
    T,
    /// An object's property at the current frame; `obj` is the name as written, `id` the
    /// object once resolved.
    Ref {
        /// The object's name (may hold `{…}` parts until bound).
        obj: String,
        /// Which property.
        prop: RefProp,
        /// The object, once resolved.
        id: Option<usize>,
        /// Where it is written.
        span: Range<usize>,
    },
    /// -e.
    Neg(Box<Expr>),
    /// a op b.
    Bin(char, Box<Expr>, Box<Expr>),
    /// f(args).
    Call(&'static str, Vec<Expr>),
}

/// Reads expressions from a line's tokens.
pub struct Parser<'a> {
    toks: &'a [Token],
    /// The next token.
    pub pos: usize,
    file: usize,
    /// Where the line ends (for "expected … at the end of the line").
    pub end: usize,
}

impl<'a> Parser<'a> {
    /// A parser of `toks` (of file `file`) from the first token.
    pub fn new(toks: &'a [Token], file: usize, end: usize) -> Parser<'a> {
        Parser {
            toks,
            pos: 0,
            file,
            end,
        }
    }

    /// The file the tokens are of.
    pub fn file(&self) -> usize {
        self.file
    }

    /// The next token, if any.
    pub fn peek(&self) -> Option<&'a Token> {
        self.toks.get(self.pos)
    }

    /// The span of the next token, or of the line's end.
    pub fn here(&self) -> Range<usize> {
        self.peek()
            .map_or(self.end..self.end + 1, |t| t.span.clone())
    }

    /// An error at the next token (or the line's end).
    pub fn error(&self, message: impl Into<String>) -> SceneError {
        let message = message.into();
        match self.peek() {
            Some(_) => SceneError::at(self.file, self.here(), message),
            None => SceneError::at(
                self.file,
                self.here(),
                format!("{message}, at the end of the line"),
            ),
        }
    }

    /// One expression.
    pub fn expr(&mut self) -> Result<Expr, SceneError> {
        self.additive(0)
    }

    fn deeper(&self, depth: usize) -> Result<usize, SceneError> {
        if depth >= MAX_DEPTH {
            Err(self.error(format!("expression nested more than {MAX_DEPTH} deep")))
        } else {
            Ok(depth + 1)
        }
    }

    fn additive(&mut self, depth: usize) -> Result<Expr, SceneError> {
        let depth = self.deeper(depth)?;
        let mut e = self.multiplicative(depth)?;
        while let Some(t) = self.peek() {
            let Tok::Op(op @ ('+' | '-')) = t.tok else {
                break;
            };
            if t.space_before && !t.space_after {
                // "by 0 -40": a new argument.
                break;
            }
            self.pos += 1;
            let r = self.multiplicative(depth)?;
            e = Expr::Bin(op, Box::new(e), Box::new(r));
        }
        Ok(e)
    }

    fn multiplicative(&mut self, depth: usize) -> Result<Expr, SceneError> {
        let depth = self.deeper(depth)?;
        let mut e = self.unary(depth)?;
        while let Some(t) = self.peek() {
            let Tok::Op(op @ ('*' | '/')) = t.tok else {
                break;
            };
            self.pos += 1;
            let r = self.unary(depth)?;
            e = Expr::Bin(op, Box::new(e), Box::new(r));
        }
        Ok(e)
    }

    fn power(&mut self, depth: usize) -> Result<Expr, SceneError> {
        let depth = self.deeper(depth)?;
        let base = self.primary(depth)?;
        if let Some(Token {
            tok: Tok::Op('^'), ..
        }) = self.peek()
        {
            self.pos += 1;
            // The exponent may carry its sign: 2^-1.
            let exp = self.unary(depth)?;
            return Ok(Expr::Bin('^', Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    fn unary(&mut self, depth: usize) -> Result<Expr, SceneError> {
        let depth = self.deeper(depth)?;
        if let Some(Token {
            tok: Tok::Op('-'), ..
        }) = self.peek()
        {
            self.pos += 1;
            return Ok(Expr::Neg(Box::new(self.unary(depth)?)));
        }
        self.power(depth)
    }

    fn primary(&mut self, depth: usize) -> Result<Expr, SceneError> {
        let Some(t) = self.peek() else {
            return Err(self.error("expected a number or an expression"));
        };
        match &t.tok {
            Tok::Num(v) => {
                self.pos += 1;
                Ok(Expr::Num(*v))
            }
            Tok::Op('(') => {
                self.pos += 1;
                let e = self.additive(depth)?;
                self.expect_op(')')?;
                Ok(e)
            }
            Tok::Word(w) => {
                let span = t.span.clone();
                self.pos += 1;
                if let Some(&(name, arity)) = FUNCS.iter().find(|f| f.0 == w) {
                    if !matches!(
                        self.peek(),
                        Some(Token {
                            tok: Tok::Op('('),
                            ..
                        })
                    ) {
                        return Err(SceneError::at(
                            self.file,
                            span,
                            format!("'{name}' is a function: write {name}(…)"),
                        ));
                    }
                    self.pos += 1;
                    let mut args = vec![self.additive(depth)?];
                    while matches!(
                        self.peek(),
                        Some(Token {
                            tok: Tok::Op(','),
                            ..
                        })
                    ) {
                        self.pos += 1;
                        args.push(self.additive(depth)?);
                    }
                    self.expect_op(')')?;
                    if args.len() != arity {
                        return Err(SceneError::at(
                            self.file,
                            span,
                            format!("{name} takes {arity} argument(s), not {}", args.len()),
                        ));
                    }
                    return Ok(Expr::Call(name, args));
                }
                if KEYWORDS.contains(&w.as_str()) {
                    return Err(SceneError::at(
                        self.file,
                        span,
                        format!("expected a number or an expression, found '{w}'"),
                    ));
                }
                match w.as_str() {
                    "pi" => return Ok(Expr::Num(std::f64::consts::PI)),
                    "frame" => return Ok(Expr::Frame),
                    "t" => return Ok(Expr::T),
                    _ => {}
                }
                if let Some((obj, prop)) = split_ref(w) {
                    let Some(prop) = RefProp::parse(prop) else {
                        return Err(SceneError::at(
                            self.file,
                            span,
                            format!("'{prop}' is not a property an expression can read (use x, y, rotation, scale or opacity)"),
                        ));
                    };
                    return Ok(Expr::Ref {
                        obj: obj.to_string(),
                        prop,
                        id: None,
                        span,
                    });
                }
                Ok(Expr::Var(w.clone(), span))
            }
            _ => Err(self.error("expected a number or an expression")),
        }
    }

    /// Consumes the operator `c` or fails.
    pub fn expect_op(&mut self, c: char) -> Result<(), SceneError> {
        match self.peek() {
            Some(Token {
                tok: Tok::Op(d), ..
            }) if *d == c => {
                self.pos += 1;
                Ok(())
            }
            _ => Err(self.error(format!("expected '{c}'"))),
        }
    }
}

/// `name.prop` split at its last dot (outside `{…}` parts).
fn split_ref(w: &str) -> Option<(&str, &str)> {
    let mut depth = 0usize;
    let mut last = None;
    for (i, c) in w.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            '.' if depth == 0 => last = Some(i),
            _ => {}
        }
    }
    last.map(|i| (&w[..i], &w[i + 1..]))
}

/// Finds the object a reference names (the name as written, where it is written).
pub type Resolver<'a> = dyn FnMut(&str, Range<usize>) -> Result<usize, SceneError> + 'a;

/// What an expression may read while it is evaluated.
pub trait Context {
    /// The frame, or an error if the expression is evaluated outside of time.
    fn frame(&self) -> Option<f64>;
    /// frame / (frames - 1).
    fn t(&self) -> Option<f64>;
    /// A property of object `id` at the current frame.
    fn property(&self, id: usize, prop: RefProp) -> f64;
}

impl Expr {
    /// Whether the expression reads the frame (directly or through a reference).
    pub fn uses_time(&self) -> bool {
        match self {
            Expr::Frame | Expr::T | Expr::Ref { .. } => true,
            Expr::Num(_) | Expr::Var(..) => false,
            Expr::Neg(e) => e.uses_time(),
            Expr::Bin(_, a, b) => a.uses_time() || b.uses_time(),
            Expr::Call(_, args) => args.iter().any(Expr::uses_time),
        }
    }

    /// The objects referenced, with their properties and spans.
    pub fn refs(&self, out: &mut Vec<(usize, RefProp, Range<usize>)>) {
        match self {
            Expr::Ref {
                id: Some(id),
                prop,
                span,
                ..
            } => out.push((*id, *prop, span.clone())),
            Expr::Neg(e) => e.refs(out),
            Expr::Bin(_, a, b) => {
                a.refs(out);
                b.refs(out);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.refs(out)),
            _ => {}
        }
    }

    /// The expression with variables replaced by their values (`lookup`), and references
    /// resolved (`resolve` gets the written name, returns the object). Fails on an unknown
    /// variable.
    pub fn bind(
        &self,
        file: usize,
        lookup: &dyn Fn(&str) -> Option<f64>,
        resolve: &mut Resolver,
    ) -> Result<Expr, SceneError> {
        Ok(match self {
            Expr::Var(name, span) => match lookup(name) {
                Some(v) => Expr::Num(v),
                None => {
                    return Err(SceneError::at(
                        file,
                        span.clone(),
                        format!("unknown variable '{name}'"),
                    )
                    .label("not defined by let, repeat or a def's parameters"))
                }
            },
            Expr::Ref {
                obj, prop, span, ..
            } => Expr::Ref {
                obj: obj.clone(),
                prop: *prop,
                id: Some(resolve(obj, span.clone())?),
                span: span.clone(),
            },
            Expr::Neg(e) => Expr::Neg(Box::new(e.bind(file, lookup, resolve)?)),
            Expr::Bin(op, a, b) => Expr::Bin(
                *op,
                Box::new(a.bind(file, lookup, resolve)?),
                Box::new(b.bind(file, lookup, resolve)?),
            ),
            Expr::Call(f, args) => Expr::Call(
                f,
                args.iter()
                    .map(|a| a.bind(file, lookup, resolve))
                    .collect::<Result<_, _>>()?,
            ),
            e => e.clone(),
        })
    }

    /// The value, reading the frame and properties from `ctx`; `None` where the expression
    /// needs time and `ctx` has none, or reads an unbound variable.
    pub fn eval(&self, ctx: &dyn Context) -> Option<f64> {
        Some(match self {
            Expr::Num(v) => *v,
            Expr::Var(..) => return None,
            Expr::Frame => ctx.frame()?,
            Expr::T => ctx.t()?,
            Expr::Ref { id, prop, .. } => ctx.property((*id)?, *prop),
            Expr::Neg(e) => -e.eval(ctx)?,
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.eval(ctx)?, b.eval(ctx)?);
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            Expr::Call(f, args) => {
                let mut v = [0.0; 3];
                for (slot, a) in v.iter_mut().zip(args) {
                    *slot = a.eval(ctx)?;
                }
                call(f, v)
            }
        })
    }
}

fn call(f: &str, v: [f64; 3]) -> f64 {
    match f {
        "sin" => v[0].sin(),
        "cos" => v[0].cos(),
        "tan" => v[0].tan(),
        "asin" => v[0].asin(),
        "acos" => v[0].acos(),
        "atan" => v[0].atan(),
        "atan2" => v[0].atan2(v[1]),
        "sqrt" => v[0].sqrt(),
        "abs" => v[0].abs(),
        "min" => v[0].min(v[1]),
        "max" => v[0].max(v[1]),
        "floor" => v[0].floor(),
        "ceil" => v[0].ceil(),
        "round" => v[0].round(),
        "clamp" => v[0].max(v[1]).min(v[2]),
        "lerp" => v[0] + (v[1] - v[0]) * v[2],
        "rand" => rand(v[0]),
        _ => f64::NAN,
    }
}

/// A number in [0, 1) that depends only on `seed` (splitmix64 of its bits).
pub fn rand(seed: f64) -> f64 {
    let mut z = seed.to_bits().wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A context with no time: expressions that read the frame cannot be evaluated in it.
pub struct Timeless;

impl Context for Timeless {
    fn frame(&self) -> Option<f64> {
        None
    }
    fn t(&self) -> Option<f64> {
        None
    }
    fn property(&self, _: usize, _: RefProp) -> f64 {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lex::lex;

    fn parse_all(s: &str) -> Vec<Expr> {
        let l = lex(0, s).unwrap();
        let toks = &l[0].tokens;
        let mut p = Parser::new(toks, 0, s.len());
        let mut out = Vec::new();
        while p.peek().is_some() {
            out.push(p.expr().unwrap());
        }
        out
    }

    fn value(e: &Expr) -> f64 {
        e.bind(0, &|n| (n == "i").then_some(3.0), &mut |_, _| Ok(0))
            .unwrap()
            .eval(&Timeless)
            .unwrap()
    }

    #[test]
    fn precedence_and_the_argument_rule() {
        let v: Vec<f64> = parse_all("10 + i * 20 60").iter().map(value).collect();
        assert_eq!(v, [70.0, 60.0]);
        let v: Vec<f64> = parse_all("0 -40").iter().map(value).collect();
        assert_eq!(v, [0.0, -40.0]);
        let v: Vec<f64> = parse_all("10 - 2 10-2 -2^2 2^3^2 (1+2)*3")
            .iter()
            .map(value)
            .collect();
        assert_eq!(v, [8.0, 8.0, -4.0, 512.0, 9.0]);
        let v: Vec<f64> = parse_all("min(3, i) clamp(5, 0, 4) lerp(0, 10, 0.25) atan2(1, 1)*4")
            .iter()
            .map(value)
            .collect();
        assert_eq!(v, [3.0, 4.0, 2.5, std::f64::consts::PI]);
    }

    #[test]
    fn rand_is_deterministic_and_in_range() {
        assert_eq!(rand(7.0), rand(7.0));
        assert_ne!(rand(7.0), rand(8.0));
        assert!((0..1000).all(|i| (0.0..1.0).contains(&rand(i as f64))));
    }

    #[test]
    fn time_needs_a_context_with_time() {
        let e = &parse_all("sin(frame * pi / 30)")[0];
        assert!(e.uses_time());
        assert_eq!(e.eval(&Timeless), None);
    }
}
