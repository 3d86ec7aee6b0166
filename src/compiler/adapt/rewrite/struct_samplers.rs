//! The sampler members of struct uniforms and struct parameters: each is a
//! texture + sampler pair of its own (the block's struct keeps the data
//! members only), named after its path (`s.tex` is `s_tex`).
//!
//! In: the stage being rewritten. Out: more edits on it: a struct parameter
//! that holds samplers is followed by a texture + sampler parameter pair per
//! sampler member, a call passes them after the struct argument, and a use
//! `s.inner.tex` is the combined sampler of its pair. Refuses nothing: a
//! path it cannot follow (a sampler array indexed by a variable) is left for
//! the compilers to report.

use super::super::bindings::SamplerKind;
use super::super::declarations::Item;
use super::super::structs::{leaf_ident, sampler_leaves, struct_def};
use super::{sampler_kind, Edit, Rewrite};
use crate::compiler::adapt::syntax::Binding;

/// Where a path from a struct value (`s`, `s.inner`, `s.tex[0]`) ends.
enum PathEnd {
    /// At a sampler member: its path from the value and its kind.
    Sampler(String, SamplerKind),
    /// At a struct: its type and its path from the value.
    Struct(String, String),
    /// At a data member, or somewhere it cannot follow.
    Other,
}

impl<'s> Rewrite<'s, '_> {
    /// The texture + sampler parameters that follow a struct parameter of
    /// type `ty` named `name` (or unnamed), one pair per sampler member.
    pub(super) fn struct_sampler_parameters(&self, ty: &str, name: Option<&str>) -> String {
        let mut out = String::new();
        for (path, kind) in sampler_leaves(self.s, ty) {
            match name {
                Some(n) => {
                    let id = leaf_ident(&format!("{n}{path}"), &self.s.idents);
                    out.push_str(&format!(
                        ", {} {id}, {} {id}_sampler",
                        kind.texture, kind.sampler
                    ));
                }
                None => out.push_str(&format!(", {}, {}", kind.texture, kind.sampler)),
            }
        }
        out
    }

    /// A struct uniform or parameter holding samplers, at token `i`: a use of
    /// one of its sampler members, or the whole value passed to a user
    /// function (which then takes its samplers too). `params`: the struct
    /// parameters of the function around `i`, by name; `global`: whether
    /// the name at `i` is global (a uniform) or a parameter.
    pub(super) fn struct_sampler_use(
        &mut self,
        i: usize,
        params: Option<&std::collections::HashMap<String, String>>,
        call: Option<&(Option<String>, usize)>,
        global: bool,
    ) -> bool {
        let (s, t, word) = (self.s, &self.s.toks, self.s.toks.s(i));
        // A member, or the name in a declaration (`in S p`).
        if self.after_dot(i)
            || !matches!(
                s.names.get(i),
                Binding::Local(_) | Binding::Global | Binding::Unresolved
            )
        {
            return false;
        }
        let ty = match global {
            true => s
                .uniforms
                .iter()
                .find(|u| u.name == word)
                .and_then(|u| u.structure.clone()),
            false => params.and_then(|p| p.get(word)).cloned(),
        };
        let Some(ty) = ty.filter(|ty| !sampler_leaves(s, ty).is_empty()) else {
            return false;
        };
        let (end, what) = self.follow_path(i, &ty);
        let before = i.checked_sub(1).map_or("", |k| t.s(k));
        let whole_arg = matches!(before, "(" | ",") && matches!(t.s(end + 1), ")" | ",");
        match what {
            PathEnd::Sampler(path, kind) => {
                let id = leaf_ident(&format!("{word}{path}"), &s.idents);
                let to_sampler_param =
                    whole_arg && self.user_parameter(call, |p| sampler_kind(p).is_some());
                let text = if to_sampler_param {
                    format!("{id}, {id}_sampler")
                } else {
                    format!("{}({id}, {id}_sampler)", kind.combined)
                };
                self.edits.push(Edit::replace(t.range(i, end), text));
                self.skip_to = end + 1;
                true
            }
            PathEnd::Struct(inner, path) if whole_arg => {
                let takes = self.user_parameter(call, |p| !sampler_leaves(s, p).is_empty());
                if !takes {
                    return false;
                }
                let mut text = String::new();
                for (leaf, _) in sampler_leaves(s, &inner) {
                    let id = leaf_ident(&format!("{word}{path}{leaf}"), &s.idents);
                    text.push_str(&format!(", {id}, {id}_sampler"));
                }
                self.edits.push(Edit::insert(t.span(end).end, text));
                false
            }
            _ => false,
        }
    }

    /// Follows `.member` and `[N]` from the struct value at token `i` of
    /// type `ty`: the last token of the path and where it ends.
    fn follow_path(&self, i: usize, ty: &str) -> (usize, PathEnd) {
        let (s, t) = (self.s, &self.s.toks);
        let (mut ty, mut path, mut k) = (ty.to_string(), String::new(), i);
        loop {
            if t.s(k + 1) != "." || !t.is_ident(k + 2) {
                return (k, PathEnd::Struct(ty, path));
            }
            let member = t.s(k + 2);
            let Some(m) =
                struct_def(s, &ty).and_then(|d| d.members.iter().find(|m| m.name == member))
            else {
                return (k, PathEnd::Other);
            };
            let kind = sampler_kind(&m.ty);
            if kind.is_none() && struct_def(s, &m.ty).is_none() {
                return (k, PathEnd::Other);
            }
            path.push('.');
            path.push_str(member);
            k += 2;
            if m.array.is_some() {
                let index = t.s(k + 2);
                let literal = !index.is_empty() && index.bytes().all(|b| b.is_ascii_digit());
                if t.s(k + 1) != "[" || !literal || t.s(k + 3) != "]" {
                    return (k, PathEnd::Other);
                }
                path.push_str(&format!("[{index}]"));
                k += 3;
            }
            match kind {
                Some(kind) => return (k, PathEnd::Sampler(path, kind)),
                None => ty = m.ty.clone(),
            }
        }
    }

    /// Whether the argument `call` is at goes to a parameter of a user
    /// function whose type `wanted` takes, in any of its overloads.
    fn user_parameter(
        &self,
        call: Option<&(Option<String>, usize)>,
        wanted: impl Fn(&str) -> bool,
    ) -> bool {
        let Some((Some(callee), arg)) = call else {
            return false;
        };
        let overloads = self.s.functions.get(callee).map_or(&[][..], Vec::as_slice);
        overloads.iter().any(|&fi| match self.s.items.get(fi) {
            Some(Item::Function(f)) => f.params.get(*arg).is_some_and(|p| wanted(&p.ty)),
            _ => false,
        })
    }
}
