//! `shadelab check [PATHS]`: flags -> [`CompileOptions`], then every pair and lone
//! file compiled and its diagnostics printed.

use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use rayon::prelude::*;
use serde::Serialize;
use shadelab::compiler::diagnostic::{render_human, Diagnostic, Severity, SourceTexts};
use shadelab::compiler::discover::{discover_with, missing_partner, CheckUnit, Pairing};
use shadelab::compiler::{
    compile_pair, compile_single, CompileFailure, CompileOptions, CompilerKind, ShaderSource,
};
use shadelab::exit;

use super::args::CompileFlags;

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Shader files, pairs or directories (default: glsl/).
    pub paths: Vec<PathBuf>,
    /// `human`: messages with snippets of the shader; `json`: for tools.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// The same as `--format json`, as on the other commands.
    #[arg(long, conflicts_with = "format")]
    pub json: bool,
    /// Generic GLSL 1.50, not bound to the framework interface.
    #[arg(long)]
    pub free_interface: bool,
    #[command(flatten)]
    pub compile: CompileFlags,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Human,
    Json,
}

/// Paths given, or the default shader folder.
pub fn paths_or_default(paths: &[PathBuf]) -> Vec<PathBuf> {
    if paths.is_empty() {
        vec![PathBuf::from("glsl")]
    } else {
        paths.to_vec()
    }
}

/// One checked unit's outcome.
#[derive(Debug, Serialize)]
pub struct UnitReport {
    pub name: String,
    pub files: Vec<PathBuf>,
    pub ok: bool,
    pub compiler: Option<CompilerKind>,
    pub fallback_reason: Option<String>,
    pub from_cache: bool,
    pub diagnostics: Vec<Diagnostic>,
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    units: &'a [UnitReport],
    errors: usize,
    warnings: usize,
}

fn sources_of(unit: &CheckUnit) -> Vec<&ShaderSource> {
    match unit {
        CheckUnit::Pair(p) => vec![&p.vertex, &p.fragment],
        CheckUnit::Single { source, .. } => vec![source],
    }
}

/// Compiles one unit into its report.
pub fn check_unit(unit: &CheckUnit, opts: &CompileOptions) -> UnitReport {
    let files = sources_of(unit).iter().map(|s| s.path.clone()).collect();
    let (name, outcome) = match unit {
        CheckUnit::Pair(pair) => (
            &pair.name,
            compile_pair(pair, opts).map(|c| {
                let iface = c.pair.interface;
                (
                    iface.compiler,
                    iface.fallback_reason,
                    c.from_cache,
                    c.warnings,
                )
            }),
        ),
        CheckUnit::Single {
            name,
            source,
            missing_partner: partner,
        } => {
            let mut outcome = compile_single(source, opts)
                .map(|c| (c.compiler, c.fallback_reason, c.from_cache, c.warnings));
            // A framework file alone compiles, but nothing can draw it: an
            // error beside whatever the file itself has.
            if let Some(partner) = partner {
                let error = missing_partner(&source.path, partner);
                outcome = match outcome {
                    Ok((.., warnings)) => Err(CompileFailure::new(
                        name,
                        &[source],
                        std::iter::once(error).chain(warnings).collect(),
                    )),
                    Err(mut failure) => {
                        failure.diagnostics.insert(0, error);
                        Err(failure)
                    }
                };
            }
            (name, outcome)
        }
    };
    match outcome {
        Ok((compiler, fallback_reason, from_cache, diagnostics)) => UnitReport {
            name: name.clone(),
            files,
            ok: true,
            compiler: Some(compiler),
            fallback_reason,
            from_cache,
            diagnostics,
        },
        Err(failure) => UnitReport {
            name: name.clone(),
            files,
            ok: false,
            compiler: None,
            fallback_reason: None,
            from_cache: false,
            diagnostics: failure.diagnostics,
        },
    }
}

pub fn run(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let opts = args.compile.options(args.free_interface);
    // A path that names nothing is a usage error, an unreadable file an input
    // error: `DiscoverError`'s class decides.
    // Generic GLSL files stand alone unless both of a pair are named.
    let pairing = if args.free_interface {
        Pairing::Standalone
    } else {
        Pairing::Partners
    };
    let units = discover_with(&paths_or_default(&args.paths), pairing)?;
    // Units are independent; most of their time is spent waiting on glslang.
    let reports: Vec<UnitReport> = units.par_iter().map(|u| check_unit(u, &opts)).collect();

    let count = |s: Severity| {
        reports
            .iter()
            .flat_map(|r| &r.diagnostics)
            .filter(|d| d.severity == s)
            .count()
    };
    let (errors, warnings) = (count(Severity::Error), count(Severity::Warning));
    let failed = reports.iter().any(|r| !r.ok);

    // The whole report, written at once through the one stdout policy.
    let mut out = String::new();
    let format = if args.json { Format::Json } else { args.format };
    match format {
        Format::Json => {
            let report = Report {
                units: &reports,
                errors,
                warnings,
            };
            out.push_str(&super::json::document(&report)?);
            out.push('\n');
        }
        Format::Human => {
            let mut texts = SourceTexts::new();
            for unit in &units {
                for s in sources_of(unit) {
                    texts.add(&s.path, &s.bytes);
                }
            }
            for r in &reports {
                write!(out, "{}", render_human(&r.diagnostics, &texts))?;
                let verdict = match (r.ok, r.compiler) {
                    (true, Some(CompilerKind::Glslang)) => {
                        "ok (glslang's SPIR-V: naga cannot compile it)"
                    }
                    (true, _) => "ok",
                    (false, _) => "FAILED",
                };
                writeln!(out, "{}: {verdict}", r.name)?;
            }
            writeln!(
                out,
                "checked {} shader{}: {errors} error{}, {warnings} warning{}",
                reports.len(),
                if reports.len() == 1 { "" } else { "s" },
                if errors == 1 { "" } else { "s" },
                if warnings == 1 { "" } else { "s" },
            )?;
        }
    }
    out!("{out}");
    Ok(ExitCode::from(if failed {
        exit::FAILURE
    } else {
        exit::OK
    }))
}
