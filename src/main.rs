//! The `warpmorph` command: parse, run the library, report. Exit codes: 0 success, 1 `diff` found
//! differences, 2 bad input, usage or I/O.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(code) => code,
        Err(err) => {
            if err
                .chain()
                .any(|c| matches!(c.downcast_ref::<std::io::Error>(), Some(e) if e.kind() == std::io::ErrorKind::BrokenPipe))
            {
                return ExitCode::SUCCESS;
            }
            eprintln!("warpmorph: error: {err:#}");
            ExitCode::from(2)
        }
    }
}
