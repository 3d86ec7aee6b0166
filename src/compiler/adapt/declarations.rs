//! The global structure of one GLSL stage, as the passes read it:
//! declarations, interface blocks, structs and functions, with their token
//! indices and byte spans, and the tokens they index.
//!
//! `syntax::parse_unit` reads the [`Item`]s, with the grammar that reads
//! the bodies; sizes and initialisers are expressions of the syntax tree.

use std::ops::Range;

use super::lex::{Token, TokenKind};
use super::syntax::Expr;

/// The significant tokens of a stage and the text they point into.
pub struct Tokens<'a> {
    pub text: &'a str,
    pub toks: Vec<Token>,
    /// For each bracket token, the index of its partner (`NO_PARTNER` when it
    /// is unbalanced), found once so every lookup is constant time.
    partner: Vec<usize>,
}

const NO_PARTNER: usize = usize::MAX;

impl<'a> Tokens<'a> {
    pub fn new(text: &'a str, all: &[Token]) -> Tokens<'a> {
        let toks: Vec<Token> = all.iter().filter(|t| !t.is_trivia()).cloned().collect();
        let mut partner = vec![NO_PARTNER; toks.len()];
        let mut open = Vec::new();
        for (i, t) in toks.iter().enumerate() {
            match &text[t.span.clone()] {
                "(" | "[" | "{" => open.push(i),
                ")" | "]" | "}" => {
                    if let Some(o) = open.pop() {
                        partner[o] = i;
                        partner[i] = o;
                    }
                }
                _ => {}
            }
        }
        Tokens {
            text,
            toks,
            partner,
        }
    }

    /// The text of token `i`, or "" past the end.
    pub fn s(&self, i: usize) -> &'a str {
        self.toks.get(i).map_or("", |t| &self.text[t.span.clone()])
    }

    pub fn span(&self, i: usize) -> Range<usize> {
        self.toks
            .get(i)
            .map_or(self.text.len()..self.text.len(), |t| t.span.clone())
    }

    pub fn is_ident(&self, i: usize) -> bool {
        self.toks.get(i).is_some_and(|t| t.kind == TokenKind::Ident)
    }

    /// Byte range from the start of token `a` to the end of token `b` (inclusive).
    pub fn range(&self, a: usize, b: usize) -> Range<usize> {
        let start = self.span(a).start;
        let end = self.span(b).end.max(start);
        start..end
    }

    /// The index of the bracket closing the one at `open`, or the last token.
    pub fn matching(&self, open: usize) -> usize {
        match self.partner.get(open) {
            Some(&p) if p != NO_PARTNER && p > open => p,
            _ => self.toks.len().saturating_sub(1),
        }
    }

    /// Like [`Tokens::matching`], but `None` when the bracket does not close
    /// within `limit` tokens.
    pub fn matching_within(&self, open: usize, limit: usize) -> Option<usize> {
        match self.partner.get(open) {
            Some(&p) if p != NO_PARTNER && p > open && p - open <= limit => Some(p),
            _ => None,
        }
    }

    /// The first index at or after `from` (and before `end`) where `stop` holds at
    /// bracket depth 0, or `end`.
    pub fn find_at_depth0(&self, from: usize, end: usize, stop: impl Fn(&str) -> bool) -> usize {
        let mut depth = 0usize;
        let mut i = from;
        while i < end {
            let s = self.s(i);
            if depth == 0 && stop(s) {
                return i;
            }
            match s {
                "(" | "[" | "{" => depth += 1,
                ")" | "]" | "}" => {
                    if depth == 0 {
                        return i;
                    }
                    depth -= 1;
                }
                _ => {}
            }
            i += 1;
        }
        end
    }
}

/// Storage qualifier of a global declaration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    None,
    Const,
    Uniform,
    In,
    Out,
    Attribute,
    Varying,
}

#[derive(Debug, Clone)]
pub struct ArraySpec {
    /// The size when it is a plain integer literal, or (after
    /// `constants::resolve_array_sizes`) a constant expression of macros and
    /// global `const int`s.
    pub len: Option<u32>,
    /// The size expression; `None` for `[]`.
    pub size: Option<Expr>,
}

