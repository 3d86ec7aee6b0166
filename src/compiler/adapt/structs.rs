//! Struct uniforms of the free interface: their types' definitions, which the
//! uniform block needs before it.
//!
//! In: the stages' scans and the gathered uniforms. Out: each struct uniform's
//! [`StructType`] (its definitions taken from the stage that declares it, each
//! after the structs it uses), the definitions' text for a stage's header, and
//! the names of the definitions the header takes over from the stages' text.
//! Also the scan's test of which structs the block can carry.

use super::bindings::StageScan;
use super::declarations::StructDef;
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
    // Token by token: comments and line breaks stay out of the header's line.
    let text: Vec<&str> = (def.first..=def.last).map(|k| scan.toks.s(k)).collect();
    out.push((ty.to_string(), text.join(" ")));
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
/// are types the block carries as they are, or arrays of them of a known
/// size: no samplers, bools or `mat2`s.
pub fn plain_struct(s: &StageScan, ty: &str, depth: usize) -> bool {
    let Some(def) = struct_def(s, ty).filter(|_| depth < MAX_STRUCT_DEPTH) else {
        return false;
    };
    !def.members.is_empty()
        && def.members.iter().all(|m| {
            let sized = m
                .array
                .as_ref()
                .is_none_or(|a| a.len.is_some_and(|n| n > 0));
            let plain = match GlslType::from_name(&m.ty) {
                Some(t) => t.block_carrier() == t,
                None => plain_struct(s, &m.ty, depth + 1),
            };
            sized && plain
        })
}
