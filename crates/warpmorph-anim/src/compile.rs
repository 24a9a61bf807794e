//! From script text to a [`Scene`]: lines are grouped into blocks by `{ … }`, then elaborated
//! with the script's variables: `let`, `repeat`, `def`/`use` and `include` expand, names with
//! `{…}` parts are built from values, and every other command adds an object or an event to a
//! track. Frames are checked against `frames`, keys against each other, drives for reference
//! cycles.

use super::error::{closest, SceneError, Sources};
use super::expr::{Expr, Parser, Timeless};
use super::lex::{lex, lex_line, Line, Tok, Token};
use super::scene::{colour_value, Kind, Prop, Scene, MAX_FRAMES, MAX_SIDE};
use super::track::{Event, Place, Target, Via};
use std::collections::{BTreeMap, HashMap};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use warpmorph_core::ease::Ease;
use warpmorph_core::geom::Point;
use warpmorph_vector::paint::{Paint, StrokeStyle};
use warpmorph_vector::tween::MotionPath;
use warpmorph_vector::{Shape, Style, Subpath};

mod nodes;

/// Most commands a script may expand to (after repeats, defs and includes).
pub const MAX_COMMANDS: usize = 1_000_000;

/// Deepest nesting of includes.
const MAX_INCLUDE_DEPTH: usize = 16;

/// A script compiled: the scene, the files it read (for errors) and what it warns about.
///
/// ```
/// let script = "canvas 64 32\nframes 11\nshape box rect 0 8 16 16 fill #ff0000\n\
///               change position box to 56 16 from frame 0 to frame 10\n";
/// let c = warpmorph_anim::compile_str("box.wm", script, std::path::Path::new(".")).unwrap();
/// assert_eq!((c.scene.width, c.scene.height), (64, 32));
/// assert!(c.warnings.is_empty());
/// assert_eq!(c.lines[0], "box.wm:3");
/// ```
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The scene.
    pub scene: Scene,
    /// The script and its includes.
    pub sources: Sources,
    /// Commands after expansion.
    pub commands: usize,
    /// Warnings (unsupported SVG content), once each.
    pub warnings: Vec<String>,
    /// Source line of each object's definition, as `file:line`.
    pub lines: Vec<String>,
}

/// A script error with the files needed to show it.
///
/// ```
/// let e = warpmorph_anim::compile_str("s.wm", "canvas 8 8\nset position bal 1 2 at frame 0\n", std::path::Path::new("."))
///     .unwrap_err();
/// let text = e.to_string();
/// assert!(text.starts_with("s.wm:2:14: unknown object 'bal'"), "{text}");
/// ```
#[derive(Clone, Debug)]
pub struct ScriptError {
    /// The error.
    pub error: Box<SceneError>,
    /// The files.
    pub sources: Sources,
}

impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.error.render(&self.sources))
    }
}

impl std::error::Error for ScriptError {}

/// A line with the block it opens.
#[derive(Clone, Debug)]
struct Block {
    file: usize,
    tokens: Vec<Token>,
    body: Option<Vec<Block>>,
}

