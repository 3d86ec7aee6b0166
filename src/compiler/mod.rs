//! GLSL 1.50 pair -> SPIR-V pair plus the reflected interface.
//!
//! In: a vertex and a fragment shader as the student wrote them (GLSL 1.50, plain
//! text files). Out: a [`CompiledPair`]: the two SPIR-V modules the runner draws
//! with, and the [`PairInterface`] it binds by. Refuses: anything that does not
//! compile as GLSL 1.50, anything that breaks the framework interface
//! (`crate::interface`), with diagnostics on the student's own lines.
//!
//! The stages of the pipeline, one module each:
//! - `adapt`: GLSL 1.50 -> Vulkan GLSL 450 text + source map + declared interface
//! - `naga_path`: adapted text -> naga module -> validated -> SPIR-V (panics guarded)
//! - `glslang`: the second opinion (glslang), on the original and adapted text
//! - `glslang_worker`: glslang in persistent, crash-isolated worker processes
//! - `reflect`: SPIR-V -> [`PairInterface`], for both compilers' output
//! - `spirv_val`: spirv-val on every SPIR-V produced
//! - `verdict`: the verdicts (which SPIR-V is kept, what the student is told)
//! - `diagnostic`: errors and warnings on the student's file, line and column
//! - `cache`: results by content hash
//! - `discover`: command-line paths and problem names -> pairs
//! - `subprocess`: glslangValidator and spirv-val under a time limit
//! - `pair_interface`: the [`PairInterface`] the runner binds by
//! - `pipeline`: the one path through them: [`compile_pair`] for a pair,
//!   [`compile_single`] for a lone file; every command compiles through it
//!
//! `docs/compiler.md` tells the whole story.

pub mod adapt;
pub mod cache;
pub mod diagnostic;
pub mod discover;
pub mod glslang;
pub mod glslang_worker;
pub mod naga_path;
pub mod pair_interface;
mod pipeline;
pub mod preprocess;
pub mod reflect;
pub mod spirv_val;
pub mod subprocess;
pub mod verdict;

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Duration;

pub use diagnostic::Diagnostic;
pub use pair_interface::{
    CompiledPair, FragmentOutput, InputBinding, PairInterface, TextureBinding, UniformBlock,
    UniformMember, UniformSource, VaryingBinding,
};
pub use pipeline::{compile_pair, compile_pair_early, compile_single, EarlyCompile};

/// The two programmable stages the framework uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Vertex,
    Fragment,
}

impl Stage {
    /// `vertex` or `fragment`, as messages say it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Fragment => "fragment",
        }
    }
}

/// Which compiler produced the SPIR-V that is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CompilerKind {
    Naga,
    Glslang,
}

/// How many pictures each compiler's SPIR-V drew (`shader-test`'s files,
/// `grade`'s problems): `{"naga": N, "glslang": M}` in the JSON.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct DrawnBy {
    pub naga: usize,
    pub glslang: usize,
}

impl DrawnBy {
    /// Counts one result: drawn by `compiler`, or not drawn (`None`).
    pub fn count(&mut self, compiler: Option<CompilerKind>) {
        match compiler {
            Some(CompilerKind::Naga) => self.naga += 1,
            Some(CompilerKind::Glslang) => self.glslang += 1,
            None => {}
        }
    }
}

impl std::fmt::Display for DrawnBy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "drawn from naga's SPIR-V: {}, from glslang's: {}",
            self.naga, self.glslang
        )
    }
}

impl CompilerKind {
    /// The name every command prints and writes (`naga`, `glslang`).
    pub fn name(self) -> &'static str {
        match self {
            CompilerKind::Naga => "naga",
            CompilerKind::Glslang => "glslang",
        }
    }
}

/// One shader file as the student wrote it.
#[derive(Debug, Clone)]
pub struct ShaderSource {
    /// Shown in diagnostics, as given on the command line.
    pub path: PathBuf,
    /// The file's bytes; non-UTF-8 input is a diagnostic, not a panic.
    pub bytes: Vec<u8>,
    pub stage: Stage,
}

/// The UTF-8 byte-order mark some Windows editors put at the start of a file.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

