//! `shadelab grade SUBMISSION...`: grades a class of hand-ins by the problems'
//! models (docs/grading.md).
//!
//! In: submission or class folders, `--problems`, `--rubric`, `--out`,
//! `--junit`, `--gradescope`, `--json`, `--jobs`, and the compile and device flags every command
//! shares. Out: the HTML report folder, the JUnit file, Gradescope's
//! results.json (one submission), the JSON document on
//! stdout; a progress bar on a terminal (plain lines otherwise, on stderr).
//! Exit 0 when every graded problem passed, 1 when any did not, 2 for usage
//! errors (an unknown problem, a folder that does not exist, an --out folder
//! grade did not write), 3 without Vulkan.

use super::args::{CompileFlags, DeviceFlags};
use anyhow::Context;
use clap::Args;
use shadelab::compiler::CompilerKind;
use shadelab::grade::report::{gradescope_json, html, junit_xml};
use shadelab::grade::rubric::Rubric;
use shadelab::grade::submissions::{find_one_submission, find_submissions, HandIn, Submission};
use shadelab::grade::{grade, GradeOptions, SubmissionReport};
use shadelab::output::{Format, Output, OutputError};
use shadelab::reference::Problem;
use shadelab::{exit, UsageError};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct GradeArgs {
    /// Folders of one student's vsNAME.txt / fsNAME.txt files, or of a class
    /// (one subfolder per student).
    #[arg(required = true, value_name = "SUBMISSION")]
    pub submissions: Vec<PathBuf>,
    /// The problems to grade, comma-separated (default: all nine).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = parse_problem)]
    pub problems: Vec<Problem>,
    /// The HTML report folder; replaced only when an earlier grade wrote it.
    #[arg(long, value_name = "DIR", default_value = "grade-report")]
    pub out: PathBuf,
    /// Write no HTML report.
    #[arg(long)]
    pub no_html: bool,
    /// Also write JUnit XML here (replaced whole).
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Also write Gradescope's autograder results.json here, for the one
    /// submission graded (replaced whole; assets/gradescope/run_autograder).
    #[arg(long, value_name = "FILE")]
    pub gradescope: Option<PathBuf>,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Threads for compiling and fitting [default: the CPUs].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// Tolerances, points and view size (TOML; docs/grading.md).
    #[arg(long, value_name = "FILE")]
    pub rubric: Option<PathBuf>,
    /// The course's reference solutions (vsNAME.txt / fsNAME.txt), drawn
    /// beside each student's picture [default: the ones built in].
    #[arg(long, value_name = "DIR")]
    pub reference: Option<PathBuf>,
    #[command(flatten)]
    pub compile: CompileFlags,
    #[command(flatten)]
    pub device: DeviceFlags,
}

fn parse_problem(text: &str) -> Result<Problem, String> {
    Problem::from_name(text.trim()).map_err(|e| e.to_string())
}

/// The line that says one graded submission.
fn graded_line(s: &SubmissionReport) -> String {
    let note = if s.without_shaders() {
        " (no shader files)"
    } else {
        ""
    };
    format!(
        "graded {}: {:.1} / {:.1} points{note}",
        s.name, s.points, s.max_points
    )
}

/// Says each graded submission in a line: above a progress bar on a
/// terminal, alone otherwise.
fn progress(total: usize) -> Box<dyn FnMut(&SubmissionReport)> {
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} {msg} [{elapsed}, {eta} left]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Box::new(move |s: &SubmissionReport| {
            bar.println(graded_line(s));
            bar.set_message(s.name.clone());
            bar.inc(1);
            if bar.position() == total as u64 {
                bar.finish_and_clear();
            }
        })
    } else {
        Box::new(|s: &SubmissionReport| eprintln!("{}", graded_line(s)))
    }
}

/// The report folder and the JUnit file against the class's files, the
/// rubric and the reference pairs, and against each other: refused before
/// anything is graded, as an output that cannot be written is.
fn check_outputs(args: &GradeArgs, subs: &[Submission]) -> Result<(), OutputError> {
    let mut outputs = Vec::new();
    if !args.no_html {
        outputs.push(Output::replaced_folder("--out", &args.out));
    }
    if let Some(path) = &args.junit {
        outputs.push(Output::file("--junit", path, Format::Report));
    }
    if let Some(path) = &args.gradescope {
        outputs.push(Output::file("--gradescope", path, Format::Report));
    }
    let reference_files: Vec<PathBuf> = args
        .reference
        .iter()
        .flat_map(|dir| std::fs::read_dir(dir).into_iter().flatten())
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    let mut inputs: Vec<&Path> = Vec::new();
    for sub in subs {
        inputs.push(&sub.path);
        for hand_in in sub.hand_ins.values() {
            if let HandIn::Pair(pair) = hand_in {
                inputs.push(&pair.vertex.path);
                inputs.push(&pair.fragment.path);
            }
        }
    }
    inputs.extend(args.rubric.as_deref());
    inputs.extend(args.reference.as_deref());
    inputs.extend(reference_files.iter().map(PathBuf::as_path));
    shadelab::output::check_outputs(&outputs, &inputs)
}

