//! `warpmorph demo`.

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Show what warpmorph does, on samples built into the binary (no files needed).
///
/// Renders into DIR: the astronaut morphed into the cat (morph/ frames, morph.gif and a contact
/// sheet morph-sheet.png), a tween of three shape keys (tween/, tween.gif) and a deformer
/// animation (deform/, deform.gif), and says what it wrote and how long each part took.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Folder of the demo's outputs (created if missing).
    #[arg(long, value_name = "DIR", default_value = "demo")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
}

/// Runs `warpmorph demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<ExitCode> {
    let start = std::time::Instant::now();
    let out = args.out.clone();
    let term = super::Terminal::new(true, "demo");
    super::with_threads(args.threads, || {
        crate::ops::demo(&out, &term, &mut |p| {
            let files: Vec<String> = p.wrote.iter().map(|f| f.display().to_string()).collect();
            println!(
                "{} in {:.1} s:\n  {}",
                p.what,
                p.seconds,
                files.join("\n  ")
            );
        })
    })?
    .map_err(super::explain)?;
    println!(
        "done in {:.1} s; open {}/morph.gif, or look at {}/morph-sheet.png",
        start.elapsed().as_secs_f64(),
        args.out.display(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
