//! What one stage declares at global scope: its version, loose uniforms, samplers,
//! inputs and outputs, with their places.
//!
//! In: the parsed items of a stage. Out: a [`StageScan`] listing each interface
//! declaration with its type, span and initialiser value. Refuses (as
//! [`AdaptProblem`]s with spans): a missing or non-1.50 `#version`, struct
//! uniforms under the framework interface (the free interface takes structs of
//! plain members and samplers: `structs`), uniform arrays under the framework
//! interface (the free interface takes arrays whose size is a constant it can
//! read), uniform initialisers that are not constants it can evaluate.

use std::collections::{BTreeSet, HashMap};
use std::ops::Range;

use super::constants::{evaluate, evaluate_array, resolve_array_sizes};
use super::declarations::{Function, GlobalDecl, Item, Storage, StructDef, Tokens};
use super::legacy;
use super::legacy_state;
use super::lex::{tokenize, Token, TokenKind};
use super::limits;
use super::rewrite::{frag_coord_conventions, viewport_uniform, FragCoordConventions};
use super::structs::{self, plain_struct};
use super::syntax::{resolve, Body, Expr, Names};
use super::AdaptProblem;
use crate::compiler::Stage;
use crate::interface::GlslType;

/// The GLSL version a stage asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// `#version 150` or `150 core`: adapted.
    Glsl150,
    /// `#version 450`: passed through as written.
    Vulkan450,
}

/// A sampler type of GLSL 1.50 and what it becomes under Vulkan GLSL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplerKind {
    /// `sampler2D`: the combined type, also the constructor in the rewritten uses.
    pub combined: &'static str,
    /// `texture2D`: the separate image type.
    pub texture: &'static str,
    /// `sampler` or `samplerShadow`.
    pub sampler: &'static str,
}

const fn sk(combined: &'static str, texture: &'static str, sampler: &'static str) -> SamplerKind {
    SamplerKind {
        combined,
        texture,
        sampler,
    }
}

pub const SAMPLER_KINDS: [SamplerKind; 16] = [
    sk("sampler1D", "texture1D", "sampler"),
    sk("sampler2D", "texture2D", "sampler"),
    sk("sampler3D", "texture3D", "sampler"),
    sk("samplerCube", "textureCube", "sampler"),
    sk("sampler2DRect", "texture2DRect", "sampler"),
    sk("sampler1DArray", "texture1DArray", "sampler"),
    sk("sampler2DArray", "texture2DArray", "sampler"),
    sk("sampler1DShadow", "texture1D", "samplerShadow"),
    sk("sampler2DShadow", "texture2D", "samplerShadow"),
    sk("samplerCubeShadow", "textureCube", "samplerShadow"),
    sk("sampler2DArrayShadow", "texture2DArray", "samplerShadow"),
    sk("isampler2D", "itexture2D", "sampler"),
    sk("usampler2D", "utexture2D", "sampler"),
    sk("isampler3D", "itexture3D", "sampler"),
    sk("usampler3D", "utexture3D", "sampler"),
    sk("isamplerCube", "itextureCube", "sampler"),
];

pub fn sampler_kind(ty: &str) -> Option<SamplerKind> {
    SAMPLER_KINDS.iter().copied().find(|k| k.combined == ty)
}

/// A loose, non-sampler uniform.
#[derive(Debug, Clone)]
pub struct UniformDecl {
    pub name: String,
    /// The type, or the element type of an array.
    pub ty: GlslType,
    /// The element count of an array (free interface only).
    pub array: Option<u32>,
    /// Scalar components in column-major order, element after element.
    pub default: Option<Vec<f64>>,
    /// A struct uniform (free interface): the struct's name; `ty` is then a
    /// placeholder.
    pub structure: Option<String>,
    pub span: Range<usize>,
}

/// The interface name of element `k` of sampler array `array` (`tex[1]`).
pub fn sampler_element(array: &str, k: u32) -> String {
    format!("{array}[{k}]")
}

#[derive(Debug, Clone)]
pub struct SamplerDecl {
    /// The name, or an array element's (`tex[1]`, see [`sampler_element`]).
    pub name: String,
    pub kind: SamplerKind,
    pub span: Range<usize>,
}

