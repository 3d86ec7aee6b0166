//! `shadelab init DIR`: a student's starting folder (`shadelab::init`).
//!
//! In: the folder. Out: one line per file, written or kept as it was, and what
//! to run next. Refuses: a DIR that is a file (exit 2), a folder that cannot be
//! written (exit 1).

use clap::Args;
use shadelab::exit;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct InitArgs {
    /// The folder to start in (created when it is not there); files already
    /// there are kept as they are.
    #[arg(value_name = "DIR", default_value = ".")]
    pub dir: PathBuf,
}

pub fn run(args: &InitArgs) -> anyhow::Result<ExitCode> {
    let report = shadelab::init::init(&args.dir)?;
    for path in &report.written {
        outln!("wrote {}", path.display());
    }
    for path in &report.kept {
        outln!("kept  {} (it exists; not replaced)", path.display());
    }
    outln!(
        "{} files written, {} kept; next: cd {} && shadelab check (README.md there says the rest: git, pre-commit, CI)",
        report.written.len(),
        report.kept.len(),
        args.dir.display()
    );
    Ok(ExitCode::from(exit::OK))
}
