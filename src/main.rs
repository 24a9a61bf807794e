//! The `warpmorph` command: parse, run the library, report. Exit codes: 0 success, 1 `diff` found
//! differences, 2 bad input, usage or I/O, 130 / 143 interrupted by SIGINT / SIGTERM.

mod cli;
mod ops;

use clap::{CommandFactory, FromArgMatches};
use std::process::ExitCode;

/// Removes the temporary files of writes in flight and exits 128 + the signal's number.
fn handle_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            warpmorph_io::atomic::remove_temporaries();
            std::process::exit(128 + sig);
        }
    });
}

/// A usage error in one line (clap's own lines joined, its usage and help hints left out),
/// exit 2; help and version go out as clap prints them.
fn usage_error(e: clap::Error) -> ! {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit()
    }
    let text = e.render().to_string();
    let mut parts: Vec<&str> = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if !line.is_empty() {
            parts.push(line);
        }
    }
    let line = parts.join(" ");
    let line = line.strip_prefix("error: ").unwrap_or(&line);
    eprintln!("warpmorph: error: {line} (see --help)");
    std::process::exit(2)
}

fn main() -> ExitCode {
    handle_signals();
    let matches = match cli::Cli::command().try_get_matches() {
        Ok(m) => m,
        Err(e) => usage_error(e),
    };
    let parsed = match cli::Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => usage_error(e),
    };
    match cli::run(parsed, &matches) {
        Ok(code) => code,
        Err(err) => {
            // A write refused because a signal is being handled: the handler exits with its
            // own code; say nothing.
            while warpmorph_io::atomic::interrupted() {
                std::thread::park();
            }
            if err
                .chain()
                .any(|c| matches!(c.downcast_ref::<std::io::Error>(), Some(e) if e.kind() == std::io::ErrorKind::BrokenPipe))
            {
                return ExitCode::SUCCESS;
            }
            // Library errors carry their whole story in one line; the chain would repeat it.
            eprintln!("warpmorph: error: {err}");
            ExitCode::from(2)
        }
    }
}
