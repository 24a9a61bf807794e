//! `warpmorph edit`.

use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Edit point pairs (or grid nodes, or feature lines) in the browser, with the mesh, fold-overs
/// and a live morph preview.
///
/// Starts a local server (127.0.0.1 only) and prints its address with a one-time token; open it
/// in a browser (or give --open). Click on A then on B to add a pair, drag to move, Delete to
/// remove, Ctrl+Z / Ctrl+Shift+Z to undo and redo, the t slider previews the morph (rendered as
/// `morph --at` renders it), Ctrl/Cmd+S saves both point files (comments kept). Ctrl+C stops
/// the server, as does --idle without a request.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph edit samples/astronaut.png samples/cat.png \\\n      --points-a samples/astronaut.txt --points-b samples/cat.txt\n  warpmorph suggest a.png b.png -o a.txt b.txt && warpmorph edit a.png b.png \\\n      --points-a a.txt --points-b b.txt --open\n  warpmorph edit a.png b.png --points-a new-a.txt --points-b new-b.txt --new\n  warpmorph edit a.png b.png --grid-a ga.txt --grid-b gb.txt\n  warpmorph edit a.png b.png --lines-a a.lines --lines-b b.lines"
)]
pub struct EditArgs {
    /// Image A.
    pub a: PathBuf,
    /// Image B (of A's size).
    pub b: PathBuf,
    /// A's point file (written on save).
    #[arg(long, value_name = "FILE", requires = "points_b", required_unless_present_any = ["grid_a", "lines_a"])]
    pub points_a: Option<PathBuf>,
    /// B's point file, the same features in the same order.
    #[arg(long, value_name = "FILE", requires = "points_a")]
    pub points_b: Option<PathBuf>,
    /// A's control grid (drag its nodes; written on save).
    #[arg(long, value_name = "FILE", requires = "grid_b", conflicts_with_all = ["points_a", "lines_a"])]
    pub grid_a: Option<PathBuf>,
    /// B's control grid, of A's size.
    #[arg(long, value_name = "FILE", requires = "grid_a")]
    pub grid_b: Option<PathBuf>,
    /// A's feature lines (Beier–Neely; add, drag ends, delete; written on save).
    #[arg(long, value_name = "FILE", requires = "lines_b", conflicts_with_all = ["points_a", "grid_a"])]
    pub lines_a: Option<PathBuf>,
    /// B's feature lines, the same lines in the same order.
    #[arg(long, value_name = "FILE", requires = "lines_a")]
    pub lines_b: Option<PathBuf>,
    /// Port to listen on (0: any free port).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub port: u16,
    /// Open the page in the system's browser.
    #[arg(long)]
    pub open: bool,
    /// Start with no points when a point file is missing or empty (it is created on save).
    #[arg(long)]
    pub new: bool,
    /// Stop after this long without a request: 30m, 90s, 2h (0: never).
    #[arg(long, default_value = "30m", value_name = "TIME", value_parser = parse_idle)]
    pub idle: Duration,
    /// Largest image, in pixels.
    #[arg(long, value_name = "N", default_value_t = warpmorph_io::image::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
}

/// `30m`, `90s`, `2h`, `45` (seconds); 0 is never.
pub fn parse_idle(s: &str) -> Result<Duration, String> {
    let t = s.trim();
    let (num, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => (&t[..i], &t[i..]),
        None => (t, "s"),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': expected a time like 30m, 90s or 2h"))?;
    let secs = match unit {
        "s" => v,
        "m" | "min" => v * 60.0,
        "h" => v * 3600.0,
        _ => return Err(format!("'{s}': the unit must be s, m or h")),
    };
    if !(secs.is_finite() && secs >= 0.0) {
        return Err(format!("'{s}': expected a time of 0 or more"));
    }
    Ok(if secs == 0.0 {
        Duration::MAX
    } else {
        Duration::from_secs_f64(secs)
    })
}

/// Runs `warpmorph edit`.
pub fn run(args: EditArgs) -> anyhow::Result<ExitCode> {
    use warpmorph_edit::Files;
    let (what, fa, fb) = match (&args.points_a, &args.grid_a, &args.lines_a) {
        (Some(a), _, _) => (Files::Points, a, args.points_b.as_ref()),
        (_, Some(a), _) => (Files::Grids, a, args.grid_b.as_ref()),
        (_, _, Some(a)) => (Files::Lines, a, args.lines_b.as_ref()),
        _ => anyhow::bail!("give --points-a/--points-b, --grid-a/--grid-b or --lines-a/--lines-b"),
    };
    let fb = fb.expect("clap requires the pair");
    let session = warpmorph_edit::Session::open(
        [&args.a, &args.b],
        [fa, fb],
        what,
        args.new,
        args.max_pixels,
    )
    .map_err(super::explain)?;
    let server =
        warpmorph_edit::EditServer::start(session, args.port, args.idle).map_err(super::explain)?;
    let url = server.url();
    println!("warpmorph edit: {url}");
    println!("(open it in a browser; Ctrl+C stops the server; nothing leaves this machine)");
    std::io::stdout().flush()?;
    if args.open {
        let opener = if cfg!(target_os = "macos") {
            "open"
        } else {
            "xdg-open"
        };
        if std::process::Command::new(opener)
            .arg(&url)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .is_err()
        {
            eprintln!("warpmorph: warning: {opener} could not be run; open the address yourself");
        }
    }
    server.run();
    eprintln!("warpmorph edit: no request for {:?}: stopped", args.idle);
    Ok(ExitCode::SUCCESS)
}