pub fn run(args: &GradeArgs) -> anyhow::Result<ExitCode> {
    let rubric = match &args.rubric {
        Some(path) => Rubric::load(path).map_err(|e| UsageError(format!("--rubric {e}")))?,
        None => Rubric::default(),
    };
    if !args.no_html {
        html::check_destination(&args.out).map_err(|e| UsageError(format!("--out {e}")))?;
    }
    let subs = match (&args.gradescope, &args.submissions[..]) {
        // One student's upload: a folder without shader files is their
        // result, not an error.
        (Some(_), [one]) => find_one_submission(one)?,
        _ => find_submissions(&args.submissions)?,
    };
    if args.gradescope.is_some() && subs.len() != 1 {
        let names: Vec<String> = subs.iter().map(|s| s.name.clone()).collect();
        return Err(UsageError(format!(
            "--gradescope writes the results of one submission, and {} were found{}{}",
            subs.len(),
            if names.is_empty() { "" } else { ": " },
            names.join(", ")
        ))
        .into());
    }
    check_outputs(args, &subs)?;
    let problems = if args.problems.is_empty() {
        Problem::ALL.to_vec()
    } else {
        args.problems.clone()
    };
    let jobs = args
        .jobs
        .map(usize::from)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    if let Some(dir) = args.reference.as_ref().filter(|d| !d.is_dir()) {
        return Err(UsageError(format!("--reference {}: no such folder", dir.display())).into());
    }
    let options = GradeOptions {
        problems,
        rubric,
        compile: args.compile.options(false),
        renderer: shadelab::render::RendererOptions {
            cache_dir: None,
            ..args.device.renderer_options()
        },
        jobs,
        reference: args.reference.clone(),
    };
    // Each submission's pages and pictures are written as soon as it is
    // graded, and its pixels let go: memory does not grow with the class.
    let report = if args.no_html {
        None
    } else {
        Some(
            html::HtmlReport::begin(&args.out, &options.rubric.tolerance)
                .with_context(|| format!("--out {}", args.out.display()))?,
        )
    };
    let mut tick = progress(subs.len());
    let mut written = Ok(());
    let class = grade(&subs, &options, &mut |sub: &mut SubmissionReport| {
        tick(sub);
        if let (Some(report), Ok(())) = (&report, &written) {
            written = report.add(sub);
        }
        if report.is_none() {
            sub.forget_picture_paths();
        }
        sub.drop_pictures();
    })?;
    if let Some(report) = report {
        written
            .and_then(|()| report.finish(&class))
            .with_context(|| format!("--out {}", args.out.display()))?;
    }
    if let Some(path) = &args.junit {
        shadelab::output::save_bytes(path, junit_xml(&class).as_bytes())
            .with_context(|| format!("--junit {}", path.display()))?;
    }
    if let Some(path) = &args.gradescope {
        // One submission, checked before grading.
        let json = gradescope_json(&class).context("--gradescope: not one submission")?;
        shadelab::output::save_bytes(path, json.as_bytes())
            .with_context(|| format!("--gradescope {}", path.display()))?;
    }
    if args.json {
        super::json::print(&class)?;
    } else {
        let s = &class.summary;
        let glslang: Vec<String> = class
            .submissions
            .iter()
            .flat_map(|sub| sub.problems.iter().map(move |p| (sub, p)))
            .filter_map(|(sub, p)| {
                let why = p.fallback_reason.as_deref().unwrap_or("no reason given");
                (p.compiler == Some(CompilerKind::Glslang))
                    .then(|| format!("  {} {}: {why}", sub.name, p.problem))
            })
            .collect();
        outln!(
            "{}{}",
            s.drawn,
            glslang.iter().map(|l| format!("\n{l}")).collect::<String>()
        );
        outln!(
            "{} submissions, {} problems: {} pass, {} fail, {} error, {} timeout, {} missing; {:.1} / {:.1} points in {:.1} s{}",
            s.submissions, s.graded, s.pass, s.fail, s.error, s.timeout, s.missing, s.points,
            s.max_points, s.seconds,
            if args.no_html { String::new() } else { format!("; report {}", args.out.join("index.html").display()) }
        );
        for sub in class.submissions.iter().filter(|s| s.without_shaders()) {
            for f in &sub.findings {
                outln!("{}: {}", sub.name, f.message);
            }
        }
    }
    Ok(ExitCode::from(if class.all_passed() {
        exit::OK
    } else {
        exit::FAILURE
    }))
}