/// An `in` or `out` of a stage: a variable, or an interface block as one unit.
#[derive(Debug, Clone)]
pub struct IoDecl {
    /// The variable's name, or the block's name.
    pub name: String,
    /// The type as written (the block name for blocks).
    pub ty: String,
    pub array: Option<u32>,
    /// Locations it takes (matrix columns times array length; blocks: the sum).
    pub slots: u32,
    /// An explicit `layout(location = N)` (450 sources, or 1.50 with the
    /// explicit-location extension): kept as written.
    pub location: Option<u32>,
    pub interpolation: String,
    pub span: Range<usize>,
    /// Block members: name, type, span, slots.
    pub members: Vec<(String, String, Range<usize>, u32)>,
    pub is_block: bool,
}

/// One stage, read.
pub struct StageScan<'a> {
    pub text: &'a str,
    pub toks: Tokens<'a>,
    pub items: Vec<Item>,
    pub version: Version,
    /// The version number (and profile) inside the `#version` line; empty at
    /// offset 0 when a generic file has none.
    pub version_span: Range<usize>,
    /// Whether the file has a `#version` line.
    pub has_version: bool,
    pub uniforms: Vec<UniformDecl>,
    pub samplers: Vec<SamplerDecl>,
    pub inputs: Vec<IoDecl>,
    pub outputs: Vec<IoDecl>,
    /// Item indices of the loose-uniform declarations (removed from the text).
    pub uniform_items: Vec<usize>,
    /// Item indices of the student's own uniform blocks (generic files): kept,
    /// with a std140 layout and a binding of their own.
    pub uniform_blocks: Vec<usize>,
    /// Struct types defined on their own, in order, with their item indices.
    pub structs: Vec<(usize, StructDef)>,
    /// Functions by name: item indices.
    pub functions: HashMap<String, Vec<usize>>,
    /// The compatibility built-ins a generic stage uses (`gl_Vertex`, ...),
    /// declared in `inputs` and `uniforms` like the student's own.
    pub legacy: Vec<&'static legacy::Builtin>,
    /// The GL state of struct type it reads (`gl_DepthRange`, ...), given
    /// as constants.
    pub state: Vec<&'static legacy_state::StateConstant>,
    /// What the stage's redeclarations of `gl_FragCoord` ask for (a
    /// fragment stage's; the defaults elsewhere).
    pub frag_coord: FragCoordConventions,
    /// The `vec2` uniform of the framebuffer's size that reads of
    /// `gl_FragCoord` under `origin_upper_left` use (declared by the student
    /// or added here).
    pub viewport_uniform: Option<&'static str>,
    /// The number `#version` declares (110 where there is none).
    pub declared_version: u32,
    pub idents: BTreeSet<&'a str>,
    /// The function bodies that parsed (`syntax`), in order.
    pub bodies: Vec<Body>,
    /// What every identifier token is, by scope.
    pub names: Names,
}

impl StageScan<'_> {
    /// The parsed body of function `f`, if it has one and it parsed (the
    /// bodies are in source order).
    pub fn body(&self, f: &Function) -> Option<&Body> {
        let (open, _) = f.body?;
        let k = self.bodies.binary_search_by_key(&open, |b| b.open).ok()?;
        self.bodies.get(k)
    }
}

/// A problem with a place: (problem, span in this stage's original text).
pub type Located = (AdaptProblem, Option<Range<usize>>);

/// Reads a stage. Errors are returned all at once where they are independent.
///
/// `generic` (the free interface): GLSL 1.10 to 1.50 are read, a file without
/// `#version` is 1.10, and uniform blocks are the student's own; otherwise only
/// 1.50 (and 450) are the course's.
pub fn scan(text: &str, stage: Stage, generic: bool) -> Result<StageScan<'_>, Vec<Located>> {
    let all = tokenize(text);
    let mut errors = Vec::new();
    let Some((version, version_span, declared_version)) =
        token_checks(text, &all, generic, &mut errors)
    else {
        return Err(errors);
    };
    let toks = Tokens::new(text, &all);
    let mut items = super::syntax::parse_unit(&toks);
    let idents = toks
        .toks
        .iter()
        .filter(|t| t.kind == TokenKind::Ident)
        .map(|t| &text[t.span.clone()])
        .collect();
    let mut s = StageScan {
        text,
        toks,
        items: Vec::new(),
        version,
        has_version: !version_span.is_empty(),
        version_span,
        uniforms: Vec::new(),
        samplers: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        uniform_items: Vec::new(),
        uniform_blocks: Vec::new(),
        structs: Vec::new(),
        functions: HashMap::new(),
        idents,
        legacy: Vec::new(),
        state: Vec::new(),
        declared_version,
        frag_coord: FragCoordConventions::default(),
        viewport_uniform: None,
        bodies: Vec::new(),
        names: Names::default(),
    };
    resolve_array_sizes(&mut items, &s.toks);
    sort_items(&mut s, &items, stage, generic, &mut errors);
    s.items = items;
    read_frag_coord_layout(&mut s, stage, generic);
    (s.bodies, s.names) = resolve(&s.toks, &s.items);
    errors.extend(limits::call_tree_too_large(&s));
    errors.extend(super::flow::recursion(&s));
    if version == Version::Glsl150 {
        errors.extend(super::spec_rules::check(&s));
        s.state = legacy_state::used(&s.idents, generic);
    }
    if generic && version == Version::Glsl150 {
        s.legacy = legacy::declare(&mut s, stage);
        legacy::declare_depth_modes(&mut s);
    }
    if errors.is_empty() {
        Ok(s)
    } else {
        Err(errors)
    }
}

