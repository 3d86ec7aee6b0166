//! `shadelab shader-test`: piglit's `.shader_test` files run on Vulkan.
//!
//! In: files and folders (searched for `*.shader_test`), compile options and
//! a [`SessionOptions`]. Out: one [`FileResult`] per file (pass, fail or skip,
//! the first failure's message, the seconds it took), in the order the files
//! were given or found. Refuses: a path that does not exist ([`DiscoverError`],
//! a usage error), a machine without Vulkan ([`crate::gpu::GpuError`]).
//! Everything wrong with one file is that file's failure, never the run's.
//!
//! The stages, one module each: `parse` (sections), `require` (what
//! `[require]` asks), `commands` (`[test]` lines), `vertex_data`, `link`
//! (several sections of one stage -> one text), `fixed_function` (the stage a
//! file leaves out, as a shader), `clip` (user clip planes as clip
//! distances), `prepare` (parse + compile through
//! `crate::compiler::compile_pair` + plan, on the worker pool), `script`
//! (commands -> clears, draws, snapshots, probes), `uniforms` (std140 bytes),
//! `textures` (texture commands and GL's texture units; `piglit_textures`,
//! piglit's texels), `locations` (the varying-location guard), `draw` (the
//! plan on Vulkan, its textures in `draw_textures`), `probe` (piglit's probes
//! and tolerance), `report` (the PIGLIT line, JSON, JUnit).
//! docs/shader-test.md tells the whole story.

pub mod clip;
pub mod commands;
pub mod draw;
mod draw_textures;
pub mod fixed_function;
pub mod link;
pub mod locations;
pub mod parse;
pub mod piglit_textures;
mod point_size;
pub mod prepare;
mod primitive_id;
pub mod probe;
pub mod report;
pub mod require;
pub mod script;
pub mod textures;
pub mod uniforms;
pub mod vertex_data;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Instant;

use rayon::prelude::*;

use crate::compiler::{CompileOptions, CompilerKind};
use crate::gpu::GpuError;
pub use draw::{Session, SessionOptions};
use prepare::{Prepared, PreparedFile};

/// A file's result: the one place pass, fail and skip are named.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Pass,
    Fail,
    Skip,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::Skip => "skip",
        }
    }
}

/// What one file came to.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FileResult {
    /// As given on the command line, or as found in a given folder.
    pub file: PathBuf,
    pub result: Verdict,
    /// Why it failed or was skipped (the first failing probe, with its line).
    pub message: Option<String>,
    pub seconds: f64,
    /// Whose SPIR-V drew the picture the verdict rests on (`null` where
    /// nothing was drawn: a skip, a compile failure, `link error`).
    pub compiler: Option<CompilerKind>,
    /// Why glslang's SPIR-V was kept instead of naga's.
    pub fallback_reason: Option<String>,
}

/// A command-line path that names nothing to run.
#[derive(Debug, thiserror::Error)]
pub enum DiscoverError {
    #[error("{0}: no such file or folder")]
    Missing(PathBuf),
    #[error("{0}: no .shader_test files in this folder")]
    Empty(PathBuf),
    #[error("{path}: {source}")]
    Unreadable {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl crate::Classify for DiscoverError {
    fn class(&self) -> crate::ErrorClass {
        match self {
            DiscoverError::Missing(_) | DiscoverError::Empty(_) => crate::ErrorClass::Usage,
            DiscoverError::Unreadable { .. } => crate::ErrorClass::Input,
        }
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), DiscoverError> {
    let unreadable = |source| DiscoverError::Unreadable {
        path: dir.to_path_buf(),
        source,
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(unreadable)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(unreadable)?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "shader_test") {
            out.push(p);
        }
    }
    Ok(())
}

/// The files to run: each file as given, each folder's `*.shader_test`
/// files (searched recursively, in name order).
pub fn discover(paths: &[PathBuf]) -> Result<Vec<PathBuf>, DiscoverError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let before = out.len();
            walk(p, &mut out)?;
            if out.len() == before {
                return Err(DiscoverError::Empty(p.clone()));
            }
        } else if p.exists() {
            out.push(p.clone());
        } else {
            return Err(DiscoverError::Missing(p.clone()));
        }
    }
    Ok(out)
}

/// Runs every file: compiles on the worker pool while the GPU draws the
/// files already compiled, in order. `on_result` sees each result as it is
/// known. A file whose draw times out fails, and the run goes on with a new
/// [`Session`].
pub fn run(
    files: &[PathBuf],
    compile: &CompileOptions,
    session: SessionOptions,
    mut on_result: impl FnMut(&FileResult),
) -> Result<Vec<FileResult>, GpuError> {
    let mut gpu = Session::new(session.clone())?;
    let (tx, rx) = mpsc::channel::<(usize, PreparedFile)>();
    let mut results = Vec::with_capacity(files.len());
    std::thread::scope(|scope| -> Result<(), GpuError> {
        scope.spawn(move || {
            files
                .par_iter()
                .enumerate()
                .for_each_with(tx, |tx, (i, f)| {
                    let _ = tx.send((i, prepare::prepare(f, compile)));
                });
        });
        let mut waiting = BTreeMap::new();
        for (i, prepared) in rx {
            waiting.insert(i, prepared);
            while let Some(p) = waiting.remove(&results.len()) {
                let r = finish(&mut gpu, p, &session)?;
                on_result(&r);
                results.push(r);
            }
        }
        Ok(())
    })?;
    gpu.save_cache();
    Ok(results)
}

/// Draws a prepared file and runs its probes.
fn finish(
    gpu: &mut Session,
    p: PreparedFile,
    session: &SessionOptions,
) -> Result<FileResult, GpuError> {
    let (pair, plan, size) = match p.prepared {
        Prepared::Decided { verdict, message } => {
            return Ok(FileResult {
                file: p.file,
                result: verdict,
                message,
                seconds: p.seconds,
                compiler: None,
                fallback_reason: None,
            })
        }
        Prepared::Ready { pair, plan, size } => (pair, plan, size),
    };
    let result = |result, message, seconds| FileResult {
        file: p.file.clone(),
        result,
        message,
        seconds,
        compiler: Some(pair.interface.compiler),
        fallback_reason: pair.interface.fallback_reason.clone(),
    };
    let t = Instant::now();
    let seen = gpu.validation_messages().len();
    let drawn = gpu.execute(&pair, &plan, size);
    let seconds = p.seconds + t.elapsed().as_secs_f64();
    let pictures = match drawn {
        Ok(pictures) => pictures,
        Err(e) if e.abandons_device() => {
            *gpu = Session::new(session.clone())?;
            return Ok(result(Verdict::Fail, Some(e.to_string()), seconds));
        }
        Err(e) => return Ok(result(Verdict::Fail, Some(e.to_string()), seconds)),
    };
    let messages = gpu.validation_messages();
    if let Some(m) = messages.get(seen) {
        return Ok(result(
            Verdict::Fail,
            Some(format!("validation: {m}")),
            seconds,
        ));
    }
    for planned in &plan.probes {
        let fb = &pictures[planned.snapshot];
        if let Err(f) = probe::run_probe(fb, &planned.probe, planned.tolerance) {
            let message = format!("line {}: {f}", planned.line);
            return Ok(result(Verdict::Fail, Some(message), seconds));
        }
    }
    Ok(result(Verdict::Pass, None, seconds))
}
