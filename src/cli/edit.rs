//! `warpmorph edit`.

use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Edit point pairs in the browser, with the mesh, fold-overs and a live morph preview.
///
/// Starts a local server (127.0.0.1 only) and prints its address with a one-time token; open it
/// in a browser (or give --open). Click on A then on B to add a pair, drag to move, Delete to
/// remove, Ctrl+Z / Ctrl+Shift+Z to undo and redo, the t slider previews the morph (rendered as
/// `morph --at` renders it), Ctrl/Cmd+S saves both point files (comments kept). Ctrl+C stops
/// the server, as does --idle without a request.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  warpmorph edit samples/astronaut.png samples/cat.png \\\n      --points-a samples/astronaut.txt --points-b samples/cat.txt\n  warpmorph suggest a.png b.png -o a.txt b.txt && warpmorph edit a.png b.png \\\n      --points-a a.txt --points-b b.txt --open\n  warpmorph edit a.png b.png --points-a new-a.txt --points-b new-b.txt --new"
)]
pub struct EditArgs {
    /// Image A.
    pub a: PathBuf,
    /// Image B (of A's size).
    pub b: PathBuf,
    /// A's point file (written on save).
    #[arg(long, value_name = "FILE")]
    pub points_a: PathBuf,
    /// B's point file, the same features in the same order.
    #[arg(long, value_name = "FILE")]
    pub points_b: PathBuf,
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
    #[arg(long, value_name = "N", default_value_t = warpmorph::io::image::DEFAULT_MAX_PIXELS)]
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
    let session = warpmorph::edit::Session::open(
        [&args.a, &args.b],
        [&args.points_a, &args.points_b],
        args.new,
        args.max_pixels,
    )
    .map_err(super::explain)?;
    let server = warpmorph::edit::EditServer::start(session, args.port, args.idle)
        .map_err(super::explain)?;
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
