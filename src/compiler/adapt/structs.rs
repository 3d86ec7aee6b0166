//! Struct uniforms of the free interface: their declarations, and their
//! types' definitions, which the uniform block needs before it.
//!
//! In: the stages' scans and the gathered uniforms. Out: a struct uniform's
//! block member, initial value and sampler bindings (`s.tex`); each struct uniform's
//! [`StructType`] (its definitions taken from the stage that declares it, each
//! after the structs it uses), the definitions' text for a stage's header, and
//! the names of the definitions the header takes over from the stages' text.
//! Also the scan's test of which structs the block can carry, their
//! initialisers' shapes, and the sampler members that are bound on their own
//! (`s.tex` of `uniform S s;`), which the block's definitions leave out.

use super::bindings::{
    initialiser_error, sampler_kind, Located, SamplerDecl, SamplerKind, StageScan, UniformDecl,
};
use super::constants::Shape;
use super::declarations::Declarator;
use super::declarations::StructDef;
use super::syntax::Expr;
use super::AdaptProblem;
use super::DeclaredUniform;
use crate::interface::GlslType;

/// A struct uniform's type: its name and the definitions the block needs,
/// (name, text) with each after those it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct StructType {
    pub name: String,
    pub definitions: Vec<(String, String)>,
}

/// The type of a struct uniform `ty` declared in `scan`, its definitions
/// copied from there.
pub fn struct_type(scan: &StageScan, ty: &str) -> StructType {
    let mut definitions = Vec::new();
    collect(scan, ty, 0, &mut definitions);
    StructType {
        name: ty.to_string(),
        definitions,
    }
}

/// Pushes the definitions of the structs `ty` uses, then its own.
fn collect(scan: &StageScan, ty: &str, depth: usize, out: &mut Vec<(String, String)>) {
    let Some(def) = struct_def(scan, ty) else {
        return;
    };
    if depth > 8 || out.iter().any(|(n, _)| n == ty) {
        return;
    }
    for m in &def.members {
        collect(scan, &m.ty, depth + 1, out);
    }
    // Written from the members, on one line: comments and line breaks stay
    // out of the header's line, and sampler members (bound on their own) go.
    let mut text = format!("struct {ty} {{");
    for m in def.members.iter().filter(|m| sampler_kind(&m.ty).is_none()) {
        let array = match &m.array {
            Some(a) => format!("[{}]", a.len.unwrap_or(0)),
            None => String::new(),
        };
        text.push_str(&format!(" {} {}{array};", m.ty, m.name));
    }
    text.push_str(" };");
    out.push((ty.to_string(), text));
}

/// The struct definitions of all struct uniforms, each once, in order.
fn definitions(uniforms: &[DeclaredUniform]) -> Vec<&(String, String)> {
    let mut out: Vec<&(String, String)> = Vec::new();
    for d in uniforms
        .iter()
        .filter_map(|u| u.structure.as_ref())
        .flat_map(|s| &s.definitions)
    {
        if !out.iter().any(|(n, _)| *n == d.0) {
            out.push(d);
        }
    }
    out
}

/// The names of the structs the header defines: each stage's own definition
/// of them goes.
pub fn hoisted(uniforms: &[DeclaredUniform]) -> Vec<String> {
    definitions(uniforms)
        .into_iter()
        .map(|(n, _)| n.clone())
        .collect()
}

/// The definitions, as one line of text for the header.
pub fn header_text(uniforms: &[DeclaredUniform]) -> String {
    definitions(uniforms)
        .into_iter()
        .map(|(_, text)| format!(" {text}"))
        .collect()
}

/// How deep structs inside a struct uniform may nest.
const MAX_STRUCT_DEPTH: usize = 8;

/// The struct named `ty`, if this stage defines it on its own.
pub fn struct_def<'s>(s: &'s StageScan, ty: &str) -> Option<&'s StructDef> {
    s.structs.iter().map(|(_, d)| d).find(|d| d.name == ty)
}

/// Whether `ty` is a struct this stage defines whose members (and theirs)
/// are types the block carries as they are, samplers (bound on their own),
/// or arrays of them of a known size: no bools or `mat2`s, and in each
/// struct at least one member that is not a sampler.
pub fn plain_struct(s: &StageScan, ty: &str, depth: usize) -> bool {
    let Some(def) = struct_def(s, ty).filter(|_| depth < MAX_STRUCT_DEPTH) else {
        return false;
    };
    def.members.iter().any(|m| sampler_kind(&m.ty).is_none())
        && def.members.iter().all(|m| {
            let sized = m
                .array
                .as_ref()
                .is_none_or(|a| a.len.is_some_and(|n| n > 0));
            let plain = match GlslType::from_name(&m.ty) {
                Some(t) => t.block_carrier() == t,
                None => sampler_kind(&m.ty).is_some() || plain_struct(s, &m.ty, depth + 1),
            };
            sized && plain
        })
}

