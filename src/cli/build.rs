//! `shadelab build [PATHS] [--out DIR]`: flags -> [`CompileOptions`], then each
//! pair compiled and written as `NAME.vert.spv`, `NAME.frag.spv` and
//! `NAME.interface.json`. Writes nothing else, and nothing for a pair that fails.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use rayon::prelude::*;
use shadelab::compiler::diagnostic::{render_human, Diagnostic, SourceTexts};
use shadelab::compiler::discover::{discover, missing_partner, partner_path, CheckUnit};
use shadelab::compiler::{compile_pair, CompiledPair};
use shadelab::exit;

use super::args::CompileFlags;

use super::check::paths_or_default;

#[derive(Args, Debug)]
pub struct BuildArgs {
    /// Shader files, pairs or directories (default: glsl/).
    pub paths: Vec<PathBuf>,
    /// Where the SPIR-V and interface files go.
    #[arg(long, value_name = "DIR", default_value = "spirv")]
    pub out: PathBuf,
    /// Generic GLSL 1.50, not bound to the framework interface.
    #[arg(long)]
    pub free_interface: bool,
    #[command(flatten)]
    pub compile: CompileFlags,
}

/// The three files of a built pair.
pub fn output_paths(out: &Path, name: &str) -> [PathBuf; 3] {
    [
        out.join(format!("{name}.vert.spv")),
        out.join(format!("{name}.frag.spv")),
        out.join(format!("{name}.interface.json")),
    ]
}

fn write_outputs(out: &Path, pair: &CompiledPair) -> anyhow::Result<[PathBuf; 3]> {
    let paths = output_paths(out, &pair.name);
    let bytes = |words: &[u32]| -> Vec<u8> { words.iter().flat_map(|w| w.to_le_bytes()).collect() };
    let json = serde_json::to_string_pretty(&pair.interface)? + "\n";
    let contents = [
        bytes(&pair.vertex_spv),
        bytes(&pair.fragment_spv),
        json.into_bytes(),
    ];
    for (path, data) in paths.iter().zip(contents) {
        shadelab::output::save_bytes(path, &data)?;
    }
    Ok(paths)
}

/// A compiled pair with its warnings, or the diagnostics of its failure.
type PairOutcome = Result<(CompiledPair, Vec<Diagnostic>), Vec<Diagnostic>>;

pub fn run(args: BuildArgs) -> anyhow::Result<ExitCode> {
    let opts = args.compile.options(args.free_interface);
    shadelab::output::check_outputs(&[shadelab::output::Output::folder("--out", &args.out)], &[])?;
    let units = discover(&paths_or_default(&args.paths))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;

    let results: Vec<(String, PairOutcome)> = units
        .par_iter()
        .map(|unit| match unit {
            CheckUnit::Pair(pair) => (
                pair.name.clone(),
                compile_pair(pair, &opts)
                    .map(|c| (c.pair, c.warnings))
                    .map_err(|f| f.diagnostics),
            ),
            CheckUnit::Single { name, source, .. } => {
                let partner = partner_path(&source.path).unwrap_or_default();
                (
                    name.clone(),
                    Err(vec![missing_partner(&source.path, &partner)]),
                )
            }
        })
        .collect();

    let mut texts = SourceTexts::new();
    for unit in &units {
        match unit {
            CheckUnit::Pair(p) => {
                texts.add(&p.vertex.path, &p.vertex.bytes);
                texts.add(&p.fragment.path, &p.fragment.bytes);
            }
            CheckUnit::Single { source, .. } => texts.add(&source.path, &source.bytes),
        }
    }
    let mut failed = false;
    for (name, result) in results {
        match result {
            Ok((pair, warnings)) => {
                out!("{}", render_human(&warnings, &texts));
                let written = write_outputs(&args.out, &pair)?;
                let compiler = pair.interface.compiler.name();
                outln!(
                    "{name}: wrote {} ({compiler})",
                    written
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Err(diagnostics) => {
                failed = true;
                out!("{}", render_human(&diagnostics, &texts));
                outln!("{name}: FAILED, nothing written");
            }
        }
    }
    Ok(ExitCode::from(if failed {
        exit::FAILURE
    } else {
        exit::OK
    }))
}
