//! Everything the adapter refuses or warns about, with its severity, where it
//! comes from (the adapter, a link between the stages, the file's text) and
//! what to do about it where the message alone does not say.

use super::super::diagnostic::{Origin, Severity};
use crate::interface::{self, GlslType};

/// Everything the adapter refuses or warns about.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdaptProblem {
    /// The preprocessor's own message (`crate::compiler::preprocess`).
    #[error("{message}")]
    Preprocessor { message: String, warning: bool },
    #[error("the file is not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { offset: usize },
    #[error("`{ch}` is not a character GLSL allows outside comments: names are ASCII letters, digits and `_`")]
    NonAscii { ch: char },
    #[error(
        "the expression is too deep to compile safely: {what}; split it into several statements"
    )]
    TooDeep { what: String },
    #[error("`main` grows past {} tokens once every call is inlined, as the Vulkan driver compiles it (a call tree that doubles at each level); call fewer functions per function", super::limits::MAX_INLINED_TOKENS)]
    CallTreeTooLarge,
    #[error(
        "uniform `{name}` takes {bytes} bytes; the uniform block holds at most {} bytes (64 KiB)",
        super::limits::MAX_UNIFORM_BYTES
    )]
    UniformTooLarge { name: String, bytes: u64 },
    #[error("uniform block array `{name}` has no size; a uniform block array must declare one (GLSL 1.50, section 4.3.7)")]
    UnsizedBlockArray { name: String },
    #[error("uniform block array `{name}` is indexed by `{index}`, which is not a constant expression (GLSL 1.50, section 4.3.7)")]
    BlockArrayIndex { name: String, index: String },
    #[error("layout qualifiers can only be declared at global scope (GLSL 1.50, section 4.3.8)")]
    LayoutOutsideGlobalScope,
    #[error("`{ty}` holds a sampler, and out and inout parameters cannot (GLSL 1.50, section 4.1.7: a sampler is only a uniform or an `in` parameter)")]
    OpaqueOut { ty: String },
    #[error("a function cannot return `{ty}`, which holds a sampler (GLSL 1.50, section 4.1.7)")]
    OpaqueReturn { ty: String },
    #[error("unterminated block comment: `/*` without `*/`")]
    UnterminatedComment,
    #[error("`{name}` calls itself ({cycle}); GLSL does not allow recursion, not even recursion that would end (GLSL 1.50, section 6.1)")]
    Recursion { name: String, cycle: String },
    #[error("the vertex stage never writes `gl_Position`, so nothing it draws lands on the screen; assign it in `main` (for example `gl_Position = ModelViewProjection * vec4(position, 1.0);`)")]
    NoPosition,
    #[error("this loop never ends once it starts: {why}, and nothing in it breaks, returns or discards; lavapipe stops a loop after 65,535 passes, but on a GPU the draw hangs")]
    EndlessLoop { why: String },
    #[error("missing `#version 150`: the first line of a course shader must be `#version 150`")]
    MissingVersion,
    #[error("`#version {found}`: GLSL 1.50 is expected (`#version 150` or `#version 150 core`)")]
    WrongVersion { found: String },
    #[error("`#version {found}`: generic GLSL is read from 1.10 to 1.50 (`#version 110` to `#version 150`)")]
    UnsupportedVersion { found: String },
    #[error("uniform `{name}` is an array; the framework interface takes single values only")]
    UniformArray { name: String },
    #[error("uniform array `{name}` has a size the adapter cannot read; give it an integer literal, a `#define`d number or a global `const int`")]
    UniformArraySize { name: String },
    #[error("uniform `{name}` is an array of structs holding samplers; the adapter binds the samplers of single struct uniforms only")]
    SamplerStructArray { name: String },
    #[error("uniform block `{name}`: the framework takes loose uniforms (`uniform vec3 name;`), which it gathers into one block itself")]
    UniformBlock { name: String },
    #[error(
        "uniform `{name}` has type `{ty}`; uniforms are scalars, vectors, matrices or samplers"
    )]
    UniformType { name: String, ty: String },
    #[error("the initialiser of uniform `{name}` is not a constant `{ty}` the adapter can evaluate (use literals, constructors such as `vec3(1.0, 0.5, 0.0)`, and + - * /)")]
    UniformInitialiser { name: String, ty: String },
    #[error("framework uniform `{name}` must have type `{expected}`, not `{found}`")]
    FrameworkUniformType {
        name: String,
        expected: GlslType,
        found: String,
    },
    #[error("`{name}` is the scene's normal map and must be declared `uniform sampler2D {name};`")]
    NormalMapType { name: String },
    #[error("uniform `{name}` is declared `{vertex}` in the vertex shader and `{fragment}` in the fragment shader")]
    UniformTypeConflict {
        name: String,
        vertex: String,
        fragment: String,
    },
    #[error("unknown vertex input `{name}`")]
    UnknownVertexInput { name: String },
    #[error("vertex input `{name}` must have type `{expected}`, not `{found}`")]
    VertexInputType {
        name: String,
        expected: GlslType,
        found: String,
    },
    #[error("vertex input `{name}` is at location {expected} in the framework, not {found}; write `layout(location = {expected})` or leave the layout out")]
    VertexInputLocation {
        name: String,
        found: u32,
        expected: u32,
    },
    #[error("fragment input `{name}` is never written by the vertex shader (it declares no `out` named `{name}`)")]
    MissingVarying { name: String },
    #[error("varying `{name}` is `{vertex}` in the vertex shader but `{fragment}` in the fragment shader")]
    VaryingTypeMismatch {
        name: String,
        vertex: String,
        fragment: String,
    },
    #[error("varying `{name}` is `{vertex}` in the vertex shader but `{fragment}` in the fragment shader")]
    InterpolationMismatch {
        name: String,
        vertex: String,
        fragment: String,
    },
    #[error("the fragment shader declares {count} outputs; the framework takes one `out vec3` or `out vec4`")]
    FragmentOutputCount { count: usize },
    #[error("fragment output `{name}` has type `{found}`; it must be `vec3` or `vec4`")]
    FragmentOutputType { name: String, found: String },
    #[error("the fragment shader has no colour output: declare `out vec4 NAME;` (or `out vec3`)")]
    NoFragmentOutput,
    #[error("uniform `{ty} {name}` is not a framework matrix{}; user parameters are scalars and vectors, and an unknown matrix would be 0 and draw nothing",
        suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownMatrixUniform {
        name: String,
        ty: GlslType,
        suggestion: Option<String>,
    },
    #[error("user parameter `{name}` is one or two letters from the framework uniform `{framework}`; as written it is a user parameter, not `{framework}`")]
    NearFrameworkName { name: String, framework: String },
    #[error("sampler `{name}` is not the framework's `texNormalMap`; it is drawn as a 1x1 white texture")]
    UnknownSampler { name: String },
    #[error("`{old}` is deprecated since GLSL 1.30; use {new}")]
    Deprecated { old: String, new: String },
    #[error("user uniform `{name}` has no initialiser; it defaults to 0")]
    NoInitialiser { name: String },
}