/// Groups lines into blocks: a line ending in `{` opens one, a line `}` closes it.
fn blocks(file: usize, lines: Vec<Line>) -> Result<Vec<Block>, SceneError> {
    let mut stack: Vec<(Block, Vec<Block>)> = Vec::new();
    let mut top = Vec::new();
    for line in lines {
        let mut tokens = line.tokens;
        if tokens[0].tok == Tok::Close {
            if tokens.len() > 1 {
                return Err(SceneError::at(
                    file,
                    tokens[1].span.clone(),
                    "a '}' stands alone on its line",
                ));
            }
            let Some((mut head, body)) = stack.pop() else {
                return Err(SceneError::at(
                    file,
                    tokens[0].span.clone(),
                    "this '}' closes no block",
                ));
            };
            head.body = Some(body);
            match stack.last_mut() {
                Some((_, b)) => b.push(head),
                None => top.push(head),
            }
            continue;
        }
        if let Some(t) = tokens
            .iter()
            .take(tokens.len() - 1)
            .find(|t| matches!(t.tok, Tok::Open | Tok::Close))
        {
            return Err(SceneError::at(
                file,
                t.span.clone(),
                "a block's '{' ends its line and its '}' stands on a line of its own",
            ));
        }
        let opens = tokens.last().is_some_and(|t| t.tok == Tok::Open);
        if opens {
            tokens.pop();
        }
        let b = Block {
            file,
            tokens,
            body: None,
        };
        if opens {
            stack.push((b, Vec::new()));
        } else {
            match stack.last_mut() {
                Some((_, body)) => body.push(b),
                None => top.push(b),
            }
        }
    }
    if let Some((head, _)) = stack.pop() {
        let span = head.tokens.first().map_or(0..1, |t| t.span.clone());
        return Err(SceneError::at(
            file,
            span,
            "this block is never closed (no '}')",
        ));
    }
    Ok(top)
}

/// Compiles the script file at `path` (includes and files relative to it).
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("dot.wm");
/// std::fs::write(&path, "canvas 16 16\nshape dot circle 8 8 r 4 fill #000000\n").unwrap();
/// let c = warpmorph_anim::compile_file(&path).unwrap();
/// assert_eq!(c.scene.objects.len(), 1);
/// assert!(warpmorph_anim::compile_file(&dir.path().join("missing.wm")).is_err());
/// ```
pub fn compile_file(path: &Path) -> Result<Compiled, ScriptError> {
    let mut sources = Sources::default();
    let name = warpmorph_core::fmt::display_name(path);
    let text = match std::fs::read(path) {
        Ok(b) => match String::from_utf8(b) {
            Ok(t) => t,
            Err(_) => {
                let f = sources.add(name, String::new());
                return Err(ScriptError {
                    error: Box::new(SceneError::at(f, 0..0, "the script is not UTF-8 text")),
                    sources,
                });
            }
        },
        Err(e) => {
            let f = sources.add(name, String::new());
            return Err(ScriptError {
                error: Box::new(SceneError::at(
                    f,
                    0..0,
                    format!("cannot read the script: {e}"),
                )),
                sources,
            });
        }
    };
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    compile_text(&name, text, &dir, sources)
}

/// Compiles script `text` named `name`, with files relative to `dir`.
///
/// ```
/// let script = "canvas 64 32\nframes 11\nshape box rect 0 8 16 16 fill #ff0000\n\
///               change position box to 56 16 from frame 0 to frame 10\n";
/// let c = warpmorph_anim::compile_str("box.wm", script, std::path::Path::new(".")).unwrap();
/// assert_eq!(c.scene.frames, 11);
/// let e = warpmorph_anim::compile_str("bad.wm", "canvas 64 32\nshape b rect 0 0 4 4 fil red\n", std::path::Path::new("."));
/// assert!(e.unwrap_err().to_string().contains("bad.wm:2"));
/// ```
pub fn compile_str(name: &str, text: &str, dir: &Path) -> Result<Compiled, ScriptError> {
    compile_text(name, text.to_string(), dir, Sources::default())
}

/// [`compile_str`] allowing at most `max_commands` commands after expansion (tests, services).
///
/// ```
/// let many = "canvas 8 8\nrepeat i 0 100 {\n  shape s{i} rect 0 0 1 1 fill #000000\n}\n";
/// let e = warpmorph_anim::compile_str_limited("many.wm", many, std::path::Path::new("."), 10);
/// assert!(e.is_err());
/// ```
pub fn compile_str_limited(
    name: &str,
    text: &str,
    dir: &Path,
    max_commands: usize,
) -> Result<Compiled, ScriptError> {
    compile_limited(
        name,
        text.to_string(),
        dir,
        Sources::default(),
        max_commands,
    )
}

