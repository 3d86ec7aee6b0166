//! Matrix varyings, which naga cannot pass between stages: each travels as its
//! columns at the locations the matrix would take.
//!
//! In: one `out mat3 m;` / `in mat3 m;` declaration of the stage being
//! rewritten. Out: its edits. Refuses nothing.

use super::super::bindings::StageScan;
use super::super::declarations::GlobalDecl;
use super::super::source_map::Edit;
use super::super::StagePlan;
use super::{at_every_end, fresh_name, main_body, Stage};

/// A matrix varying travels as its columns: naga cannot pass matrices between
/// stages. `out mat3 m;` becomes a private `mat3 m;` plus one `vec3` output per
/// column at consecutive locations (the locations the matrix would take), copied
/// from `m` wherever `main` ends; a fragment stage assembles `m` from the columns
/// at the start of `main`.
#[allow(clippy::too_many_arguments)]
pub(super) fn split_matrix_varying(
    s: &StageScan,
    plan: &StagePlan,
    d: &GlobalDecl,
    name: &str,
    columns: usize,
    location: u32,
    qualifiers: &str,
    edits: &mut Vec<Edit>,
    early: &mut Vec<Edit>,
) {
    let t = &s.toks;
    let cols: Vec<String> = (0..columns)
        .map(|k| fresh_name(&format!("{name}_c{k}"), &s.idents))
        .collect();
    let mut text = format!("{} {name};", d.ty);
    for (k, col) in cols.iter().enumerate() {
        text.push_str(&format!(
            " layout(location = {}) {qualifiers} vec{columns} {col};",
            location + k as u32
        ));
    }
    edits.push(Edit::replace(t.range(d.first, d.last), text));
    let Some(body) = main_body(s) else {
        return;
    };
    if plan.stage == Stage::Fragment {
        early.push(Edit::insert(
            t.span(body.open).end,
            format!(" {name} = {}({});", d.ty, cols.join(", ")),
        ));
        return;
    }
    let copies: String = cols
        .iter()
        .enumerate()
        .map(|(k, col)| format!(" {col} = {name}[{k}];"))
        .collect();
    at_every_end(s, body, &copies, edits);
}
