//! Command-line definitions (clap derive), one file per subcommand. Each subcommand turns its
//! raw flags into one validated library job (`crate::ops`) and runs it; no algorithm and no
//! file format lives here.

pub mod deform;
pub mod demo;
pub mod diff;
#[cfg(feature = "edit")]
pub mod edit;
pub mod encode;
pub mod flow;
pub mod grid;
pub mod morph;
pub mod overlay;
pub mod rubber;
pub mod scene;
pub mod shell;
pub mod simulate;
pub mod suggest;
pub mod tween;
pub mod warp;

use crate::ops::{Method, MethodOptions, Report};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::error::Warning;
use warpmorph_io::animated::gif::{GifOptions, GifPalette};
use warpmorph_io::animated::sheet::SheetSpec;
use warpmorph_io::animated::video::VideoSpec;
use warpmorph_io::animated::Outputs;
use warpmorph_io::sequence::Sequence;

/// 2D image warping and morphing with seam-free triangle meshes.
///
/// Coordinates are pixels, x right, y down, pixel centres at integers: pixel (0,0) covers
/// [-0.5, 0.5]². Point files hold one `x y` per line (spaces, tabs or one comma between, `#`
/// comments); image A's file and image B's file list the same features in the same order.
/// `-` as an input file reads standard input; `-o -` writes the image to standard output.
#[derive(Parser, Debug)]
#[command(
    name = "warpmorph",
    version,
    propagate_version = true,
    max_term_width = 100
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    Morph(morph::MorphArgs),
    Warp(warp::WarpArgs),
    Diff(diff::DiffArgs),
    Overlay(overlay::OverlayArgs),
    Grid(grid::GridArgs),
    Deform(deform::DeformArgs),
    Rubber(rubber::RubberArgs),
    Simulate(simulate::SimulateArgs),
    Flow(flow::FlowArgs),
    Suggest(suggest::SuggestArgs),
    Tween(tween::TweenArgs),
    Align(tween::AlignArgs),
    Animate(scene::SceneArgs),
    Graph(scene::GraphArgs),
    Check(scene::CheckArgs),
    Encode(encode::EncodeArgs),
    #[cfg(feature = "edit")]
    Edit(edit::EditArgs),
    Demo(demo::DemoArgs),
    Completions(shell::CompletionsArgs),
    Man(shell::ManArgs),
}

/// Options every rendering command shares.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Worker threads (default: all cores). Output bytes do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Largest input image, or SVG canvas, in pixels (default 268435456 = 2^28, 1 GiB as
    /// RGBA); larger ones are refused before they are decoded or drawn.
    #[arg(long, value_name = "N", default_value_t = warpmorph_io::image::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
}

/// Sampling options shared by the image commands.
#[derive(Args, Debug, Clone)]
pub struct SamplingArgs {
    /// Reconstruction filter: nearest, bilinear or bicubic (Catmull-Rom).
    #[arg(long, default_value = "bilinear", value_name = "NAME")]
    pub filter: warpmorph_core::Filter,
    /// What is read beyond the image edge: clamp, transparent or reflect.
    #[arg(long, default_value = "clamp", value_name = "MODE")]
    pub edge: warpmorph_core::EdgeMode,
    /// Leave out the 8 border points (4 corners, 4 edge midpoints) that make the mesh cover the
    /// whole frame; pixels outside the mesh are then transparent, in every frame. A morph's
    /// first and last frames are still A and B wherever the mesh covers (and transparent
    /// beyond it); TPS and MLS cover the whole frame with or without border points.
    #[arg(long)]
    pub no_border: bool,
}

impl SamplingArgs {
    /// The engine's sampling settings.
    pub fn sampling(&self) -> warpmorph_core::Sampling {
        warpmorph_core::Sampling {
            filter: self.filter,
            edge: self.edge,
        }
    }
}

/// A `--method` value: one of the library's methods, listed by their own names and lines
/// ([`Method::ALL`]), so the command line never mirrors them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodName(pub Method);

impl clap::ValueEnum for MethodName {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: std::sync::LazyLock<Vec<MethodName>> =
            std::sync::LazyLock::new(|| Method::ALL.into_iter().map(MethodName).collect());
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.about()))
    }
}

