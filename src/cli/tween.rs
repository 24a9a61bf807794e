//! `warpmorph tween` and `warpmorph align`.

use super::{with_threads, Common};
use anyhow::{bail, Context};
use clap::Args;
use indicatif::ProgressBar;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph::ease::Ease;
use warpmorph::geom::Point;
use warpmorph::io::frames::{frame_name, write_sequence, SequenceOutput};
use warpmorph::shape::tween::{MatchOptions, MotionPath, Tween};
use warpmorph::shape::{correspond, render::render, svg, Drawing, Seg, Shape, Style, Subpath};

/// In-between two or more key shapes (SVG files) as PNG frames.
///
/// Elements are paired by id when both have one, else in document order; their outlines by area.
/// Outlines of the same curve structure interpolate their Bézier control points (a circle stays a
/// circle), after the best cyclic start; others are resampled by arc length (pieces at most
/// --max-segment long), run the same way round, and take the cyclic start (and, unless
/// --no-reverse, direction) that minimises the summed squared distance. An outline without a
/// partner grows from (or shrinks to) its centroid. Key times give the keys exactly. The canvas is
/// the first SVG's size.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph tween a.svg b.svg --frames 30 --out frames/\n  warpmorph tween a.svg b.svg c.svg --frames 61 --keys 0,20,60 --ease smooth,linear --out frames/ --svg\n  warpmorph tween a.svg b.svg --path 'M40 200 C120 20 280 20 360 200' --frames 40 --out frames/"
)]
pub struct TweenArgs {
    /// Key drawings, in order (at least two).
    #[arg(required = true, num_args = 2.., value_name = "KEY.svg")]
    pub inputs: Vec<PathBuf>,
    /// Number of frames (both ends included); default: the last --keys frame + 1, else 30.
    #[arg(long, short = 'n', value_parser = clap::value_parser!(u32).range(2..))]
    pub frames: Option<u32>,
    /// Frame numbers of the keys, increasing from 0 to the last frame (default: evenly spread).
    #[arg(long, value_name = "F0,F1,...")]
    pub keys: Option<String>,
    /// Ease of each segment between keys (one for all, or one per segment): linear, smooth,
    /// ease-in, ease-out, ease-in-out, cubic-bezier(x1,y1,x2,y2).
    #[arg(long, default_value = "linear", value_name = "EASE[,EASE...]")]
    pub ease: String,
    /// Longest piece, in user units, when outlines of different structure are resampled.
    #[arg(long, default_value_t = 10.0, value_name = "L")]
    pub max_segment: f64,
    /// Never match an outline traversed the other way round.
    #[arg(long)]
    pub no_reverse: bool,
    /// SVG path data of a curve C(v) the in-betweens travel along (their centroid on it).
    #[arg(long, value_name = "PATH-DATA", allow_hyphen_values = true)]
    pub path: Option<String>,
    /// Keep shapes upright on --path instead of turning them with the curve's tangent.
    #[arg(long, requires = "path")]
    pub no_orient: bool,
    /// Folder of the frames.
    #[arg(long, value_name = "DIR", default_value = "frames")]
    pub out: PathBuf,
    /// Also write each frame as SVG.
    #[arg(long)]
    pub svg: bool,
    /// Background colour, #rrggbb (default transparent).
    #[arg(long, value_name = "#RRGGBB")]
    pub background: Option<String>,
    #[command(flatten)]
    pub common: Common,
}

/// Splits a comma-separated list, keeping commas inside parentheses (cubic-bezier(...)).
fn split_top_level(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth) = (Vec::new(), String::new(), 0i32);
    for ch in s.chars() {
        match ch {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    out.push(cur);
    out.into_iter().map(|x| x.trim().to_string()).collect()
}

/// A motion path from SVG path data (its first subpath).
fn motion_path(d: &str) -> anyhow::Result<MotionPath> {
    let subpaths =
        svg::parse_path_data(d).map_err(|e| anyhow::anyhow!("--path: cannot parse '{d}': {e}"))?;
    let pts = subpaths.first().map(correspond::dense).unwrap_or_default();
    MotionPath::new(pts).with_context(|| format!("--path '{d}': the curve has no length"))
}

/// Runs `warpmorph tween`.
pub fn run(args: TweenArgs) -> anyhow::Result<ExitCode> {
    if !(args.max_segment.is_finite() && args.max_segment > 0.0) {
        bail!(
            "--max-segment {}: must be a positive number",
            args.max_segment
        );
    }
    let keys: Vec<Drawing> = args
        .inputs
        .iter()
        .map(|k| svg::read_svg(k))
        .collect::<Result<_, _>>()?;
    let frames_at: Option<Vec<u32>> = args
        .keys
        .as_deref()
        .map(|s| {
            s.split(',')
                .map(|x| x.trim().parse::<u32>())
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("--keys '{s}': expected frame numbers like 0,20,60"))
        })
        .transpose()?;
    let n = match (&frames_at, args.frames) {
        (_, Some(n)) => n as usize,
        (Some(f), None) => *f.last().unwrap_or(&1) as usize + 1,
        (None, None) => 30,
    };
    let times: Vec<f64> = match &frames_at {
        Some(f) => {
            if f.len() != keys.len() {
                bail!("--keys gives {} frames for {} keys", f.len(), keys.len());
            }
            if f[0] != 0
                || *f.last().unwrap() as usize != n - 1
                || f.windows(2).any(|w| w[0] >= w[1])
            {
                bail!(
                    "--keys {}: frames must increase from 0 to the last frame ({})",
                    args.keys.as_deref().unwrap_or(""),
                    n - 1
                );
            }
            f.iter().map(|&k| k as f64 / (n - 1) as f64).collect()
        }
        None => (0..keys.len())
            .map(|i| i as f64 / (keys.len() - 1) as f64)
            .collect(),
    };
    let eases: Vec<Ease> = split_top_level(&args.ease)
        .iter()
        .map(|e| e.parse::<Ease>())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("--ease: {e}"))?;
    let opts = MatchOptions {
        max_segment: args.max_segment,
        allow_reverse: !args.no_reverse,
    };
    let mut tween = Tween::new(keys, times, eases, opts)?;
    if let Some(d) = &args.path {
        tween = tween.with_path(motion_path(d)?, !args.no_orient);
    }
    let background = args
        .background
        .as_deref()
        .map(super::parse_colour)
        .transpose()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let out = SequenceOutput {
        dir: &args.out,
        alpha: background.is_none(),
        gif: None,
        fps: 25.0,
    };
    let bar = if args.common.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(n as u64)
    };
    let frame = |k: usize| {
        let d = tween.at(k as f64 / (n - 1) as f64);
        if args.svg {
            let name = frame_name(k, n).replace(".png", ".svg");
            let _ = warpmorph::io::atomic::write_atomic(
                &args.out.join(name),
                svg::write_svg(&d).as_bytes(),
            );
        }
        render(&d, background)
    };
    with_threads(args.common.threads, || {
        write_sequence(n, &out, frame, &|k| bar.set_position(k as u64))
    })??;
    bar.finish_and_clear();
    Ok(ExitCode::SUCCESS)
}

