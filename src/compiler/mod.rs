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
//! - `glslang`: the second opinion (glslangValidator), on the original and adapted text
//! - `reflect`: SPIR-V -> [`PairInterface`], for both compilers' output
//! - `diagnostic`: errors and warnings on the student's file, line and column
//! - `cache`: results by content hash

pub mod adapt;
pub mod cache;
pub mod diagnostic;
pub mod discover;
pub mod driver;
pub mod external;
pub mod glslang;
pub mod naga_path;
pub mod reflect;
pub mod spirv_val;

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Duration;

use crate::interface::GlslType;
pub use diagnostic::Diagnostic;

/// The two programmable stages the framework uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Vertex,
    Fragment,
}

/// Which compiler produced the SPIR-V that is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CompilerKind {
    Naga,
    Glslang,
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

/// A vertex/fragment pair, e.g. `vsPhong_b.txt` + `fsPhong_b.txt` named `Phong_b`.
#[derive(Debug, Clone)]
pub struct PairSources {
    pub name: String,
    pub vertex: ShaderSource,
    pub fragment: ShaderSource,
}

/// A vertex input the vertex shader declares, at its fixed location.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
}

/// A varying shared by both stages, with the location the adapter gave it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VaryingBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
    /// `smooth`, `flat` or `noperspective`.
    pub interpolation: String,
}

/// Who supplies a uniform's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UniformSource {
    /// Filled by the runner from the scene (`crate::frame`).
    Framework,
    /// A user parameter: its default from the initialiser, overridable by name.
    User,
}

/// One member of the std140 uniform block at set 0, binding 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformMember {
    pub name: String,
    /// The type as the student declared it (bool stays bool here; it is carried
    /// as uint in the block).
    pub ty: GlslType,
    /// Byte offset inside the block, as reflected from the SPIR-V.
    pub offset: u32,
    pub source: UniformSource,
    /// The initialiser's value, scalar components in column-major order; `None`
    /// for framework uniforms and for user uniforms without initialiser (which
    /// then default to 0, with a warning at compile time).
    pub default: Option<Vec<f64>>,
}

/// The std140 block all loose uniforms are gathered into.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformBlock {
    pub set: u32,
    pub binding: u32,
    /// Total size in bytes (std140, rounded up to 16).
    pub size: u32,
    pub members: Vec<UniformMember>,
}

/// A `sampler2D` of the original source, split into a texture and a sampler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TextureBinding {
    pub name: String,
    pub set: u32,
    pub texture_binding: u32,
    pub sampler_binding: u32,
    /// The stages that sample it.
    pub stages: Vec<Stage>,
}

/// The fragment shader's single colour output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FragmentOutput {
    pub name: String,
    /// vec3 (alpha 1) or vec4.
    pub ty: GlslType,
}

/// Everything the runner needs to bind a compiled pair; written to
/// `NAME.interface.json` by `shadelab build`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairInterface {
    pub vertex_inputs: Vec<InputBinding>,
    pub varyings: Vec<VaryingBinding>,
    /// `None` when neither stage declares a uniform.
    pub uniform_block: Option<UniformBlock>,
    pub textures: Vec<TextureBinding>,
    pub fragment_output: FragmentOutput,
    /// Which compiler's SPIR-V was kept.
    pub compiler: CompilerKind,
    /// Why glslang's SPIR-V was kept, when it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback_reason: Option<String>,
}

/// A compiled pair, ready to draw.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompiledPair {
    pub name: String,
    pub vertex_spv: Vec<u32>,
    pub fragment_spv: Vec<u32>,
    pub interface: PairInterface,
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
}

/// A pair that did not compile: its errors, then its warnings.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompileFailure {
    pub diagnostics: Vec<Diagnostic>,
}