/// Options of the warp methods, shared by warp, morph and deform.
#[derive(Args, Debug, Clone)]
pub struct MethodArgs {
    /// How the points move the pixels (default: triangles, or mesh when grids are given).
    #[arg(long, value_enum, value_name = "METHOD")]
    pub method: Option<MethodName>,
    /// Thin-plate smoothing λ (0 passes exactly through the points; larger is smoother), in
    /// units of the problem normalised to unit RMS point radius.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "λ",
        allow_negative_numbers = true
    )]
    pub smooth: f64,
    /// Moving-least-squares weight exponent α: weights 1/d^(2α).
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "α",
        allow_negative_numbers = true
    )]
    pub alpha: f64,
    /// A regular node spacing in pixels at which tps and mls are evaluated, linear in between
    /// (1 is exact at every pixel). Default: adaptive sampling that keeps every pixel's
    /// position within 0.1 px of the exact field (cells from 32 px down to 1 px where the field
    /// bends). README has the error table of regular steps.
    #[arg(long, value_name = "PX", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub grid_step: Option<u32>,
    /// Feature-line weight a (> 0) in w = (length^p / (a + dist))^b: how closely pixels next to
    /// a line follow it.
    #[arg(
        long,
        default_value_t = 30.0,
        value_name = "PX",
        allow_negative_numbers = true
    )]
    pub line_a: f64,
    /// Feature-line weight b (>= 0): how fast a line's pull falls off with distance.
    #[arg(
        long,
        default_value_t = 2.0,
        value_name = "B",
        allow_negative_numbers = true
    )]
    pub line_b: f64,
    /// Feature-line weight p (>= 0): how much more a longer line weighs.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "P",
        allow_negative_numbers = true
    )]
    pub line_p: f64,
    /// Keep the distance across a line in pixels as Beier and Neely's paper does (one line then
    /// scales the image along itself only), instead of scaling it with the line's length (one
    /// line moved by a similarity moves the image by that similarity).
    #[arg(long)]
    pub line_paper_v: bool,
}

impl MethodArgs {
    /// The method asked for.
    pub fn method(&self) -> Option<Method> {
        self.method.map(|m| m.0)
    }

    /// Warns of the options that the method (resolved as the job will resolve it) does not
    /// use.
    pub fn warn_unused(&self, inputs: crate::ops::Inputs) {
        let Ok(m) = Method::resolve(self.method(), inputs) else {
            return;
        };
        let mls = matches!(
            m,
            Method::MlsAffine | Method::MlsSimilarity | Method::MlsRigid
        );
        if self.smooth != 0.0 && m != Method::Tps {
            warn_flags("--smooth applies to --method tps only; it is ignored here");
        }
        if self.alpha != 1.0 && !mls {
            warn_flags("--alpha applies to the mls methods only; it is ignored here");
        }
        if self.grid_step.is_some() && !(mls || m == Method::Tps || m == Method::Lines) {
            warn_flags("--grid-step applies to --method tps, mls and lines; it is ignored here");
        }
        let defaults = warpmorph_core::warp::lines::LineParams::default();
        if m != Method::Lines
            && (self.line_a != defaults.a || self.line_b != defaults.b || self.line_p != defaults.p)
        {
            warn_flags("--line-a, --line-b and --line-p apply to --method lines only; they are ignored here");
        }
    }

    /// The method options.
    pub fn options(&self) -> MethodOptions {
        MethodOptions {
            smooth: self.smooth,
            alpha: self.alpha,
            step: self.grid_step.map(|s| s as usize),
            lines: warpmorph_core::warp::lines::LineParams {
                a: self.line_a,
                b: self.line_b,
                p: self.line_p,
                paper_v: self.line_paper_v,
            },
        }
    }
}

/// A frame range `A..B` (inclusive).
pub fn parse_slice(s: &str) -> Result<std::ops::RangeInclusive<usize>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("'{s}': expected a frame range A..B (inclusive), e.g. 100..199"))?;
    let n = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{s}': expected a frame range A..B of frame numbers"))
    };
    let (a, b) = (n(a)?, n(b.trim_start_matches('='))?);
    if a > b {
        return Err(format!("'{s}': the first frame comes after the last"));
    }
    Ok(a..=b)
}

/// Options of every command that writes frame sequences.
#[derive(Args, Debug, Clone)]
pub struct SequenceArgs {
    #[command(flatten)]
    pub frames: SliceArgs,
    /// Frame rate of the GIF, APNG and video.
    #[arg(long, default_value_t = 25.0, value_name = "FPS")]
    pub fps: f64,
}