/// Show how two drawings' outlines are matched for a tween.
///
/// Writes DIR/a.svg and DIR/b.svg (the matched outlines, same vertex count and start) and
/// DIR/pair.png: both outlines (A red, B blue), lines joining every few corresponding vertices,
/// and a dot on each start vertex.
#[derive(Args, Debug)]
pub struct AlignArgs {
    /// First drawing.
    pub a: PathBuf,
    /// Second drawing.
    pub b: PathBuf,
    /// Output folder.
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: PathBuf,
    /// Longest piece when resampling.
    #[arg(long, default_value_t = 10.0, value_name = "L")]
    pub max_segment: f64,
    /// Never match an outline traversed the other way round.
    #[arg(long)]
    pub no_reverse: bool,
}

/// Runs `warpmorph align`.
pub fn run_align(args: AlignArgs) -> anyhow::Result<ExitCode> {
    let (a, b) = (svg::read_svg(&args.a)?, svg::read_svg(&args.b)?);
    let (mut da, mut db) = (a.clone(), b.clone());
    let mut pair = Drawing {
        width: a.width,
        height: a.height,
        shapes: Vec::new(),
    };
    let line = |c: [f32; 4], w: f32| Style {
        fill: None,
        even_odd: false,
        stroke: Some((c, w)),
    };
    let poly = |p: &[Point], closed: bool| Subpath {
        start: p[0],
        segs: p[1..].iter().map(|&q| Seg::Line(q)).collect(),
        closed,
    };
    let mut shapes_a = Vec::new();
    let mut shapes_b = Vec::new();
    for (sa, sb) in a.shapes.iter().zip(&b.shapes) {
        let (mut oa, mut ob) = (Vec::new(), Vec::new());
        for (pa, pb) in sa.subpaths.iter().zip(&sb.subpaths) {
            let m = correspond::match_outlines(pa, pb, args.max_segment, !args.no_reverse);
            oa.push(poly(&m.a, m.closed));
            ob.push(poly(&m.b, m.closed));
            pair.shapes.push(Shape {
                id: String::new(),
                subpaths: vec![poly(&m.a, m.closed)],
                style: line([0.85, 0.1, 0.1, 1.0], 1.5),
            });
            pair.shapes.push(Shape {
                id: String::new(),
                subpaths: vec![poly(&m.b, m.closed)],
                style: line([0.1, 0.2, 0.9, 1.0], 1.5),
            });
            let every = (m.a.len() / 24).max(1);
            let links: Vec<Subpath> = (0..m.a.len())
                .step_by(every)
                .map(|i| poly(&[m.a[i], m.b[i]], false))
                .collect();
            pair.shapes.push(Shape {
                id: String::new(),
                subpaths: links,
                style: line([0.3, 0.3, 0.3, 0.8], 0.75),
            });
            for (p, c) in [
                (m.a[0], [0.85, 0.1, 0.1, 1.0]),
                (m.b[0], [0.1, 0.2, 0.9, 1.0]),
            ] {
                let r = 4.0;
                let dot: Vec<Point> = (0..16)
                    .map(|k| {
                        let t = k as f64 * std::f64::consts::TAU / 16.0;
                        Point::new(p.x + r * t.cos(), p.y + r * t.sin())
                    })
                    .collect();
                pair.shapes.push(Shape {
                    id: String::new(),
                    subpaths: vec![poly(&dot, true)],
                    style: Style {
                        fill: Some(c),
                        even_odd: false,
                        stroke: None,
                    },
                });
            }
        }
        shapes_a.push(Shape {
            subpaths: oa,
            ..sa.clone()
        });
        shapes_b.push(Shape {
            subpaths: ob,
            ..sb.clone()
        });
    }
    da.shapes = shapes_a;
    db.shapes = shapes_b;
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create", args.output.display()))?;
    for (name, d) in [("a.svg", &da), ("b.svg", &db)] {
        let p = args.output.join(name);
        warpmorph::io::atomic::write_atomic(&p, svg::write_svg(d).as_bytes())
            .with_context(|| format!("{}: cannot write", p.display()))?;
    }
    warpmorph::io::image::save_png(
        &args.output.join("pair.png"),
        &render(&pair, Some([1.0, 1.0, 1.0, 1.0])),
        false,
    )?;
    Ok(ExitCode::SUCCESS)
}