/// The checks on the tokens before parsing (unterminated comment, version,
/// non-ASCII text, nesting), pushed to `errors`; the version read, or `None`
/// where the stage cannot be read further.
fn token_checks(
    text: &str,
    all: &[Token],
    generic: bool,
    errors: &mut Vec<Located>,
) -> Option<(Version, Range<usize>, u32)> {
    if let Some(t) = all
        .iter()
        .find(|t| t.kind == TokenKind::BlockComment { terminated: false })
    {
        errors.push((
            AdaptProblem::UnterminatedComment,
            Some(t.span.start..t.span.start + 2),
        ));
    }
    let version = match read_version(text, all, generic) {
        Ok(v) => v,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    if let Some(t) = all
        .iter()
        .find(|t| t.kind == TokenKind::Unknown && !text[t.span.clone()].is_ascii())
    {
        let ch = text[t.span.clone()].chars().next().unwrap_or('?');
        let start = t.span.start;
        errors.push((
            AdaptProblem::NonAscii { ch },
            Some(start..start + ch.len_utf8()),
        ));
    }
    if let Some(too_deep) = limits::nesting_limit(text, all) {
        errors.push(too_deep);
        return None;
    }
    Some(version)
}

/// Files each item of the stage under `s`: functions by name, uniforms,
/// uniform blocks, inputs and outputs; refused declarations go to `errors`.
fn sort_items(
    s: &mut StageScan,
    items: &[Item],
    stage: Stage,
    generic: bool,
    errors: &mut Vec<Located>,
) {
    let version = s.version;
    for (idx, item) in items.iter().enumerate() {
        match item {
            Item::Function(f) => s.functions.entry(f.name.clone()).or_default().push(idx),
            Item::Struct(Some(def)) => s.structs.push((idx, def.clone())),
            Item::Decl(d) => {
                let interpolation = d.interpolation.clone().unwrap_or_else(|| "smooth".into());
                match d.storage {
                    Storage::Uniform
                        if version == Version::Glsl150 && d.block.is_some() && generic =>
                    {
                        s.uniform_blocks.push(idx);
                    }
                    Storage::Uniform if version == Version::Glsl150 && d.block.is_some() => {
                        let name = d.block.as_ref().map(|b| b.name.clone()).unwrap_or_default();
                        let span = d.block.as_ref().map(|b| b.name_span.clone());
                        errors.push((AdaptProblem::UniformBlock { name }, span));
                    }
                    Storage::Uniform if version == Version::Glsl150 => {
                        s.uniform_items.push(idx);
                        loose_uniforms(s, d, generic, errors);
                    }
                    Storage::In | Storage::Out | Storage::Attribute | Storage::Varying
                        if !redeclares_builtin(d) =>
                    {
                        let list = io_decls(d, interpolation);
                        // `varying` is an output of the vertex stage and an input of
                        // the fragment stage; the caller sorts that out by stage.
                        match (d.storage, stage) {
                            (Storage::Out, _) | (Storage::Varying, Stage::Vertex) => {
                                s.outputs.extend(list)
                            }
                            _ => s.inputs.extend(list),
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

/// The loose uniforms of one declaration: samplers, and the members of the
/// block with their type and initialiser's value; other types, initialisers
/// that are not constant and (framework interface) arrays are errors.
fn loose_uniforms(s: &mut StageScan, d: &GlobalDecl, generic: bool, errors: &mut Vec<Located>) {
    for decl in &d.declarators {
        let span = decl.name_span.clone();
        let array_error = || {
            let name = decl.name.clone();
            let problem = if generic {
                AdaptProblem::UniformArraySize { name }
            } else {
                AdaptProblem::UniformArray { name }
            };
            (problem, Some(span.clone()))
        };
        if let Some(kind) = sampler_kind(&d.ty) {
            match decl.array.as_ref().map(|a| a.len) {
                None => s.samplers.push(SamplerDecl {
                    name: decl.name.clone(),
                    kind,
                    span,
                }),
                // Each element is a sampler of its own (`tex[1]`), as GL
                // lists them: GLSL 1.10 to 1.50 index them by constants only.
                Some(Some(n)) if generic && n > 0 => {
                    s.samplers.extend((0..n).map(|k| SamplerDecl {
                        name: sampler_element(&decl.name, k),
                        kind,
                        span: span.clone(),
                    }))
                }
                Some(_) => errors.push(array_error()),
            }
            continue;
        }
        if decl.array.is_some() && !generic {
            errors.push(array_error());
            continue;
        }
        if generic && plain_struct(s, &d.ty, 0) {
            match structs::struct_uniform(s, &d.ty, decl) {
                Ok((uniform, samplers)) => {
                    s.uniforms.push(uniform);
                    s.samplers.extend(samplers);
                }
                Err(e) => errors.push(e),
            }
            continue;
        }
        let Some(ty) = GlslType::from_name(&d.ty) else {
            errors.push((
                AdaptProblem::UniformType {
                    name: decl.name.clone(),
                    ty: d.ty.clone(),
                },
                Some(s.toks.span(d.ty_tok)),
            ));
            continue;
        };
        let declared_len = decl.array.as_ref().map(|a| a.len);
        let (default, array) = match (&decl.init, declared_len) {
            (None, None) => (None, None),
            (None, Some(Some(n))) if n > 0 => (None, Some(n)),
            (None, Some(_)) => {
                errors.push(array_error());
                continue;
            }
            (Some(init), None) => match evaluate(&s.toks, init, ty) {
                Some(v) => (Some(v), None),
                None => {
                    errors.push(initialiser_error(s, &decl.name, ty.name(), init));
                    continue;
                }
            },
            (Some(init), Some(len)) => match evaluate_array(&s.toks, init, ty, len) {
                Some((v, n)) => (Some(v), Some(n)),
                None => {
                    errors.push(initialiser_error(s, &decl.name, ty.name(), init));
                    continue;
                }
            },
        };
        s.uniforms.push(UniformDecl {
            name: decl.name.clone(),
            ty,
            array,
            default,
            structure: None,
            span,
        });
    }
}

/// The conventions a fragment stage's `gl_FragCoord` redeclaration asks
/// for, and under `origin_upper_left` the framebuffer's size: a uniform of
/// its own unless the student declares it.
fn read_frag_coord_layout(s: &mut StageScan, stage: Stage, generic: bool) {
    let Some((c, span)) = frag_coord_conventions(&s.items, &s.toks, stage) else {
        return;
    };
    s.frag_coord = c;
    if !c.upper_left {
        return;
    }
    let name = viewport_uniform(generic);
    s.viewport_uniform = Some(name);
    if !s.uniforms.iter().any(|u| u.name == name) {
        s.uniforms.push(UniformDecl {
            name: name.to_string(),
            ty: GlslType::Vec2,
            array: None,
            default: generic.then(|| vec![0.0, 0.0]),
            structure: None,
            span,
        });
    }
}

pub fn initialiser_error(s: &StageScan, name: &str, ty: &str, init: &Expr) -> Located {
    let name = name.to_string();
    let ty = ty.to_string();
    let (a, b) = init.tokens();
    (
        AdaptProblem::UniformInitialiser { name, ty },
        Some(s.toks.range(a, b)),
    )
}

/// A redeclaration of a built-in (`in vec4 gl_FragCoord;`, `out gl_PerVertex
/// {...};`): not an input or output of the student's.
pub fn redeclares_builtin(d: &GlobalDecl) -> bool {
    match &d.block {
        Some(b) => b.name.starts_with("gl_"),
        None => {
            !d.declarators.is_empty() && d.declarators.iter().all(|x| x.name.starts_with("gl_"))
        }
    }
}

/// The inputs or outputs one declaration makes: one per declarator, or one for
/// an interface block with its members.
fn io_decls(d: &GlobalDecl, interpolation: String) -> Vec<IoDecl> {
    if let Some(b) = &d.block {
        let members: Vec<_> = b
            .members
            .iter()
            .map(|m| {
                let n = m.array.as_ref().map_or(1, |a| a.len.unwrap_or(1));
                (
                    m.name.clone(),
                    m.ty.clone(),
                    m.name_span.clone(),
                    slots_of(&m.ty) * n,
                )
            })
            .collect();
        // An instance array (`} ifc[2];`) takes the block's locations once
        // per element.
        let array = d
            .declarators
            .first()
            .and_then(|x| x.array.as_ref())
            .map(|a| a.len.unwrap_or(1));
        let one: u32 = members.iter().map(|m| m.3).sum::<u32>().max(1);
        vec![IoDecl {
            name: b.name.clone(),
            ty: b.name.clone(),
            array,
            slots: one * array.unwrap_or(1),
            location: d.location,
            interpolation,
            span: b.name_span.clone(),
            members,
            is_block: true,
        }]
    } else {
        d.declarators
            .iter()
            .map(|decl| {
                let array = decl.array.as_ref().map(|a| a.len.unwrap_or(1));
                let one = if d.struct_members.is_empty() {
                    slots_of(&d.ty)
                } else {
                    d.struct_members
                        .iter()
                        .map(|m| {
                            slots_of(&m.ty) * m.array.as_ref().map_or(1, |a| a.len.unwrap_or(1))
                        })
                        .sum::<u32>()
                        .max(1)
                };
                IoDecl {
                    name: decl.name.clone(),
                    ty: d.ty.clone(),
                    array,
                    slots: one * array.unwrap_or(1),
                    // Only the first declarator gets the layout.
                    location: d.location.filter(|_| d.declarators.len() == 1),
                    interpolation: interpolation.clone(),
                    span: decl.name_span.clone(),
                    members: Vec::new(),
                    is_block: false,
                }
            })
            .collect()
    }
}

/// Locations a value of this type takes: one per matrix column.
pub fn slots_of(ty: &str) -> u32 {
    match ty.strip_prefix("mat").or_else(|| ty.strip_prefix("dmat")) {
        Some(rest) => rest
            .chars()
            .next()
            .and_then(|c| c.to_digit(10))
            .unwrap_or(1),
        None => 1,
    }
}

/// The GLSL versions a generic file may declare.
const GENERIC_VERSIONS: [&str; 5] = ["110", "120", "130", "140", "150"];

/// The version a stage asks for, the span of its number, and the number.
fn read_version(
    text: &str,
    all: &[Token],
    generic: bool,
) -> Result<(Version, Range<usize>, u32), Located> {
    let first = all
        .iter()
        .find(|t| !t.is_trivia() || t.kind == TokenKind::Preprocessor);
    let body = first.map(|f| text[f.span.clone()].trim_start_matches('#').trim_start());
    let rest = match (first, body.and_then(|b| b.strip_prefix("version"))) {
        (Some(f), Some(rest)) => (f, rest),
        // GLSL 1.10 needs no `#version`; the course's shaders do.
        _ if generic => return Ok((Version::Glsl150, 0..0, 110)),
        (Some(f), None) => {
            return Err((
                AdaptProblem::MissingVersion,
                Some(f.span.start..f.span.start + 1),
            ))
        }
        (None, _) => return Err((AdaptProblem::MissingVersion, None)),
    };
    let (first, rest) = rest;
    let line = &text[first.span.clone()];
    let words: Vec<&str> = rest.split_whitespace().collect();
    let rest_start = first.span.start + (line.len() - rest.len());
    let lead = rest.len() - rest.trim_start().len();
    let span = rest_start + lead..rest_start + rest.trim_end().len();
    match words.as_slice() {
        ["150"] | ["150", "core"] => Ok((Version::Glsl150, span, 150)),
        ["450"] | ["450", "core"] => Ok((Version::Vulkan450, span, 450)),
        ["150", "compatibility"] if generic => Ok((Version::Glsl150, span, 150)),
        [n] if generic && GENERIC_VERSIONS.contains(n) => {
            Ok((Version::Glsl150, span, n.parse().unwrap_or(110)))
        }
        _ => Err((
            if generic {
                AdaptProblem::UnsupportedVersion {
                    found: rest.trim().to_string(),
                }
            } else {
                AdaptProblem::WrongVersion {
                    found: rest.trim().to_string(),
                }
            },
            Some(span),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_version() {
        let v = |s: &str| {
            read_version(s, &tokenize(s), false)
                .map(|(v, _, _)| v)
                .map_err(|e| e.0.to_string())
        };
        assert_eq!(v("#version 150\n"), Ok(Version::Glsl150));
        assert_eq!(v("// x\n#version 150 core\n"), Ok(Version::Glsl150));
        assert_eq!(v("#version 450\n"), Ok(Version::Vulkan450));
        assert!(v("#version 330\n").unwrap_err().contains("1.50"));
        assert!(v("void main(){}").unwrap_err().contains("#version"));
        assert!(v("").unwrap_err().contains("#version"));
    }
}