impl ShaderSource {
    /// A file's contents as a shader; a leading UTF-8 byte-order mark is
    /// dropped (no compiler reads it, and the student cannot see it), and a
    /// carriage return alone (an old Mac editor's line end) is a line feed:
    /// GLSL ends a line at either (section 3.1), and the same number of
    /// bytes keeps every place where it was.
    pub fn new(path: impl Into<PathBuf>, mut bytes: Vec<u8>, stage: Stage) -> ShaderSource {
        if bytes.starts_with(UTF8_BOM) {
            bytes.drain(..UTF8_BOM.len());
        }
        for i in 0..bytes.len() {
            if bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n') {
                bytes[i] = b'\n';
            }
        }
        ShaderSource {
            path: path.into(),
            bytes,
            stage,
        }
    }
}

/// A vertex/fragment pair, e.g. `vsPhong_b.txt` + `fsPhong_b.txt` named `Phong_b`.
#[derive(Debug, Clone)]
pub struct PairSources {
    pub name: String,
    pub vertex: ShaderSource,
    pub fragment: ShaderSource,
}

/// How [`compile_pair`] runs.
#[derive(Debug, Clone, Default)]
pub struct CompileOptions {
    /// Ask glslang for its second opinion (original and adapted text).
    pub glslang: bool,
    /// A missing or crashing glslang is an error instead of a warning.
    pub require_glslang: bool,
    /// Keep this compiler's SPIR-V or fail (the runner's `--compiler`).
    pub force: Option<CompilerKind>,
    /// Generic GLSL 1.50, not bound to the framework interface.
    pub free_interface: bool,
    /// The cache folder; `None` compiles every time.
    pub cache: Option<PathBuf>,
}

impl CompileOptions {
    /// How every command compiles unless its flags say otherwise: glslang's
    /// second opinion on, the framework interface, naga's SPIR-V where naga
    /// can, the user's compile cache. `check`, `render`, `view`, `accuracy`,
    /// `tradeoffs` and the library's callers all start from this one value, so
    /// one pair gets one verdict and one set of messages everywhere.
    pub fn standard() -> CompileOptions {
        CompileOptions {
            glslang: true,
            require_glslang: false,
            force: None,
            free_interface: false,
            cache: cache::default_dir(),
        }
    }
}

/// Where the time of one compile went.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CompileTimings {
    pub adapt: Duration,
    pub naga: Duration,
    pub glslang_original: Duration,
    pub glslang_adapted: Duration,
    pub spirv_val: Duration,
    pub reflect: Duration,
    pub total: Duration,
}

/// A pair that compiled, with the warnings on the way.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub pair: CompiledPair,
    pub warnings: Vec<Diagnostic>,
    pub from_cache: bool,
    pub timings: CompileTimings,
    /// The files' text, to show the warnings in.
    pub texts: diagnostic::SourceTexts,
}

impl Compiled {
    /// The warnings as every command prints them (empty when there are none).
    pub fn warnings_report(&self) -> String {
        diagnostic::render_human(&self.warnings, &self.texts)
    }
}

/// A pair (or a lone file) that did not compile: its errors, then its warnings,
/// with the files' text to show them in.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{name} did not compile")]
pub struct CompileFailure {
    /// The pair's name (`Phong_b`), or the lone file's path.
    pub name: String,
    pub diagnostics: Vec<Diagnostic>,
    pub texts: diagnostic::SourceTexts,
}

impl CompileFailure {
    pub fn new(name: &str, sources: &[&ShaderSource], diagnostics: Vec<Diagnostic>) -> Self {
        CompileFailure {
            name: name.to_string(),
            diagnostics,
            texts: verdict::source_texts(sources.iter().copied()),
        }
    }

    /// The diagnostics as every command prints them: codespan snippets of the
    /// student's files, errors first.
    pub fn report(&self) -> String {
        diagnostic::render_human(&self.diagnostics, &self.texts)
    }

    /// What every command prints for it on stderr: the diagnostics, then one
    /// line naming what did not compile.
    pub fn printed(&self) -> String {
        format!("{}error: {self}\n", self.report())
    }
}

/// A single file compiled alone (a `check` of a file without its partner).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompiledStage {
    pub stage: Stage,
    pub spv: Vec<u32>,
    pub compiler: CompilerKind,
    pub fallback_reason: Option<String>,
    pub warnings: Vec<Diagnostic>,
    #[serde(skip)]
    pub from_cache: bool,
}
