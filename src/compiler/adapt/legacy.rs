//! The compatibility-profile built-ins of generic GLSL (piglit's tests, older
//! tutorials): `gl_Vertex` and the other fixed-function vertex inputs, the
//! colour and texture-coordinate varyings (`gl_FrontColor`, `gl_TexCoord[]`),
//! the fixed-function matrices and `ftransform()`.
//!
//! In: a generic stage's [`StageScan`]. Out: the built-ins it uses, each turned
//! into an ordinary input or user uniform under a name of the adapter's
//! (`gl_Vertex` -> `in vec4 shadelab_Vertex`, `gl_ModelViewProjectionMatrix` ->
//! a member of the uniform block), which the interface lists under the GL name,
//! so a runner binds `gl_Vertex` and sets `gl_ModelViewProjectionMatrix` by the
//! names the test uses. A sampler a legacy shadow lookup (`shadow2D(tex, ...)`)
//! reads gets an `int` member [`depth_mode_uniform`] too: GL's depth texture
//! mode (0 luminance, 1 intensity, 2 alpha, 3 red), which spreads the lookup's
//! result over its `vec4` and which the runner sets from the texture's state.
//! Refuses nothing; the framework mode never calls it (the course's interface
//! has its own names).

use std::ops::Range;

use super::bindings::{IoDecl, StageScan, UniformDecl};
use super::lex::TokenKind;
use crate::compiler::Stage;
use crate::interface::GlslType;

/// What a built-in is in the stage that uses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A vertex attribute (vertex stage).
    VertexInput,
    /// A varying the vertex stage writes (`gl_FrontColor`).
    VertexOutput,
    /// A varying the fragment stage reads (`gl_Color` there is the
    /// interpolated `gl_FrontColor`).
    FragmentInput,
    /// A uniform, in either stage.
    Uniform,
}

/// One compatibility built-in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Builtin {
    /// The name the interface lists it under; for a varying, the name both
    /// stages share (`gl_FrontColor`).
    pub name: &'static str,
    /// The identifier the stage's source uses (`gl_Color` for the fragment
    /// stage's `gl_FrontColor`).
    pub spelled: &'static str,
    pub ty: GlslType,
    /// The element count of an array built-in (`gl_TexCoord`).
    pub array: Option<u32>,
    pub kind: Kind,
    /// GL's value of a uniform no runner sets (`gl_NormalScale`: 1).
    pub initial: Option<f64>,
}

impl Builtin {
    /// The stage it belongs to; `None`: either.
    fn stage(&self) -> Option<Stage> {
        match self.kind {
            Kind::VertexInput | Kind::VertexOutput => Some(Stage::Vertex),
            Kind::FragmentInput => Some(Stage::Fragment),
            Kind::Uniform => None,
        }
    }
}

const fn b(name: &'static str, ty: GlslType, kind: Kind) -> Builtin {
    Builtin {
        name,
        spelled: name,
        ty,
        array: None,
        kind,
        initial: None,
    }
}

const fn read_as(spelled: &'static str, name: &'static str) -> Builtin {
    Builtin {
        name,
        spelled,
        ty: GlslType::Vec4,
        array: None,
        kind: Kind::FragmentInput,
        initial: None,
    }
}

/// GL's `gl_MaxTextureCoords` on Mesa: the length of `gl_TexCoord[]`,
/// whatever length a stage redeclares it with, so that both stages agree.
pub const MAX_TEXTURE_COORDS: u32 = 8;

/// `gl_TexCoord[]`, the texture coordinates the vertex stage writes and the
/// fragment stage reads.
const fn tex_coord(kind: Kind) -> Builtin {
    Builtin {
        name: "gl_TexCoord",
        spelled: "gl_TexCoord",
        ty: GlslType::Vec4,
        array: Some(MAX_TEXTURE_COORDS),
        kind,
        initial: None,
    }
}

