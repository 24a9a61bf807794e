//! `warpmorph completions` and `warpmorph man`: generated from the command's own definition,
//! so they never fall behind it.

use clap::{Args, CommandFactory};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print a shell completion script.
///
/// bash: `warpmorph completions bash > ~/.local/share/bash-completion/completions/warpmorph`;
/// zsh: `warpmorph completions zsh > ~/.zfunc/_warpmorph` (with `fpath+=~/.zfunc` before
/// `compinit`); fish: `warpmorph completions fish > ~/.config/fish/completions/warpmorph.fish`.
#[derive(Args, Debug)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Runs `warpmorph completions`.
pub fn run_completions(args: CompletionsArgs) -> anyhow::Result<ExitCode> {
    let mut cmd = super::Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "warpmorph", &mut out);
    std::io::stdout().write_all(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// Write the man page (roff), for `man -l` or a man directory.
///
/// `warpmorph man | man -l -` reads it now; `warpmorph man -o /usr/local/share/man/man1/warpmorph.1`
/// installs it. With --dir, one page per subcommand too (warpmorph-morph.1, …).
#[derive(Args, Debug)]
pub struct ManArgs {
    /// Write the page here instead of standard output.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        conflicts_with = "dir"
    )]
    pub output: Option<PathBuf>,
    /// Write warpmorph.1 and a page per subcommand into this folder.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

fn page(cmd: clap::Command, title: &str) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    clap_mangen::Man::new(cmd).title(title).render(&mut out)?;
    Ok(out)
}

fn write(path: &std::path::Path, bytes: &[u8]) -> anyhow::Result<()> {
    warpmorph_io::atomic::write_atomic(path, bytes)
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {}", path.display(), e))
}

/// Runs `warpmorph man`.
pub fn run_man(args: ManArgs) -> anyhow::Result<ExitCode> {
    let cmd = super::Cli::command();
    match (&args.output, &args.dir) {
        (_, Some(dir)) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", dir.display()))?;
            write(&dir.join("warpmorph.1"), &page(cmd.clone(), "warpmorph")?)?;
            for sub in cmd.get_subcommands() {
                let name = format!("warpmorph-{}", sub.get_name());
                write(&dir.join(format!("{name}.1")), &page(sub.clone(), &name)?)?;
            }
        }
        (Some(path), None) => write(path, &page(cmd, "warpmorph")?)?,
        (None, None) => std::io::stdout().write_all(&page(cmd, "warpmorph")?)?,
    }
    Ok(ExitCode::SUCCESS)
}
