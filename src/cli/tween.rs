//! `warpmorph tween` and `warpmorph align`.

use super::{parse_colour, run_job, Common, SequenceArgs};
use crate::ops::{align, tween, AlignJob, TweenJob};
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use warpmorph_core::Ease;
use warpmorph_vector::tween::MatchOptions;

/// In-between two or more key shapes (SVG files) as PNG frames.
///
/// Elements are paired by id when both have one, else in document order; their outlines by area.
/// Outlines of the same curve structure interpolate their Bézier control points (a circle stays a
/// circle), after the best cyclic start; others are resampled by arc length (pieces at most
/// --max-segment long), run the same way round, and take the cyclic start (and, unless
/// --no-reverse, direction) that minimises the summed squared distance. An outline without a
/// partner grows from (or shrinks to) its centroid. Key frames give the keys exactly; by default
/// key i of K lands on frame round(i·(N-1)/(K-1)). The canvas is the first SVG's size.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  warpmorph tween a.svg b.svg --frames 30 --out frames/\n  warpmorph tween a.svg b.svg c.svg --frames 61 --keys 0,20,60 \\\n      --ease smooth,linear --out frames/ --svg\n  warpmorph tween a.svg b.svg --path 'M120 200 C120 60 280 60 280 200' \\\n      --frames 40 --out frames/\n  warpmorph tween a.svg b.svg --path 'M120 200 L280 200' --path-ids car,wheel"
)]
pub struct TweenArgs {
    /// Key drawings, in order (at least two).
    #[arg(required = true, num_args = 2.., value_name = "KEY.svg")]
    pub inputs: Vec<PathBuf>,
    /// Number of frames (both ends included); default: the last --keys frame + 1, else 30.
    #[arg(long, short = 'n', value_parser = clap::value_parser!(u64).range(2..))]
    pub frames: Option<u64>,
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
    /// SVG path data of a curve C(v) the moving shapes travel along: at frame k their centroid
    /// (of area) is at the point reached after k/(N-1) of its length. The shapes that move are
    /// those not the same in every key (a background stays), or those --path-ids names. A key's
    /// frame is the key exactly where the path passes through its moving shapes' centroid.
    #[arg(long, value_name = "PATH-DATA", allow_hyphen_values = true)]
    pub path: Option<String>,
    /// Ids of the elements (or groups) that travel along --path, comma-separated; the others
    /// stay put.
    #[arg(
        long,
        value_name = "ID[,ID...]",
        requires = "path",
        value_delimiter = ','
    )]
    pub path_ids: Vec<String>,
    /// Keep shapes upright on --path instead of turning them with the curve's tangent.
    #[arg(long, requires = "path")]
    pub no_orient: bool,
    /// Folder of the frames.
    #[arg(long, value_name = "DIR", default_value = "frames")]
    pub out: PathBuf,
    /// Also write each frame as SVG.
    #[arg(long)]
    pub svg: bool,
    /// Background colour: #rrggbb, #rgb, a CSS name (white) or rgb(r, g, b); default transparent.
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour)]
    pub background: Option<[f32; 4]>,
    #[command(flatten)]
    pub sequence: SequenceArgs,
    #[command(flatten)]
    pub common: Common,
}

/// Splits a comma-separated list, keeping commas inside parentheses (cubic-bezier(...)).
pub fn split_top_level(s: &str) -> Vec<String> {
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

/// Runs `warpmorph tween`.
pub fn run(args: TweenArgs) -> anyhow::Result<ExitCode> {
    let key_frames: Option<Vec<usize>> = args
        .keys
        .as_deref()
        .map(|s| {
            s.split(',')
                .map(|x| x.trim().parse::<usize>())
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("--keys '{s}': expected frame numbers like 0,20,60"))
        })
        .transpose()?;
    let eases: Vec<Ease> = split_top_level(&args.ease)
        .iter()
        .map(|e| e.parse::<Ease>())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("--ease: {e}"))?;
    let job = TweenJob {
        keys: args.inputs.clone(),
        frames: args.frames.map(|n| n as usize),
        key_frames,
        eases,
        matching: MatchOptions {
            max_segment: args.max_segment,
            allow_reverse: !args.no_reverse,
        },
        path: args.path.clone().map(|d| (d, !args.no_orient)),
        path_ids: args.path_ids.clone(),
        background: args.background,
        sequence: {
            let mut s = args.sequence.sequence(2, args.out.clone(), args.svg);
            s.outputs.matte = super::matte(args.background);
            s
        },
        max_pixels: args.common.max_pixels,
    };
    run_job(&args.common, "tweening", |r| tween(&job, r))?;
    Ok(ExitCode::SUCCESS)
}

/// Show how two drawings' outlines are matched for a tween.
///
/// Writes DIR/a.svg and DIR/b.svg (the outlines as the tween pairs them: same vertex count and
/// start) and DIR/pair.png: both outlines (A red, B blue), lines joining every few corresponding
/// vertices, and a dot on each start vertex.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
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
    /// Largest SVG canvas in pixels (width x height in user units); larger ones are refused.
    #[arg(long, value_name = "N", default_value_t = warpmorph_io::image::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
}

/// Runs `warpmorph align`.
pub fn run_align(args: AlignArgs) -> anyhow::Result<ExitCode> {
    if !(args.max_segment.is_finite() && args.max_segment > 0.0) {
        anyhow::bail!(
            "--max-segment {}: must be a positive number",
            args.max_segment
        );
    }
    align(&AlignJob {
        a: args.a,
        b: args.b,
        matching: MatchOptions {
            max_segment: args.max_segment,
            allow_reverse: !args.no_reverse,
        },
        output: args.output,
        max_pixels: args.max_pixels,
    })
    .map_err(super::explain)?;
    Ok(ExitCode::SUCCESS)
}