fn compile_text(
    name: &str,
    text: String,
    dir: &Path,
    sources: Sources,
) -> Result<Compiled, ScriptError> {
    compile_limited(name, text, dir, sources, MAX_COMMANDS)
}

fn compile_limited(
    name: &str,
    text: String,
    dir: &Path,
    mut sources: Sources,
    max_commands: usize,
) -> Result<Compiled, ScriptError> {
    let file = sources.add(name.to_string(), text);
    let mut cx = Cx {
        scene: Scene::new(640, 360, 60),
        dirs: vec![dir.to_path_buf()],
        scopes: vec![HashMap::new()],
        defs: HashMap::new(),
        prefixes: Vec::new(),
        parent: None,
        commands: 0,
        frame_checks: Vec::new(),
        header: HashMap::new(),
        include_depth: 0,
        warnings: Vec::new(),
        drives: Vec::new(),
        max_commands,
        images: HashMap::new(),
        svgs: HashMap::new(),
        image_paths: HashMap::new(),
        key_events: BTreeMap::new(),
        morph_lines: BTreeMap::new(),
        deformer_files: HashMap::new(),
        set_places: Vec::new(),
        sources,
    };
    let result = (|| {
        let lines = lex(file, cx.sources.text(file))?;
        let top = blocks(file, lines)?;
        cx.run(&top)?;
        cx.check_frames()?;
        cx.check_cycles()?;
        cx.finish_nodes()?;
        cx.scene.finish()
    })();
    match result {
        Ok(()) => {
            let lines = cx
                .scene
                .objects
                .iter()
                .map(|o| cx.line_of(&o.place))
                .collect();
            Ok(Compiled {
                scene: cx.scene,
                sources: cx.sources,
                commands: cx.commands,
                warnings: cx.warnings,
                lines,
            })
        }
        Err(error) => Err(ScriptError {
            error: Box::new(error),
            sources: cx.sources,
        }),
    }
}

struct Cx {
    scene: Scene,
    sources: Sources,
    /// Directory of each file, for relative names.
    dirs: Vec<PathBuf>,
    scopes: Vec<HashMap<String, f64>>,
    defs: HashMap<String, (Vec<String>, Vec<Block>, Place)>,
    /// Instance names of the `use`s being expanded, outermost first.
    prefixes: Vec<String>,
    parent: Option<usize>,
    commands: usize,
    frame_checks: Vec<(f64, Place)>,
    header: HashMap<&'static str, Place>,
    include_depth: usize,
    warnings: Vec<String>,
    /// Drives: (object, property, place), for the cycle check.
    drives: Vec<(usize, Prop, Place)>,
    max_commands: usize,
    /// Files read so far, by path: each is decoded once.
    images: HashMap<PathBuf, Arc<image::RgbaImage>>,
    svgs: HashMap<PathBuf, Arc<warpmorph_vector::Drawing>>,
    /// The file of each image object.
    image_paths: HashMap<usize, PathBuf>,
    /// `key` lines per shape object, put in frame order at the end.
    key_events: BTreeMap<usize, Vec<super::content::KeyEvent>>,
    /// `morph` lines per image object, chained in frame order at the end.
    morph_lines: BTreeMap<usize, Vec<nodes::MorphLine>>,
    /// Key sets of deformers read so far, by (deformer, file).
    deformer_files: HashMap<(usize, PathBuf), usize>,
    /// Where each key set of each deformer is named: (deformer, set, place).
    set_places: Vec<(usize, usize, Place)>,
}

const COMMANDS: [&str; 24] = [
    "canvas",
    "background",
    "frames",
    "fps",
    "let",
    "shape",
    "image",
    "group",
    "repeat",
    "def",
    "use",
    "include",
    "set",
    "change",
    "move",
    "drive",
    "key",
    "morph",
    "lattice",
    "ffd",
    "bend",
    "pull",
    "rubber",
    "simulate",
];