impl AdaptProblem {
    pub(super) fn severity(&self) -> Severity {
        match self {
            AdaptProblem::Preprocessor { warning: true, .. }
            | AdaptProblem::Deprecated { .. }
            | AdaptProblem::NoInitialiser { .. }
            | AdaptProblem::NearFrameworkName { .. }
            | AdaptProblem::UnknownSampler { .. }
            | AdaptProblem::EndlessLoop { .. } => Severity::Warning,
            _ => Severity::Error,
        }
    }

    pub(super) fn origin(&self) -> Origin {
        match self {
            AdaptProblem::NotUtf8 { .. } | AdaptProblem::NonAscii { .. } => Origin::Io,
            AdaptProblem::UniformTypeConflict { .. }
            | AdaptProblem::MissingVarying { .. }
            | AdaptProblem::VaryingTypeMismatch { .. }
            | AdaptProblem::InterpolationMismatch { .. } => Origin::Link,
            _ => Origin::Adapter,
        }
    }

    /// What to do about it, where the message alone does not say.
    pub(super) fn notes(&self) -> Vec<String> {
        match self {
            AdaptProblem::UnknownVertexInput { .. } | AdaptProblem::VertexInputType { .. } => {
                let list = interface::VERTEX_INPUTS.map(|v| format!("in {} {}", v.ty, v.name));
                vec![format!("the vertex inputs are: {}", list.join(", "))]
            }
            AdaptProblem::FrameworkUniformType { .. } => {
                let list = interface::FRAMEWORK_UNIFORMS.map(|u| format!("{} {}", u.ty, u.name));
                vec![format!("the framework uniforms are: {}", list.join(", "))]
            }
            _ => Vec::new(),
        }
    }
}