#[derive(Debug, Clone)]
pub struct Declarator {
    pub name: String,
    pub name_span: Range<usize>,
    pub array: Option<ArraySpec>,
    /// The initialiser expression (after `=`).
    pub init: Option<Expr>,
    /// Token index of the `=`.
    pub eq_tok: Option<usize>,
    /// Token index of the `,` or `;` that ends this declarator.
    pub end_tok: usize,
}

#[derive(Debug, Clone)]
pub struct BlockMember {
    pub ty: String,
    pub name: String,
    pub name_span: Range<usize>,
    pub array: Option<ArraySpec>,
}

/// A struct type defined on its own (`struct S { ... };`).
#[derive(Debug, Clone)]
pub struct StructDef {
    pub name: String,
    /// Token indices of `struct` and of the closing `;`.
    pub first: usize,
    pub last: usize,
    pub members: Vec<BlockMember>,
}

#[derive(Debug, Clone)]
pub struct InterfaceBlock {
    pub name: String,
    pub name_span: Range<usize>,
    pub members: Vec<BlockMember>,
}

/// A global variable or interface-block declaration.
#[derive(Debug, Clone)]
pub struct GlobalDecl {
    /// Token indices of the first token and of the closing `;`.
    pub first: usize,
    pub last: usize,
    pub storage: Storage,
    pub storage_tok: Option<usize>,
    /// Token index of the type (or of the block name for blocks).
    pub ty_tok: usize,
    pub ty: String,
    pub layout: bool,
    /// `layout(location = N)` as written.
    pub location: Option<u32>,
    /// `flat`, `smooth`, `noperspective`, as written.
    pub interpolation: Option<String>,
    pub declarators: Vec<Declarator>,
    pub block: Option<InterfaceBlock>,
    /// The members of a struct type declared in place (`in struct S {...} s;`).
    pub struct_members: Vec<BlockMember>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamDir {
    In,
    Out,
    InOut,
}

#[derive(Debug, Clone)]
pub struct Param {
    pub dir: ParamDir,
    pub ty: String,
    pub ty_tok: usize,
    pub name: Option<String>,
    pub name_tok: Option<usize>,
    /// `const` and precision qualifiers: legal, but naga refuses them on
    /// parameters, and they change nothing a compiler that accepted the
    /// original would do.
    pub droppable: Vec<usize>,
}

#[derive(Debug, Clone)]
pub struct Function {
    pub ret_ty: String,
    pub name: String,
    pub name_tok: usize,
    pub params: Vec<Param>,
    /// Token indices of `{` and `}` of the body; `None` for a prototype.
    pub body: Option<(usize, usize)>,
}

#[derive(Debug, Clone)]
pub enum Item {
    Decl(GlobalDecl),
    Function(Function),
    /// `struct S { ... };`: its definition where it stands alone (any
    /// declarators after it are not interface).
    Struct(Option<StructDef>),
    Other,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::adapt::lex::tokenize;

    fn items(src: &str) -> Vec<Item> {
        let all = tokenize(src);
        crate::compiler::adapt::syntax::parse_unit(&Tokens::new(src, &all))
    }

    #[test]
    fn reads_uniforms_with_initialisers() {
        let it = items("uniform float a = 1.0, b; uniform vec3 c = vec3(1, 2, 3);");
        let Item::Decl(d) = &it[0] else {
            panic!("{it:?}")
        };
        assert_eq!(d.storage, Storage::Uniform);
        assert_eq!(d.declarators.len(), 2);
        assert!(d.declarators[0].init.is_some() && d.declarators[1].init.is_none());
        let Item::Decl(d) = &it[1] else { panic!() };
        assert_eq!(d.ty, "vec3");
        assert_eq!(d.declarators[0].name, "c");
    }

