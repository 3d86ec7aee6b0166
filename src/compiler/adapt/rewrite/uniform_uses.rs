//! Uses of the loose uniforms whose block member differs from the declared
//! type: a bool (`uint` in the block), a `mat2` (`mat2x4`), and their array
//! elements, read back as the declared type.
//!
//! In: the stage being rewritten. Out: more edits on it. Refuses nothing.

use super::{Edit, Rewrite, StageScan};

impl<'s> Rewrite<'s, '_> {
    /// A bool (or bvec) uniform travels as uint in the block: a use reads it
    /// back as its type (the caller has already passed every local or
    /// parameter that hides it).
    pub(super) fn bool_member_use(&mut self, i: usize) -> bool {
        let s: &StageScan = self.s;
        let word = s.toks.s(i);
        let Some((member, ty, array)) = self.plan.members.get(word).filter(|_| !self.after_dot(i))
        else {
            return false;
        };
        if ty.block_carrier() != *ty && !s.names.is_declaration(i) {
            // An element of a bool array reads back its element: `b[k]` is
            // `bool(b_u[k])`; the whole array is left as it is.
            let close = (s.toks.s(i + 1) == "[").then(|| s.toks.matching(i + 1));
            match (array, close) {
                (Some(_), Some(close)) => {
                    self.edits.push(Edit::replace(
                        s.toks.span(i),
                        format!("{}({member}", ty.name()),
                    ));
                    self.edits
                        .push(Edit::insert(s.toks.span(close).end, ")".to_string()));
                }
                (Some(_), None) => {
                    self.edits
                        .push(Edit::replace(s.toks.span(i), member.clone()));
                }
                (None, _) => self.edits.push(Edit::replace(
                    s.toks.span(i),
                    format!("{}({member})", ty.name()),
                )),
            }
            self.renames.push((member.clone(), word.to_string()));
            return true;
        }
        false
    }
}