/// Which frames of a sequence are written, and what else: a slice, a clean folder, a GIF, the
/// other animated outputs.
#[derive(Args, Debug, Clone)]
pub struct SliceArgs {
    /// Render only frames A..B of the sequence (inclusive), named and made exactly as in a
    /// full render (so slices rendered apart join into the whole); animated outputs hold the
    /// slice.
    #[arg(long, value_name = "A..B", value_parser = parse_slice)]
    pub slice: Option<std::ops::RangeInclusive<usize>>,
    /// Remove the folder's frame_* files before writing (not with --slice).
    #[arg(long, conflicts_with = "slice")]
    pub clean: bool,
    /// Also write an animated GIF of the frames written.
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    #[command(flatten)]
    pub animated: AnimatedArgs,
}

/// `--gif-palette` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GifPaletteArg {
    /// Each frame its own 256 colours.
    Frame,
    /// One palette for the whole GIF (learnt from 8 evenly spaced frames): no flicker.
    Global,
}

/// The animated outputs besides the GIF, and how the GIF is made.
#[derive(Args, Debug, Clone)]
pub struct AnimatedArgs {
    /// Also write an animated PNG (lossless, plays in browsers).
    #[arg(long, value_name = "FILE")]
    pub apng: Option<PathBuf>,
    /// Also write a video through an installed ffmpeg, the codec by extension: .mp4 (H.264,
    /// yuv420p, BT.709; odd sizes padded to even) or .webm (VP9). Alpha is flattened onto the
    /// background colour.
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Constant rate factor of the video (lower: better, larger; default 18 for H.264, 31 for
    /// VP9).
    #[arg(long, value_name = "N", requires = "video")]
    pub crf: Option<u8>,
    /// x264 preset of an .mp4 video (ultrafast … veryslow).
    #[arg(long, value_name = "NAME", default_value = "veryfast")]
    pub preset: String,
    /// Also write a contact sheet: evenly spaced frames with their numbers, in a grid (PNG).
    #[arg(long, value_name = "FILE")]
    pub sheet: Option<PathBuf>,
    /// Thumbnails per row of the sheet.
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..))]
    pub sheet_cols: u16,
    /// Frames on the sheet (evenly spaced, both ends included).
    #[arg(long, value_name = "N", default_value_t = 16, value_parser = clap::value_parser!(u16).range(1..))]
    pub sheet_count: u16,
    /// Widest the sheet gets, in pixels (thumbnails shrink to fit, never grow).
    #[arg(long, value_name = "PX", default_value_t = 2048, value_parser = clap::value_parser!(u32).range(16..))]
    pub sheet_width: u32,
    /// Write no PNG frames, only the animated outputs (--gif, --apng, --video, --sheet).
    #[arg(long)]
    pub no_frames: bool,
    /// GIF colours: one palette per frame, or one global palette.
    #[arg(long, value_enum, default_value = "frame", value_name = "HOW")]
    pub gif_palette: GifPaletteArg,
    /// Dither the GIF (Floyd–Steinberg): smoother gradients, noisier flat areas.
    #[arg(long)]
    pub gif_dither: bool,
}

impl AnimatedArgs {
    /// The animated outputs, with `gif`, flattened onto white (commands with a background
    /// colour set their own).
    pub fn outputs(&self, gif: Option<PathBuf>) -> Outputs {
        Outputs {
            gif,
            gif_options: GifOptions {
                palette: match self.gif_palette {
                    GifPaletteArg::Frame => GifPalette::Frame,
                    GifPaletteArg::Global => GifPalette::Global,
                },
                dither: self.gif_dither,
            },
            apng: self.apng.clone(),
            video: self.video.as_ref().map(|p| VideoSpec {
                path: p.clone(),
                crf: self.crf,
                preset: self.preset.clone(),
            }),
            sheet: self.sheet.as_ref().map(|p| SheetSpec {
                path: p.clone(),
                cols: self.sheet_cols as usize,
                count: self.sheet_count as usize,
                max_width: self.sheet_width,
            }),
            matte: [255, 255, 255],
        }
    }

    /// Puts the outputs and --no-frames on a sequence.
    pub fn apply(&self, seq: &mut Sequence, gif: Option<PathBuf>) {
        *seq.outputs = self.outputs(gif);
        seq.frames_on_disk = !self.no_frames;
    }
}

impl SliceArgs {
    /// The sequence of `count` frames into `dir` at `fps` (the animated outputs' rate).
    pub fn sequence(&self, count: usize, dir: PathBuf, svg: bool, fps: f64) -> Sequence {
        let mut s = Sequence::new(count, dir, false);
        s.slice = self.slice.clone();
        s.clean = self.clean;
        self.animated.apply(&mut s, self.gif.clone());
        s.fps = fps;
        s.svg = svg;
        s
    }
}

impl SequenceArgs {
    /// The sequence of `count` frames into `dir`.
    pub fn sequence(&self, count: usize, dir: PathBuf, svg: bool) -> Sequence {
        self.frames.sequence(count, dir, svg, self.fps)
    }
}