    #[test]
    fn reads_functions_blocks_and_structs() {
        let it = items(
            "struct L { vec3 p; }; out V { vec3 n; flat int k; } v; \
             float f(in float x, out vec3 y); void main() { if (a) { b; } }",
        );
        assert!(matches!(&it[0], Item::Struct(Some(d)) if d.name == "L" && d.members.len() == 1));
        let Item::Decl(d) = &it[1] else { panic!() };
        let b = d.block.as_ref().unwrap();
        assert_eq!(b.members.len(), 2);
        assert_eq!(d.declarators[0].name, "v");
        let Item::Function(f) = &it[2] else { panic!() };
        assert_eq!(f.params[1].dir, ParamDir::Out);
        assert!(f.body.is_none());
        let Item::Function(m) = &it[3] else { panic!() };
        assert_eq!(m.name, "main");
        assert!(m.body.is_some());
        assert_eq!(it.len(), 4);
    }

    #[test]
    fn reads_declarations_by_the_grammar() {
        let it = items(
            "layout(std140, location = 2) in vec3 p; uniform vector3 c; \
             float[3] a, b[2]; const int k = (1 > 0) ? f(1, 2) : 3, m; \
             out B { vec3 n; smooth out vec4 m; float[] u; layout(row_major) mat4 r; } blk[2]; \
             flat in struct S { int k; } s; \
             vec3 g(float, in vec2 [2]);",
        );
        let decl = |i: usize| match &it[i] {
            Item::Decl(d) => d,
            other => panic!("{i}: {other:?}"),
        };
        assert_eq!((decl(0).location, decl(0).layout), (Some(2), true));
        // An unknown type is read, so that the adapter can say so.
        assert_eq!(decl(1).ty, "vector3");
        let lens: Vec<_> = decl(2)
            .declarators
            .iter()
            .map(|d| d.array.as_ref().unwrap().len)
            .collect();
        assert_eq!(lens, [Some(3), Some(2)]);
        // The initialiser is one expression: its commas are the call's.
        let k = &decl(3).declarators;
        assert_eq!((k.len(), k[1].name.as_str()), (2, "m"));
        assert!(matches!(
            k[0].init,
            Some(crate::compiler::adapt::syntax::Expr::Conditional { .. })
        ));
        // Members keep their names whatever their qualifiers; an array type
        // is each member's.
        let members: Vec<_> = decl(4)
            .block
            .as_ref()
            .unwrap()
            .members
            .iter()
            .map(|m| (m.name.as_str(), m.array.is_some()))
            .collect();
        assert_eq!(
            members,
            [("n", false), ("m", false), ("u", true), ("r", false)]
        );
        assert_eq!(decl(4).declarators[0].array.as_ref().unwrap().len, Some(2));
        assert_eq!(
            (decl(5).ty.as_str(), decl(5).struct_members.len()),
            ("S", 1)
        );
        let Item::Function(g) = &it[6] else { panic!() };
        assert_eq!((g.params.len(), g.params[1].dir), (2, ParamDir::In));
        assert!(g.params.iter().all(|p| p.name.is_none()));
    }

    #[test]
    fn one_bad_item_costs_only_itself() {
        let it = items(
            "precision highp float; invariant gl_Position; uniform float a = ; \
             uniform float b = 1.0; void main() { x = ; } uniform int c; \
             vec4 f(layout(pixel_center_integer) in float a);",
        );
        assert!(matches!(&it[..3], [Item::Other, Item::Other, Item::Other]));
        assert!(matches!(&it[3], Item::Decl(d) if d.declarators[0].name == "b"));
        // A body is the bodies' parser's to read: the item is the function.
        assert!(matches!(&it[4], Item::Function(f) if f.body.is_some()));
        assert!(matches!(&it[5], Item::Decl(d) if d.declarators[0].name == "c"));
        // `layout` on a parameter is read past, for spec_rules to refuse.
        assert!(matches!(&it[6], Item::Function(f) if f.params[0].name.as_deref() == Some("a")));
    }

    #[test]
    fn garbage_becomes_other_items() {
        let it = items("}}} ( [ uniform ; 3 + ;");
        assert!(it.iter().all(|i| matches!(i, Item::Other)));
    }
}
