//! The stage's inputs and outputs as Vulkan GLSL declares them: `attribute` /
//! `varying` as `in` / `out`, an explicit location on each, one declaration
//! per declarator, and matrix varyings of a 1.50 stage as columns; a
//! redeclared compatibility built-in (`varying vec4 gl_TexCoord[4];`) goes,
//! as the header declares it. A fragment input no vertex output feeds and the
//! stage never reads loses its qualifiers (a private global), as GL links
//! such a pair.
//!
//! In: the declarations of the stage being rewritten and the locations its
//! plan assigned. Out: their edits, and a deprecation warning for each legacy
//! storage word. Refuses nothing.

use super::{matrix_columns, Edit, Rewrite};
use crate::compiler::adapt::bindings;
use crate::compiler::adapt::declarations::{GlobalDecl, Item, Storage};
use crate::compiler::Stage;

impl Rewrite<'_, '_> {
    /// `varying vec4 gl_TexCoord[4];` redeclares a compatibility built-in
    /// that the header declares (at its one length): the redeclaration goes.
    fn legacy_redeclaration(&mut self, d: &GlobalDecl) {
        let declared = |name: &str| self.s.legacy.iter().any(|b| b.spelled == name);
        if d.block.is_none() && d.declarators.iter().all(|x| declared(&x.name)) {
            let t = &self.s.toks;
            self.edits.push(Edit::replace(t.range(d.first, d.last), ""));
        }
    }

    /// Inputs and outputs: `attribute` / `varying` as `in` / `out`, explicit
    /// locations, one declaration per declarator, matrix varyings as columns.
    pub(super) fn explicit_locations(&mut self) {
        let (s, plan, t) = (self.s, self.plan, &self.s.toks);
        for item in &s.items {
            let Item::Decl(d) = item else { continue };
            if bindings::redeclares_builtin(d) {
                self.legacy_redeclaration(d);
                continue;
            }
            let is_input = match (d.storage, plan.stage) {
                (Storage::In | Storage::Attribute, _) | (Storage::Varying, Stage::Fragment) => true,
                (Storage::Out, _) | (Storage::Varying, Stage::Vertex) => false,
                _ => continue,
            };
            let unread = |n: &String| plan.unread_inputs.contains(n);
            if is_input
                && !d.declarators.is_empty()
                && d.declarators.iter().all(|v| unread(&v.name))
            {
                // Read nowhere and fed by nothing: a private global, as GL
                // links it.
                self.edits
                    .push(Edit::replace(t.range(d.first, d.ty_tok - 1), ""));
                continue;
            }
            let storage = if is_input { "in" } else { "out" };
            if let Some(st) = d.storage_tok {
                let word = t.s(st);
                if word == "attribute" || word == "varying" {
                    self.deprecated(word, &format!("`{storage}`"), t.span(st));
                    self.edits.push(Edit::replace(t.span(st), storage));
                }
            }
            if d.layout {
                continue;
            }
            let locs = if is_input {
                &plan.input_locations
            } else {
                &plan.output_locations
            };
            let location = |name: &str| locs.get(name).copied().unwrap_or(0);
            if let Some(b) = &d.block {
                self.edits.push(Edit::insert(
                    t.span(d.first).start,
                    format!("layout(location = {}) ", location(&b.name)),
                ));
                continue;
            }
            let qualifiers: Vec<&str> = (d.first..d.ty_tok)
                .map(|i| match t.s(i) {
                    "attribute" | "varying" | "in" | "out" => storage,
                    w => w,
                })
                .collect();
            let qualifiers = qualifiers.join(" ");
            let varying = (plan.stage == Stage::Vertex) != is_input;
            if let (true, [decl]) = (varying, d.declarators.as_slice()) {
                if let Some(columns) = matrix_columns(&d.ty).filter(|_| decl.array.is_none()) {
                    let name = plan.keyword_renames.get(&decl.name).unwrap_or(&decl.name);
                    super::matrix_varyings::split_matrix_varying(
                        s,
                        plan,
                        d,
                        name,
                        columns,
                        location(&decl.name),
                        &qualifiers,
                        &mut self.edits,
                        &mut self.early,
                    );
                    continue;
                }
            }
            for (k, decl) in d.declarators.iter().enumerate() {
                let layout = format!("layout(location = {}) ", location(&decl.name));
                if k == 0 {
                    self.edits.push(Edit::insert(t.span(d.first).start, layout));
                } else {
                    let comma = d.declarators[k - 1].end_tok;
                    let spaced = s.text[t.span(comma).end..].starts_with(char::is_whitespace);
                    let sep = if spaced { "" } else { " " };
                    self.edits.push(Edit::replace(
                        t.span(comma),
                        format!("; {layout}{qualifiers} {}{sep}", d.ty),
                    ));
                }
            }
        }
    }
}