/// The sampler members of the struct `ty` (and of its struct members),
/// each element of an array on its own: (path from a value of `ty`, such as
/// `.tex`, `.inner.tex` or `.tex[1]`; kind), in declaration order.
pub fn sampler_leaves(s: &StageScan, ty: &str) -> Vec<(String, SamplerKind)> {
    let mut out = Vec::new();
    push_leaves(s, ty, "", 0, &mut out);
    out
}

fn push_leaves(
    s: &StageScan,
    ty: &str,
    prefix: &str,
    depth: usize,
    out: &mut Vec<(String, SamplerKind)>,
) {
    let Some(def) = struct_def(s, ty).filter(|_| depth < MAX_STRUCT_DEPTH) else {
        return;
    };
    for m in &def.members {
        let paths: Vec<String> = match m.array.as_ref().map(|a| a.len) {
            None => vec![format!("{prefix}.{}", m.name)],
            Some(n) => (0..n.unwrap_or(0))
                .map(|k| format!("{prefix}.{}[{k}]", m.name))
                .collect(),
        };
        for path in paths {
            match sampler_kind(&m.ty) {
                Some(kind) => out.push((path, kind)),
                None => push_leaves(s, &m.ty, &path, depth + 1, out),
            }
        }
    }
}

/// The shape of a value of the struct `ty` (its members', and theirs), for
/// its initialiser; `None` where a member's type or size is unknown.
pub fn shape(s: &StageScan, ty: &str, depth: usize) -> Option<Shape> {
    let def = struct_def(s, ty).filter(|_| depth < MAX_STRUCT_DEPTH)?;
    let members = def
        .members
        .iter()
        .map(|m| {
            let one = match GlslType::from_name(&m.ty) {
                Some(t) => Shape::Value(t),
                None => shape(s, &m.ty, depth + 1)?,
            };
            Some(match &m.array {
                None => one,
                Some(a) => Shape::Array(Box::new(one), a.len?),
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(Shape::Struct(ty.to_string(), members))
}

/// The value of a struct uniform's initialiser (an array's when `array` is
/// its size), components in the order of the block's leaves.
pub fn initialiser(s: &StageScan, ty: &str, array: Option<u32>, init: &Expr) -> Option<Vec<f64>> {
    let one = shape(s, ty, 0)?;
    let whole = match array {
        Some(n) => Shape::Array(Box::new(one), n),
        None => one,
    };
    super::constants::evaluate_shaped(&s.toks, init, &whole)
}

/// A struct uniform `decl` of type `ty` (which [`plain_struct`] takes): its
/// block member with the initialiser's value, and a sampler of its own for
/// each sampler member, named by its path (`s.tex`, `s.inner.t[1]`), as GL
/// names it. Refuses an array size it cannot read, an initialiser it cannot
/// evaluate (samplers take none), and arrays of structs holding samplers.
pub fn struct_uniform(
    s: &StageScan,
    ty: &str,
    decl: &Declarator,
) -> Result<(UniformDecl, Vec<SamplerDecl>), Located> {
    let name = decl.name.clone();
    let span = decl.name_span.clone();
    let leaves = sampler_leaves(s, ty);
    let array = match decl.array.as_ref().map(|a| a.len) {
        None => None,
        Some(Some(n)) if n > 0 => match leaves.is_empty() {
            true => Some(n),
            false => return Err((AdaptProblem::SamplerStructArray { name }, Some(span))),
        },
        Some(_) => return Err((AdaptProblem::UniformArraySize { name }, Some(span))),
    };
    let default = match &decl.init {
        None => None,
        Some(init) => match initialiser(s, ty, array, init) {
            Some(v) => Some(v),
            None => return Err(initialiser_error(s, &name, ty, init)),
        },
    };
    let samplers = leaves
        .into_iter()
        .map(|(path, kind)| SamplerDecl {
            name: format!("{name}{path}"),
            kind,
            span: span.clone(),
        })
        .collect();
    let uniform = UniformDecl {
        name,
        ty: GlslType::Float,
        array,
        default,
        structure: Some(ty.to_string()),
        span,
    };
    Ok((uniform, samplers))
}

/// The identifier of a struct's sampler member in the adapted text: its
/// path with `.`, `[` and `]` as `_` (`s.tex[0]` is `s_tex_0`), made unlike
/// every identifier in `taken`.
pub fn leaf_ident(path: &str, taken: &std::collections::BTreeSet<&str>) -> String {
    let base: String = path
        .trim_end_matches(']')
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    super::rewrite::fresh_name(&base.replace("__", "_"), taken)
}