/// How a moved body is drawn (deform, rubber, simulate): SVG side-cars and outline tolerance
/// for drawings, the background of rendered drawings, the filter of images.
#[derive(Args, Debug, Clone)]
pub struct DrawArgs {
    /// SVG input: also write every frame as SVG beside the PNG.
    #[arg(long)]
    pub svg: bool,
    /// SVG input: how far, in user units, a deformed outline may stray from the exact deformed
    /// shape (edges are split where they bend more).
    #[arg(long, default_value_t = 0.25, value_name = "PX")]
    pub tolerance: f64,
    /// SVG input: background colour of rendered images, #rrggbb, #rgb or a CSS name (default
    /// transparent; JPEG output: white).
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour)]
    pub background: Option<[f32; 4]>,
    /// Reconstruction filter of images: nearest, bilinear or bicubic.
    #[arg(long, default_value = "bilinear", value_name = "NAME")]
    pub filter: warpmorph_core::Filter,
}

/// The frames of a command that animates from rest (t = 0) to its whole effect (t = 1).
#[derive(Args, Debug, Clone)]
pub struct AnimateArgs {
    /// Animate: N frames from rest to the whole effect, into --out (instead of -o).
    #[arg(long, value_name = "N", requires = "out", value_parser = clap::value_parser!(u64).range(2..))]
    pub frames: Option<u64>,
    /// Folder of the frames (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// How time runs over the frames.
    #[arg(long, default_value = "linear", value_name = "EASE")]
    pub ease: warpmorph_core::Ease,
}

impl AnimateArgs {
    /// One image at `output` (JPEG at `quality`, alpha flattened onto `background`), or the
    /// frames.
    pub fn output(
        &self,
        output: Option<&PathBuf>,
        quality: u8,
        background: [u8; 3],
        sequence: &SequenceArgs,
        svg: bool,
    ) -> anyhow::Result<crate::ops::Output> {
        use crate::ops::Output;
        Ok(match (output, self.frames, &self.out) {
            (Some(path), _, _) => Output::Image {
                path: path.clone(),
                t: 1.0,
                quality,
                background,
            },
            (None, Some(n), Some(dir)) => {
                let mut sequence = sequence.sequence(n as usize, dir.clone(), svg);
                sequence.outputs.matte = background;
                Output::Frames {
                    sequence,
                    ease: self.ease,
                }
            }
            _ => anyhow::bail!("give -o FILE, or --frames N with --out DIR"),
        })
    }
}

/// The correspondence of two point files or two grid files, whichever pair is given.
pub fn correspond(
    points: (&Option<PathBuf>, &Option<PathBuf>),
    grids: (&Option<PathBuf>, &Option<PathBuf>),
    lines: (&Option<PathBuf>, &Option<PathBuf>),
) -> anyhow::Result<crate::ops::Correspond> {
    use crate::ops::Correspond;
    Ok(match (grids, points) {
        ((Some(a), Some(b)), _) => Correspond::Grids {
            a: a.clone(),
            b: b.clone(),
        },
        _ if lines.0.is_some() && lines.1.is_some() => Correspond::Lines {
            a: lines.0.clone().expect("checked"),
            b: lines.1.clone().expect("checked"),
        },
        (_, (Some(a), Some(b))) => Correspond::Points {
            a: a.clone(),
            b: b.clone(),
        },
        _ => anyhow::bail!("give two point files, two grid files or two line files"),
    })
}

/// A `#rrggbb` colour option as straight RGBA in [0, 1].
pub fn parse_colour(text: &str) -> Result<[f32; 4], String> {
    warpmorph_vector::parse_colour(text)
}

/// What alpha is flattened onto in videos and sheets: the background colour, else white.
pub fn matte(background: Option<[f32; 4]>) -> [u8; 3] {
    background.map(colour_bytes).unwrap_or([255, 255, 255])
}

/// The same colour as RGB8 bytes.
pub fn colour_bytes(c: [f32; 4]) -> [u8; 3] {
    [0, 1, 2].map(|i| (c[i] * 255.0).round() as u8)
}

/// Runs `f` on a pool of `threads` workers (all cores when `None`).
pub fn with_threads<T: Send>(
    threads: Option<u16>,
    f: impl FnOnce() -> T + Send,
) -> anyhow::Result<T> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n as usize);
    }
    Ok(b.build()?.install(f))
}

/// Warnings to stderr (at most a handful in full) and progress to a bar on a terminal.
pub struct Terminal {
    bar: ProgressBar,
    shown: std::sync::atomic::AtomicUsize,
}