fn number_name(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

impl Cx {
    fn lookup(&self, name: &str) -> Option<f64> {
        self.scopes.iter().rev().find_map(|s| s.get(name).copied())
    }

    fn run(&mut self, blocks: &[Block]) -> Result<(), SceneError> {
        for b in blocks {
            self.commands += 1;
            if self.commands > self.max_commands {
                let span = b.tokens[0].span.clone();
                return Err(SceneError::at(
                    b.file,
                    span,
                    format!(
                        "the script expands to more than {} commands",
                        self.max_commands
                    ),
                ));
            }
            self.command(b)?;
        }
        Ok(())
    }

    fn end_of(&self, b: &Block) -> usize {
        b.tokens.last().map_or(0, |t| t.span.end)
    }

    fn command(&mut self, b: &Block) -> Result<(), SceneError> {
        let file = b.file;
        let mut p = Parser::new(&b.tokens, file, self.end_of(b));
        let Some(Token {
            tok: Tok::Word(cmd),
            span,
            ..
        }) = p.peek().cloned()
        else {
            return Err(p.error("expected a command (shape, group, set, change, …)"));
        };
        p.pos += 1;
        let place: Place = (file, span.clone());
        if b.body.is_some() && !matches!(cmd.as_str(), "group" | "repeat" | "def") {
            return Err(SceneError::at(
                file,
                span,
                format!("'{cmd}' does not open a block"),
            ));
        }
        match cmd.as_str() {
            "canvas" => {
                self.once("canvas", &place)?;
                let w = self.side(&mut p)?;
                let h = self.side(&mut p)?;
                (self.scene.width, self.scene.height) = (w, h);
            }
            "background" => {
                self.once("background", &place)?;
                self.scene.background = Some(self.colour(&mut p)?);
            }
            "frames" => {
                self.once("frames", &place)?;
                let at = p.here();
                let n = self.num(&mut p)?;
                if !(n >= 1.0 && n <= MAX_FRAMES as f64 && n.fract() == 0.0) {
                    return Err(SceneError::at(
                        file,
                        at,
                        format!("frames takes a whole number from 1 to {MAX_FRAMES}"),
                    ));
                }
                self.scene.frames = n as usize;
            }
            "fps" => {
                self.once("fps", &place)?;
                let at = p.here();
                let f = self.num(&mut p)?;
                if !(f > 0.0 && f <= 1000.0) {
                    return Err(SceneError::at(
                        file,
                        at,
                        "fps takes a number above 0, at most 1000",
                    ));
                }
                self.scene.fps = f;
            }
            "let" => {
                let (name, at) = self.plain_word(&mut p, "a variable name")?;
                if matches!(name.as_str(), "frame" | "t" | "pi")
                    || super::expr::KEYWORDS.contains(&name.as_str())
                {
                    return Err(SceneError::at(
                        file,
                        at,
                        format!("'{name}' is built in and cannot be set"),
                    ));
                }
                p.expect_op('=')?;
                let v = self.num(&mut p)?;
                self.end(&p)?;
                self.scopes.last_mut().expect("a scope").insert(name, v);
                return Ok(());
            }
            "shape" => self.shape(&mut p, place)?,
            "image" => self.image(&mut p, place)?,
            "group" => {
                let name = self.name(&mut p)?;
                let pivot = if self.maybe_word(&mut p, "pivot") {
                    Some(self.point(&mut p)?)
                } else {
                    None
                };
                self.end(&p)?;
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
                return r;
            }
            "repeat" => {
                let (var, _) = self.plain_word(&mut p, "the loop's variable")?;
                self.expect_word(&mut p, "from")?;
                let a = self.num(&mut p)?;
                self.expect_word(&mut p, "to")?;
                let bv = self.num(&mut p)?;
                self.end(&p)?;
                let Some(body) = &b.body else {
                    return Err(p.error("repeat opens a block: end the line with '{'"));
                };
                if (bv - a).abs() > self.max_commands as f64 {
                    return Err(SceneError::at(
                        file,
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
                return Ok(());
            }
            "def" => {
                let (name, _) = self.plain_word(&mut p, "the definition's name")?;
                let mut params = Vec::new();
                if matches!(
                    p.peek(),
                    Some(Token {
                        tok: Tok::Op('('),
                        ..
                    })
                ) {
                    p.pos += 1;
                    loop {
                        if matches!(
                            p.peek(),
                            Some(Token {
                                tok: Tok::Op(')'),
                                ..
                            })
                        ) {
                            p.pos += 1;
                            break;
                        }
                        let (w, _) = self.plain_word(&mut p, "a parameter name")?;
                        params.push(w);
                        match p.peek() {
                            Some(Token {
                                tok: Tok::Op(','), ..
                            }) => p.pos += 1,
                            Some(Token {
                                tok: Tok::Op(')'), ..
                            }) => {}
                            _ => return Err(p.error("expected ',' or ')'")),
                        }
                    }
                }
                self.end(&p)?;
                let Some(body) = &b.body else {
                    return Err(p.error("def opens a block: end the line with '{'"));
                };
                if let Some((_, _, other)) = self.defs.get(&name) {
                    return Err(
                        SceneError::at(file, span, format!("'{name}' is already defined")).also(
                            other.0,
                            other.1.clone(),
                            "first defined here",
                        ),
                    );
                }
                self.defs.insert(name, (params, body.clone(), place));
                return Ok(());
            }
            "use" => {
                let (def, def_span) = self.plain_word(&mut p, "the name of a def")?;
                let instance = self.name(&mut p)?;
                let mut args = Vec::new();
                if matches!(
                    p.peek(),
                    Some(Token {
                        tok: Tok::Op('('),
                        ..
                    })
                ) {
                    p.pos += 1;
                    if !matches!(
                        p.peek(),
                        Some(Token {
                            tok: Tok::Op(')'),
                            ..
                        })
                    ) {
                        loop {
                            args.push(self.num(&mut p)?);
                            match p.peek() {
                                Some(Token {
                                    tok: Tok::Op(','), ..
                                }) => p.pos += 1,
                                _ => break,
                            }
                        }
                    }
                    p.expect_op(')')?;
                }
                self.end(&p)?;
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
                        span,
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
                return r;
            }
            "include" => {
                let (rel, at) = self.string(&mut p)?;
                self.end(&p)?;
                if self.include_depth >= MAX_INCLUDE_DEPTH {
                    return Err(SceneError::at(file, at, format!("includes nest more than {MAX_INCLUDE_DEPTH} deep (does a file include itself?)")));
                }
                let path = self.dirs[file].join(&rel);
                let text = std::fs::read(&path)
                    .map_err(|e| {
                        SceneError::at(file, at.clone(), format!("cannot read '{rel}': {e}"))
                    })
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
                return r;
            }
            "set" => self.set(&mut p, place)?,
            "change" => self.change(&mut p, place)?,
            "move" => self.motion(&mut p, place)?,
            "drive" => self.drive(&mut p, place)?,
            "key" => self.key(&mut p, place)?,
            "morph" => self.morph(&mut p, place)?,
            c @ ("lattice" | "ffd" | "bend" | "pull" | "rubber" | "simulate") => {
                self.deformer(c, &mut p, place)?
            }
            other => {
                let e = SceneError::at(file, span, format!("unknown command '{other}'"));
                return Err(match closest(other, COMMANDS.into_iter()) {
                    Some(c) => e.label(format!("did you mean '{c}'?")),
                    None => e.label("expected a command: shape, image, group, set, change, move, drive, let, repeat, …"),
                });
            }
        }
        self.end(&p)
    }

    fn once(&mut self, what: &'static str, place: &Place) -> Result<(), SceneError> {
        if let Some(other) = self.header.get(what) {
            return Err(SceneError::at(
                place.0,
                place.1.clone(),
                format!("'{what}' is given twice"),
            )
            .also(other.0, other.1.clone(), "first given here"));
        }
        if self.parent.is_some() || self.scopes.len() > 1 {
            return Err(SceneError::at(
                place.0,
                place.1.clone(),
                format!("'{what}' belongs at the top of the script, outside blocks"),
            ));
        }
        self.header.insert(what, place.clone());
        Ok(())
    }

    fn side(&mut self, p: &mut Parser) -> Result<u32, SceneError> {
        let at = p.here();
        let v = self.num(p)?;
        if !(v >= 1.0 && v <= MAX_SIDE as f64 && v.fract() == 0.0) {
            return Err(SceneError::at(
                p_file(p),
                at,
                format!("a canvas side is a whole number from 1 to {MAX_SIDE}"),
            ));
        }
        Ok(v as u32)
    }

    /// The rest of the line must be empty.
    fn end(&self, p: &Parser) -> Result<(), SceneError> {
        match p.peek() {
            None => Ok(()),
            Some(t) => Err(SceneError::at(
                p_file(p),
                t.span.clone(),
                "unexpected text: the command ends before it",
            )),
        }
    }

    fn maybe_word(&self, p: &mut Parser, w: &str) -> bool {
        if matches!(p.peek(), Some(Token { tok: Tok::Word(x), .. }) if x == w) {
            p.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect_word(&self, p: &mut Parser, w: &str) -> Result<(), SceneError> {
        if self.maybe_word(p, w) {
            Ok(())
        } else {
            Err(p.error(format!("expected '{w}'")))
        }
    }

    fn plain_word(&self, p: &mut Parser, what: &str) -> Result<(String, Range<usize>), SceneError> {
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
    fn num(&mut self, p: &mut Parser) -> Result<f64, SceneError> {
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

    fn point(&mut self, p: &mut Parser) -> Result<Point, SceneError> {
        let x = self.num(p)?;
        let y = self.num(p)?;
        Ok(Point::new(x, y))
    }

    fn bind(&mut self, e: &Expr, file: usize) -> Result<Expr, SceneError> {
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
    fn name(&mut self, p: &mut Parser) -> Result<String, SceneError> {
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

    fn full_name(&self, name: &str) -> String {
        match self.prefixes.last() {
            Some(pre) => format!("{pre}::{name}"),
            None => name.to_string(),
        }
    }

    /// An existing object, by name.
    fn object(&mut self, p: &mut Parser) -> Result<usize, SceneError> {
        let at = p.here();
        let name = self.name(p)?;
        find_object(&self.scene, &self.prefixes, &name, p_file(p), at)
    }

    fn string(&self, p: &mut Parser) -> Result<(String, Range<usize>), SceneError> {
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

    fn colour(&self, p: &mut Parser) -> Result<[f32; 4], SceneError> {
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

    fn ease(&self, p: &mut Parser) -> Result<Ease, SceneError> {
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

    fn optional_ease(&self, p: &mut Parser) -> Result<Ease, SceneError> {
        if self.maybe_word(p, "ease") {
            self.ease(p)
        } else {
            Ok(Ease::Linear)
        }
    }

    /// `frame N`, recorded for the range check.
    fn frame(&mut self, p: &mut Parser) -> Result<f64, SceneError> {
        self.expect_word(p, "frame")?;
        let at = p.here();
        let f = self.num(p)?;
        self.frame_checks
            .push((f, (p_file(p), at.start..p.here().start.max(at.end))));
        Ok(f)
    }

    /// `from frame A to frame B`.
    fn frames_from_to(&mut self, p: &mut Parser) -> Result<(f64, f64), SceneError> {
        self.expect_word(p, "from")?;
        let a = self.frame(p)?;
        self.expect_word(p, "to")?;
        Ok((a, self.frame(p)?))
    }

    fn style(&mut self, p: &mut Parser) -> Result<Option<Style>, SceneError> {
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

    fn shape(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    fn image(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    /// The property word and its object, checked against each other.
    fn target(&mut self, p: &mut Parser) -> Result<(Prop, usize, Range<usize>), SceneError> {
        let at = p.here();
        let (w, _) = self.plain_word(
            p,
            "a property (position, rotation, scale, opacity, fill, stroke, width, depth)",
        )?;
        let Some(prop) = Prop::parse(&w) else {
            let names = super::scene::PROPS.map(|p| p.name());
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
    fn values(&mut self, p: &mut Parser, prop: Prop) -> Result<[f64; 4], SceneError> {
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

    fn set(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    fn change(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    fn motion(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    fn drive(&mut self, p: &mut Parser, place: Place) -> Result<(), SceneError> {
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

    fn check_frames(&self) -> Result<(), SceneError> {
        let n = self.scene.frames;
        for (f, place) in &self.frame_checks {
            if !(*f >= 0.0 && *f <= (n - 1) as f64) {
                return Err(SceneError::at(
                    place.0,
                    place.1.clone(),
                    format!(
                        "frame {} is outside the scene's frames 0..{}",
                        warpmorph_core::fmt::Num(*f),
                        n - 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Drives that read each other in a circle are refused.
    fn check_cycles(&self) -> Result<(), SceneError> {
        use petgraph::graph::DiGraph;
        let mut g: DiGraph<(usize, Prop), usize> = DiGraph::new();
        let mut nodes = HashMap::new();
        let mut node = |g: &mut DiGraph<(usize, Prop), usize>, k: (usize, Prop)| {
            *nodes.entry(k).or_insert_with(|| g.add_node(k))
        };
        for (d, (id, prop, _)) in self.drives.iter().enumerate() {
            let to = node(&mut g, (*id, *prop));
            let track = self.scene.objects[*id].track(*prop);
            let mut refs = Vec::new();
            for e in track.pending_drives().flatten() {
                e.refs(&mut refs);
            }
            for (rid, rprop, _) in refs {
                let from = node(&mut g, (rid, super::graph::prop_of(rprop)));
                g.add_edge(from, to, d);
            }
        }
        if let Err(c) = petgraph::algo::toposort(&g, None) {
            let (id, prop) = g[c.node_id()];
            let (_, _, place) = self
                .drives
                .iter()
                .find(|(i, p, _)| *i == id && *p == prop)
                .expect("a node of the cycle is driven");
            let other = g
                .edges_directed(c.node_id(), petgraph::Direction::Incoming)
                .map(|e| &self.drives[*e.weight()].2)
                .find(|pl| *pl != place);
            let mut e = SceneError::at(
                place.0,
                place.1.clone(),
                format!(
                    "the drives of '{}' {} read each other in a circle",
                    self.scene.objects[id].name,
                    prop.name()
                ),
            );
            if let Some(o) = other {
                e = e.also(o.0, o.1.clone(), "part of the circle");
            }
            return Err(e);
        }
        Ok(())
    }
}

fn starts_number(p: &Parser) -> bool {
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
fn is_deformer_key(p: &Parser) -> bool {
    matches!(p.peek(), Some(Token { tok: Tok::Word(w), .. }) if nodes::DEFORMER_KEYS.contains(&w.as_str()))
}

fn p_file(p: &Parser) -> usize {
    p.file()
}

/// `dot{i}` with `{…}` parts evaluated (integers without a decimal point).
fn expand(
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

fn find_object(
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

impl From<ScriptError> for warpmorph_core::Error {
    fn from(e: ScriptError) -> Self {
        warpmorph_core::Error::other(e)
    }
}
