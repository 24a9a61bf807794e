//! From script text to a [`Scene`]: lines are grouped into blocks by `{ … }`, then elaborated
//! with the script's variables: `let`, `repeat`, `def`/`use` and `include` expand, names with
//! `{…}` parts are built from values, and every other command adds an object or an event to a
//! track. Frames are checked against `frames`, keys against each other, drives for reference
//! cycles.

use super::error::{closest, SceneError, Sources};
use super::expr::{Expr, Parser, Timeless};
use super::lex::{lex, lex_line, Line, Tok, Token};
use super::scene::{colour_value, Kind, Prop, Scene};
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

mod args;
mod bodies;
mod checks;
mod control;
mod deformers;
mod header;
mod nodes;
mod objects;
mod tracks;

use args::{is_deformer_key, p_file, starts_number};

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

    /// One command: its family's parser adds what it says to the scene.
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
            // The header (header.rs).
            "canvas" => self.canvas(&mut p, &place)?,
            "background" => self.background(&mut p, &place)?,
            "frames" => self.frames(&mut p, &place)?,
            "fps" => self.fps(&mut p, &place)?,
            // Variables, blocks and files (control.rs): each reads to its line's end itself.
            "let" => return self.let_(&mut p),
            "group" => return self.group(&mut p, b, place),
            "repeat" => return self.repeat(&mut p, b, span),
            "def" => return self.def(&mut p, b, place),
            "use" => return self.use_(&mut p, place),
            "include" => return self.include(&mut p, file),
            // Objects (objects.rs) and their tracks (tracks.rs).
            "shape" => self.shape(&mut p, place)?,
            "image" => self.image(&mut p, place)?,
            "set" => self.set(&mut p, place)?,
            "change" => self.change(&mut p, place)?,
            "move" => self.motion(&mut p, place)?,
            "drive" => self.drive(&mut p, place)?,
            // The library's operations as nodes (nodes.rs, deformers.rs).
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
}

impl From<ScriptError> for warpmorph_core::Error {
    fn from(e: ScriptError) -> Self {
        warpmorph_core::Error::other(e)
    }
}

/// Helpers for the command families' unit tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::{compile_str, Compiled};
    use crate::eval::FrameEval;
    use crate::scene::Prop;

    /// The samples' scene folder, where the test scripts' relative files are found.
    pub fn samples() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../samples/scenes")
    }

    /// `text` compiled, or the test fails with the error.
    pub fn compiled(text: &str) -> Compiled {
        compile_str("t.wm", text, &samples()).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The first line of `text`'s error, or the test fails.
    pub fn error(text: &str) -> String {
        match compile_str("t.wm", text, &samples()) {
            Ok(_) => panic!("compiled, but should not:\n{text}"),
            Err(e) => e.to_string().lines().next().unwrap_or("").to_string(),
        }
    }

    /// The value of `prop` of the object `name` at `frame`.
    pub fn value(c: &Compiled, name: &str, prop: Prop, frame: usize) -> [f64; 4] {
        let id = c
            .scene
            .find(name)
            .unwrap_or_else(|| panic!("no object {name}"));
        FrameEval::new(&c.scene, frame).value(id, prop)
    }
}
