//! Samplers as Vulkan GLSL takes them: a separate texture and sampler, put
//! together (`sampler2D(tex, tex_sampler)`) where a built-in function reads
//! them and passed as two arguments to the student's own functions, whose
//! sampler parameters become two. An element of a sampler array
//! (`tex[1]`, a constant index as GLSL 1.10 to 1.50 require) is a sampler of
//! its own, `tex_1`.
//!
//! In: the stage being rewritten and one identifier use. Out: its edits.
//! Refuses nothing: an element index that is not a constant the adapter can
//! evaluate stays as written, for the compilers to refuse.

use std::collections::HashMap;

use super::{sampler_kind, Edit, FunctionLocals, Item, LocalSamplers, Rewrite, SamplerKind};
use crate::compiler::adapt::bindings::sampler_element;
use crate::compiler::adapt::constants::evaluate;
use crate::compiler::adapt::syntax::parse_expr;
use crate::interface::GlslType;

impl Rewrite<'_, '_> {
    /// Function parameters of sampler type become a texture + sampler pair;
    /// returns which functions' bodies see which.
    pub(super) fn split_sampler_parameters(&mut self) -> LocalSamplers {
        let (s, t) = (self.s, &self.s.toks);
        let mut local_samplers = Vec::new();
        for item in &s.items {
            let Item::Function(f) = item else { continue };
            let mut params = HashMap::new();
            let mut sampler_structs = HashMap::new();
            for p in &f.params {
                let pairs = self.struct_sampler_parameters(&p.ty, p.name.as_deref());
                if !pairs.is_empty() {
                    let at = p.name_tok.unwrap_or(p.ty_tok);
                    self.edits.push(Edit::insert(t.span(at).end, pairs));
                    if let Some(n) = &p.name {
                        sampler_structs.insert(n.clone(), p.ty.clone());
                    }
                    continue;
                }
                let Some(kind) = sampler_kind(&p.ty) else {
                    continue;
                };
                match (p.name.as_ref(), p.name_tok) {
                    (Some(n), Some(nt)) => {
                        let adapted = self.plan.keyword_renames.get(n).unwrap_or(n);
                        self.edits.push(Edit::replace(
                            t.range(p.ty_tok, nt),
                            format!(
                                "{} {adapted}, {} {adapted}_sampler",
                                kind.texture, kind.sampler
                            ),
                        ));
                        params.insert(n.clone(), kind);
                    }
                    _ => self.edits.push(Edit::replace(
                        t.span(p.ty_tok),
                        format!("{}, {}", kind.texture, kind.sampler),
                    )),
                }
            }
            if let Some((open, close)) = f.body {
                local_samplers.push(FunctionLocals {
                    first: f.name_tok,
                    last: close.max(open),
                    samplers: params,
                    sampler_structs,
                });
            }
        }
        local_samplers
    }

    /// The element of a sampler array that `name[...]` at token `i` reads:
    /// its interface name and kind, and the token of the `]`.
    fn sampler_element_use(&self, i: usize) -> Option<(String, SamplerKind, usize)> {
        let (t, word) = (&self.s.toks, self.s.toks.s(i));
        if t.s(i + 1) != "[" || !self.plan.samplers.contains_key(&sampler_element(word, 0)) {
            return None;
        }
        let close = t.matching(i + 1);
        let index = parse_expr(t, i + 2, close.checked_sub(1)?)?;
        let index = evaluate(t, &index, GlslType::Int)?;
        let k = u32::try_from(*index.first()? as i64).ok()?;
        let element = sampler_element(word, k);
        let kind = *self.plan.samplers.get(&element)?;
        Some((element, kind, close))
    }

    /// A sampler (uniform, element of a uniform array, or parameter) used by
    /// name: the combined sampler the 450 functions take, or both halves
    /// where a user function takes it. `global`: whether the name at `i`
    /// is global (a uniform), as scope resolution says, or a parameter.
    pub(super) fn sampler_use(
        &mut self,
        i: usize,
        locals: Option<&HashMap<String, SamplerKind>>,
        call: Option<&(Option<String>, usize)>,
        global: bool,
    ) -> bool {
        let (s, t, word) = (self.s, &self.s.toks, self.s.toks.s(i));
        if self.after_dot(i) || self.called(i) {
            return false;
        }
        let found = match global {
            true => self.plan.samplers.get(word),
            false => locals.and_then(|l| l.get(word)),
        };
        let (name, kind, last) = match found {
            Some(&kind) => {
                if s.names.is_declaration(i) {
                    return true;
                }
                (word.to_string(), kind, i)
            }
            None if global => match self.sampler_element_use(i) {
                Some(found) => found,
                None => return false,
            },
            None => return false,
        };
        let name = self
            .plan
            .keyword_renames
            .get(&name)
            .cloned()
            .unwrap_or(name);
        let whole_arg = matches!(i.checked_sub(1).map_or("", |k| t.s(k)), "(" | ",")
            && matches!(t.s(last + 1), ")" | ",");
        let to_user_function = call.and_then(|(callee, arg)| {
            let callee = callee.as_ref()?;
            let overloads = s.functions.get(callee)?;
            overloads.iter().find_map(|&fi| match s.items.get(fi) {
                Some(Item::Function(f)) => f
                    .params
                    .get(*arg)
                    .filter(|p| sampler_kind(&p.ty).is_some())
                    .map(|_| ()),
                _ => None,
            })
        });
        let text = if whole_arg && to_user_function.is_some() {
            format!("{name}, {name}_sampler")
        } else {
            format!("{}({name}, {name}_sampler)", kind.combined)
        };
        let span = t.span(i).start..t.span(last).end;
        self.edits.push(Edit::replace(span, text));
        true
    }
}
