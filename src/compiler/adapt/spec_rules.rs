//! Rules of the GLSL 1.10 to 1.50 specifications that glslang does not
//! enforce, so that a shader it accepts would still be wrong on a conforming
//! GL driver (each found by piglit's compiler tests):
//! - a uniform block array must have a size (GLSL 1.50, 4.3.7);
//! - a uniform block array is indexed only by constant expressions (4.3.7):
//!   a uniform or an input as the index is refused;
//! - layout qualifiers are declared at global scope only (4.3.8), not on a
//!   function's parameters or inside its body;
//! - a sampler, or a struct holding one, is no `out` or `inout` parameter and
//!   no return type (GLSL 1.10, 4.1.7: samplers are only function parameters
//!   and uniforms).
//!
//! In: a desktop stage's [`StageScan`]. Out: [`Located`] problems. Refuses
//! only what the specification forbids.

use super::bindings::{sampler_kind, Located, StageScan};
use super::declarations::Item;
use super::AdaptProblem;

pub fn check(s: &StageScan) -> Vec<Located> {
    let mut out = Vec::new();
    let t = &s.toks;
    let mut block_arrays: Vec<&str> = Vec::new();
    for &idx in &s.uniform_blocks {
        let Some(Item::Decl(d)) = s.items.get(idx) else {
            continue;
        };
        for decl in d.declarators.iter().filter(|x| x.array.is_some()) {
            block_arrays.push(decl.name.as_str());
            let after = s.text[decl.name_span.end..].trim_start();
            let unsized_array = after
                .strip_prefix('[')
                .is_some_and(|rest| rest.trim_start().starts_with(']'));
            if unsized_array {
                out.push((
                    AdaptProblem::UnsizedBlockArray {
                        name: decl.name.clone(),
                    },
                    Some(decl.name_span.clone()),
                ));
            }
        }
    }
    let variable =
        |w: &str| s.uniforms.iter().any(|u| u.name == w) || s.inputs.iter().any(|i| i.name == w);
    for i in 0..t.toks.len() {
        if block_arrays.contains(&t.s(i)) && t.s(i + 1) == "[" && (i == 0 || t.s(i - 1) != ".") {
            let close = t.matching(i + 1);
            if let Some(k) = (i + 2..close).find(|&k| t.is_ident(k) && variable(t.s(k))) {
                out.push((
                    AdaptProblem::BlockArrayIndex {
                        name: t.s(i).to_string(),
                        index: t.s(k).to_string(),
                    },
                    Some(t.span(k)),
                ));
            }
        }
    }
    for item in &s.items {
        let Item::Function(f) = item else { continue };
        let opaque_out = f.params.iter().find(|p| {
            !matches!(p.dir, super::declarations::ParamDir::In) && holds_sampler(s, &p.ty, 0)
        });
        if let Some(p) = opaque_out {
            out.push((
                AdaptProblem::OpaqueOut { ty: p.ty.clone() },
                Some(t.span(p.ty_tok)),
            ));
        } else if holds_sampler(s, &f.ret_ty, 0) {
            out.push((
                AdaptProblem::OpaqueReturn {
                    ty: f.ret_ty.clone(),
                },
                Some(t.span(f.name_tok)),
            ));
        }
        let end = f
            .body
            .map_or_else(|| t.matching(f.name_tok + 1), |(_, close)| close);
        if let Some(k) = (f.name_tok + 1..end).find(|&k| t.s(k) == "layout") {
            out.push((AdaptProblem::LayoutOutsideGlobalScope, Some(t.span(k))));
        }
    }
    out
}

/// Whether `ty` is a sampler or a struct of the stage that holds one.
fn holds_sampler(s: &StageScan, ty: &str, depth: usize) -> bool {
    sampler_kind(ty).is_some()
        || (depth < 16
            && s.structs.iter().any(|(_, d)| {
                d.name == ty && d.members.iter().any(|m| holds_sampler(s, &m.ty, depth + 1))
            }))
}