/// The built-ins the adapter provides: the attributes, varyings and matrices
/// of GLSL 1.20's section 7 (the state of struct type and the constant state
/// are `legacy_state`'s). A vertex output the fragment stage does not read
/// (`gl_BackColor`, `gl_ClipVertex`: a runner without two-sided lighting or
/// user clip planes) is written and goes nowhere, as in GL.
pub const BUILTINS: [Builtin; 43] = [
    b("gl_Vertex", GlslType::Vec4, Kind::VertexInput),
    b("gl_Normal", GlslType::Vec3, Kind::VertexInput),
    b("gl_Color", GlslType::Vec4, Kind::VertexInput),
    b("gl_SecondaryColor", GlslType::Vec4, Kind::VertexInput),
    b("gl_FogCoord", GlslType::Float, Kind::VertexInput),
    b("gl_MultiTexCoord0", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord1", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord2", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord3", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord4", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord5", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord6", GlslType::Vec4, Kind::VertexInput),
    b("gl_MultiTexCoord7", GlslType::Vec4, Kind::VertexInput),
    b("gl_FrontColor", GlslType::Vec4, Kind::VertexOutput),
    b("gl_FrontSecondaryColor", GlslType::Vec4, Kind::VertexOutput),
    b("gl_BackColor", GlslType::Vec4, Kind::VertexOutput),
    b("gl_BackSecondaryColor", GlslType::Vec4, Kind::VertexOutput),
    b("gl_FogFragCoord", GlslType::Float, Kind::VertexOutput),
    b("gl_ClipVertex", GlslType::Vec4, Kind::VertexOutput),
    read_as("gl_Color", "gl_FrontColor"),
    read_as("gl_SecondaryColor", "gl_FrontSecondaryColor"),
    b("gl_FogFragCoord", GlslType::Float, Kind::FragmentInput),
    tex_coord(Kind::VertexOutput),
    tex_coord(Kind::FragmentInput),
    b(
        "gl_ModelViewProjectionMatrix",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b("gl_ModelViewMatrix", GlslType::Mat4, Kind::Uniform),
    b("gl_ProjectionMatrix", GlslType::Mat4, Kind::Uniform),
    b("gl_NormalMatrix", GlslType::Mat3, Kind::Uniform),
    b("gl_TextureMatrix0", GlslType::Mat4, Kind::Uniform),
    b("gl_ModelViewMatrixInverse", GlslType::Mat4, Kind::Uniform),
    b("gl_ProjectionMatrixInverse", GlslType::Mat4, Kind::Uniform),
    b(
        "gl_ModelViewProjectionMatrixInverse",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b("gl_ModelViewMatrixTranspose", GlslType::Mat4, Kind::Uniform),
    b(
        "gl_ProjectionMatrixTranspose",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b(
        "gl_ModelViewProjectionMatrixTranspose",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b(
        "gl_ModelViewMatrixInverseTranspose",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b(
        "gl_ProjectionMatrixInverseTranspose",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    b(
        "gl_ModelViewProjectionMatrixInverseTranspose",
        GlslType::Mat4,
        Kind::Uniform,
    ),
    Builtin {
        initial: Some(1.0),
        ..b("gl_NormalScale", GlslType::Float, Kind::Uniform)
    },
    texture_matrix("gl_TextureMatrix"),
    texture_matrix("gl_TextureMatrixInverse"),
    texture_matrix("gl_TextureMatrixTranspose"),
    texture_matrix("gl_TextureMatrixInverseTranspose"),
];

/// A matrix per texture unit (`gl_TextureMatrix[]`), the runner's to set.
const fn texture_matrix(name: &'static str) -> Builtin {
    Builtin {
        array: Some(MAX_TEXTURE_COORDS),
        ..b(name, GlslType::Mat4, Kind::Uniform)
    }
}

/// `ftransform()`: the fixed-function transform of `gl_Vertex`.
pub const FTRANSFORM: &str = "ftransform";

/// The built-in a stage means by `spelled`.
pub fn builtin_in(spelled: &str, stage: Stage) -> Option<&'static Builtin> {
    BUILTINS
        .iter()
        .find(|b| b.spelled == spelled && b.stage().is_none_or(|s| s == stage))
}

/// A built-in uniform by name (the runner sets them).
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS
        .iter()
        .find(|b| b.name == name && b.kind == Kind::Uniform)
}

/// The name the adapted text uses for a built-in (`gl_` names are reserved).
pub fn adapted_name(name: &str) -> String {
    format!("shadelab_{}", name.trim_start_matches("gl_"))
}

/// The built-ins `scan` uses, in table order, with the span of the first use;
/// `ftransform()` uses `gl_Vertex` and `gl_ModelViewProjectionMatrix`.
fn used(scan: &StageScan, stage: Stage) -> Vec<(&'static Builtin, Range<usize>)> {
    let t = &scan.toks;
    let mut out: Vec<(&'static Builtin, Range<usize>)> = Vec::new();
    let mut add = |b: &'static Builtin, span: Range<usize>| {
        if !out.iter().any(|(o, _)| o.name == b.name) {
            out.push((b, span));
        }
    };
    let user_ftransform = scan.functions.contains_key(FTRANSFORM);
    for (i, tok) in t.toks.iter().enumerate() {
        if tok.kind != TokenKind::Ident || (i > 0 && t.s(i - 1) == ".") {
            continue;
        }
        let word = t.s(i);
        if word == FTRANSFORM && !user_ftransform && stage == Stage::Vertex {
            for name in ["gl_Vertex", "gl_ModelViewProjectionMatrix"] {
                add(
                    builtin_in(name, stage).expect("in the table"),
                    tok.span.clone(),
                );
            }
        } else if let Some(b) = builtin_in(word, stage) {
            add(b, tok.span.clone());
        }
    }
    out.sort_by_key(|(b, _)| BUILTINS.iter().position(|x| x.name == b.name));
    out
}

/// Adds the built-ins a generic stage uses to its inputs and uniforms, as if
/// declared where first used; returns them for the rewrite's header.
pub fn declare(scan: &mut StageScan, stage: Stage) -> Vec<&'static Builtin> {
    let used = used(scan, stage);
    for (b, span) in &used {
        match b.kind {
            Kind::VertexInput | Kind::FragmentInput | Kind::VertexOutput => {
                let decl = IoDecl {
                    name: b.name.to_string(),
                    ty: b.ty.name().to_string(),
                    array: b.array,
                    slots: b.array.unwrap_or(1),
                    location: None,
                    interpolation: "smooth".into(),
                    span: span.clone(),
                    members: Vec::new(),
                    is_block: false,
                };
                match b.kind {
                    Kind::VertexOutput => scan.outputs.push(decl),
                    _ => scan.inputs.push(decl),
                }
            }
            Kind::Uniform => scan.uniforms.push(UniformDecl {
                name: b.name.to_string(),
                ty: b.ty,
                array: b.array,
                default: b.initial.map(|v| vec![v]),
                structure: None,
                span: span.clone(),
            }),
        }
    }
    used.into_iter().map(|(b, _)| b).collect()
}

/// The block member that carries GL's depth texture mode of `sampler`.
pub fn depth_mode_uniform(sampler: &str) -> String {
    format!("shadelab_depth_mode_{sampler}")
}

/// The helper the rewritten legacy shadow lookups call: the comparison's
/// result spread as `mode` (see [`depth_mode_uniform`]) says.
pub const DEPTH_MODE_HELPER: &str = " vec4 shadelab_depth_mode(float r, int m) { return m == 1 ? vec4(r) : m == 2 ? vec4(0.0, 0.0, 0.0, r) : m == 3 ? vec4(r, 0.0, 0.0, 1.0) : vec4(r, r, r, 1.0); }";

/// Whether `word` is a legacy shadow lookup (`shadow2DProj` ...).
pub fn is_shadow_lookup(word: &str) -> bool {
    (word.starts_with("shadow1D") || word.starts_with("shadow2D"))
        && ["", "Lod", "Proj", "ProjLod"].contains(&&word[8..])
}

/// The sampler uniform a legacy shadow lookup at token `i` reads by name, if
/// it reads one.
pub fn shadow_lookup_sampler<'s>(scan: &'s StageScan, i: usize) -> Option<&'s str> {
    let t = &scan.toks;
    let word = t.s(i);
    let plain = t.toks[i].kind == TokenKind::Ident && (i == 0 || t.s(i - 1) != ".");
    if !plain || !is_shadow_lookup(word) || scan.functions.contains_key(word) || t.s(i + 1) != "(" {
        return None;
    }
    let arg = t.s(i + 2);
    (t.s(i + 3) == "," && scan.samplers.iter().any(|s| s.name == arg)).then_some(arg)
}

/// Declares the depth-mode member of every sampler a legacy shadow lookup of
/// the stage reads by name.
pub fn declare_depth_modes(scan: &mut StageScan) {
    let mut found: Vec<(String, Range<usize>)> = Vec::new();
    for i in 0..scan.toks.toks.len() {
        if let Some(name) = shadow_lookup_sampler(scan, i) {
            if !found.iter().any(|(n, _)| n == name) {
                found.push((name.to_string(), scan.toks.span(i)));
            }
        }
    }
    for (name, span) in found {
        scan.uniforms.push(UniformDecl {
            name: depth_mode_uniform(&name),
            ty: GlslType::Int,
            array: None,
            default: Some(vec![0.0]),
            structure: None,
            span,
        });
    }
}
