//! `shadelab shader-test FILE|DIR...`: flags -> the library's compile and
//! session options, then every file run and reported (`shadelab::shader_test`).
//! Exit 0 when no file failed, 1 when one did (skips are not failures).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use shadelab::exit;
use shadelab::output::{check_outputs, Format, Output};
use shadelab::shader_test::{self, report, SessionOptions, Verdict};

use super::args::{parse_timeout, CompileFlags};

#[derive(Args, Debug)]
pub struct ShaderTestArgs {
    /// `.shader_test` files, or folders searched for them.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Print one JSON document instead of the per-file lines.
    #[arg(long)]
    pub json: bool,
    /// Also write a JUnit XML report to FILE.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Use Vulkan device N (see `shadelab devices`).
    #[arg(long, value_name = "N")]
    pub device: Option<usize>,
    /// Turn on the Vulkan validation layers; a message fails the file.
    #[arg(long)]
    pub validation: bool,
    /// Seconds one file's draws may take before the file fails and the run
    /// goes on with a new device.
    #[arg(long, value_name = "SECONDS", default_value = "10", value_parser = parse_timeout)]
    pub timeout: Duration,
    #[command(flatten)]
    pub compile: CompileFlags,
}

pub fn run(args: ShaderTestArgs) -> anyhow::Result<ExitCode> {
    let files = shader_test::discover(&args.paths)?;
    if let Some(path) = &args.junit {
        let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
        check_outputs(&[Output::file("--junit", path, Format::Report)], &inputs)?;
    }
    let compile = args.compile.options(true);
    let session = SessionOptions {
        validation: args.validation,
        device_index: args.device,
        timeout: args.timeout,
        cache_dir: shadelab::gpu::pipeline_cache::default_dir(),
    };
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(files.len() as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}") {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let json = args.json;
    let mut printed = Ok(());
    let results = shader_test::run(&files, &compile, session, |r| {
        bar.inc(1);
        if !json && printed.is_ok() {
            let line = report::piglit_lines(r);
            printed = bar.suspend(|| super::write_stdout(format_args!("{line}")));
        }
    })?;
    printed?;
    bar.finish_and_clear();
    let summary = report::Summary::of(&results);
    if json {
        super::json::print(&report::json(&results))?;
    } else {
        if let Some(line) = summary.drawn_line() {
            outln!("{line}");
        }
        outln!("{summary}");
    }
    if let Some(path) = &args.junit {
        let xml = report::junit(&results).map_err(anyhow::Error::msg)?;
        shadelab::output::save_bytes(path, xml.as_bytes())?;
    }
    let failed = results.iter().any(|r| r.result == Verdict::Fail);
    Ok(ExitCode::from(if failed {
        exit::FAILURE
    } else {
        exit::OK
    }))
}