/// Warnings shown in full before the rest are counted.
const SHOWN: usize = 8;

impl Terminal {
    /// A reporter; a progress bar only on a terminal and when not `quiet`.
    pub fn new(quiet: bool, what: &'static str) -> Terminal {
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(0).with_style(
                ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, {eta} left")
                    .expect("valid template")
                    .progress_chars("=> "),
            )
        };
        bar.set_message(what);
        Terminal {
            bar,
            shown: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    /// Clears the bar and says how many warnings were not shown.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
        let n = self.shown.load(std::sync::atomic::Ordering::Relaxed);
        if n > SHOWN {
            eprintln!("warpmorph: warning: ... and {} more like these", n - SHOWN);
        }
    }
}

impl Report for Terminal {
    fn warn(&self, w: &Warning) {
        let n = self
            .shown
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if n < SHOWN {
            self.bar.suspend(|| eprintln!("warpmorph: warning: {w}"));
        }
    }
    fn progress(&self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
    }
}

/// Prints a one-line warning about the command line itself.
pub fn warn_flags(text: &str) {
    eprintln!("warpmorph: warning: {text}");
}

/// Runs a job on the asked threads with a terminal reporter.
pub fn run_job<T: Send>(
    common: &Common,
    what: &'static str,
    job: impl FnOnce(&Terminal) -> Result<T, warpmorph_core::Error> + Send,
) -> anyhow::Result<T> {
    let term = Terminal::new(common.quiet, what);
    let r = with_threads(common.threads, || job(&term))?;
    term.finish();
    r.map_err(explain)
}

/// Whether `e` is a point outside a lattice.
fn outside_lattice(e: &warpmorph_core::Error) -> bool {
    fn map(m: &warpmorph_core::map::MapError) -> bool {
        match m {
            warpmorph_core::map::MapError::InChain { source, .. } => map(source),
            warpmorph_core::map::MapError::Outside { domain, .. } => {
                *domain == warpmorph_core::deform::lattice::OUTSIDE_LATTICE
            }
            _ => false,
        }
    }
    match e {
        warpmorph_core::Error::In { source, .. } => outside_lattice(source),
        warpmorph_core::Error::Map(m) => map(m),
        _ => false,
    }
}

/// The flag that sets a number a library error names.
fn flag_of(what: &str) -> Option<&'static str> {
    Some(match what {
        "smoothing" => "--smooth",
        "alpha" => "--alpha",
        "the time" => "--at",
        "the tolerance" => "--tolerance",
        "the longest piece" => "--max-segment",
        _ => return None,
    })
}

/// A library error in the command line's terms: the flags it is about, and the hints that go
/// with it.
pub fn explain(e: warpmorph_core::Error) -> anyhow::Error {
    use warpmorph_core::error::{Error, Invalid};
    match &e {
        Error::Invalid(Invalid::ImageSizes { .. }) => anyhow::anyhow!("{e} (--resize)"),
        Error::Invalid(Invalid::Number {
            what,
            value,
            expected,
        }) if flag_of(what).is_some() => {
            anyhow::anyhow!("{} {value}: {expected}", flag_of(what).expect("checked"))
        }
        _ if outside_lattice(&e) => anyhow::anyhow!(
            "{e} (the rest lattice must cover every pixel of the image; `warpmorph grid` makes one that does)"
        ),
        _ => anyhow::Error::new(e),
    }
}

/// Runs the parsed command line (`matches` are clap's, for the flags whose order matters).
pub fn run(cli: Cli, matches: &clap::ArgMatches) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Morph(a) => morph::run(a),
        Command::Warp(a) => warp::run(a),
        Command::Diff(a) => diff::run(a),
        Command::Overlay(a) => overlay::run(a),
        Command::Grid(a) => grid::run(a),
        Command::Deform(a) => deform::run(
            a,
            matches
                .subcommand_matches("deform")
                .expect("the deform subcommand's matches"),
        ),
        Command::Rubber(a) => rubber::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Flow(a) => flow::run(a),
        Command::Suggest(a) => suggest::run(a),
        Command::Tween(a) => tween::run(a),
        Command::Align(a) => tween::run_align(a),
        Command::Animate(a) => scene::run(a),
        Command::Graph(a) => scene::run_graph(a),
        Command::Check(a) => scene::run_check(a),
        Command::Encode(a) => encode::run(a),
        #[cfg(feature = "edit")]
        Command::Edit(a) => edit::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Completions(a) => shell::run_completions(a),
        Command::Man(a) => shell::run_man(a),
    }
}
