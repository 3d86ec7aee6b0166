//! The global structure of one GLSL stage: declarations, interface blocks,
//! structs and functions, with their byte spans.
//!
//! In: the significant tokens of a stage (trivia removed). Out: [`Item`]s in source
//! order. Refuses nothing: a stretch it cannot read becomes [`Item::Other`], left
//! for the compilers to report, so a syntax error never stops the adapter.

use std::ops::Range;

use super::lex::{Token, TokenKind};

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
    /// Token indices of the size expression (first, last); `None` for `[]`.
    pub size: Option<(usize, usize)>,
}

#[derive(Debug, Clone)]
pub struct Declarator {
    pub name: String,
    pub name_span: Range<usize>,
    pub array: Option<ArraySpec>,
    /// The initialiser expression (after `=`), as token indices (inclusive).
    pub init: Option<(usize, usize)>,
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

const PRECISIONS: [&str; 3] = ["highp", "mediump", "lowp"];

/// Reads the global items of a stage.
pub fn parse(t: &Tokens) -> Vec<Item> {
    let n = t.toks.len();
    let mut items = Vec::new();
    let mut i = 0;
    while i < n {
        if t.s(i) == ";" {
            i += 1;
            continue;
        }
        // An item ends at `;` at depth 0, or at the `}` of a function body.
        let mut j = i;
        let mut depth = 0usize;
        let end = loop {
            if j >= n {
                break n - 1;
            }
            match t.s(j) {
                "(" | "[" => depth += 1,
                ")" | "]" => depth = depth.saturating_sub(1),
                "{" if depth == 0 => {
                    let close = t.matching(j);
                    if j > i && t.s(j - 1) == ")" {
                        break close;
                    }
                    j = close;
                }
                "{" => depth += 1,
                "}" => depth = depth.saturating_sub(1),
                ";" if depth == 0 => break j,
                _ => {}
            }
            j += 1;
        };
        items.push(parse_item(t, i, end));
        i = end + 1;
    }
    items
}

/// The qualifiers before a global item's type, as read by [`parse_qualifiers`].
struct Qualifiers {
    storage: Storage,
    storage_tok: Option<usize>,
    layout: bool,
    location: Option<u32>,
    interpolation: Option<String>,
}

impl Qualifiers {
    /// A declaration of tokens `first..=last` of type `ty_tok`, with no declarators or members yet.
    fn decl(self, t: &Tokens, first: usize, last: usize, ty_tok: usize) -> GlobalDecl {
        GlobalDecl {
            first,
            last,
            storage: self.storage,
            storage_tok: self.storage_tok,
            ty_tok,
            ty: t.s(ty_tok).to_string(),
            layout: self.layout,
            location: self.location,
            interpolation: self.interpolation,
            declarators: Vec::new(),
            block: None,
            struct_members: Vec::new(),
        }
    }
}

fn parse_item(t: &Tokens, first: usize, last: usize) -> Item {
    let Some((q, mut i)) = parse_qualifiers(t, first, last) else {
        return Item::Other;
    };
    if t.s(i) == "struct" {
        return parse_struct_item(t, q, first, last, i);
    }
    if !t.is_ident(i) {
        return Item::Other;
    }
    // An interface block: `in NAME { ... } instance;`.
    if t.s(i + 1) == "{" && matches!(q.storage, Storage::In | Storage::Out | Storage::Uniform) {
        return parse_block_item(t, q, first, last, i);
    }
    let ty_tok = i;
    i += 1;
    // An array type (`float[3] a`): the element type, and each declarator
    // without its own size is an array of that size.
    let (type_array, next) = parse_array(t, i);
    i = next;
    if t.is_ident(i) && t.s(i + 1) == "(" {
        let close = t.matching(i + 1);
        let params = parse_params(t, i + 2, close);
        let body = (t.s(close + 1) == "{").then(|| (close + 1, t.matching(close + 1)));
        return Item::Function(Function {
            ret_ty: t.s(ty_tok).to_string(),
            name: t.s(i).to_string(),
            name_tok: i,
            params,
            body,
        });
    }
    if !t.is_ident(i) {
        return Item::Other;
    }
    let mut declarators = parse_declarators(t, i, last);
    for d in &mut declarators {
        d.array = d.array.take().or_else(|| type_array.clone());
    }
    Item::Decl(GlobalDecl {
        declarators,
        ..q.decl(t, first, last, ty_tok)
    })
}

/// Reads the qualifiers from `first` and the index of the token after them;
/// `None` for a `precision` statement or an item that is all qualifiers.
fn parse_qualifiers(t: &Tokens, first: usize, last: usize) -> Option<(Qualifiers, usize)> {
    let mut i = first;
    let mut q = Qualifiers {
        storage: Storage::None,
        storage_tok: None,
        layout: false,
        location: None,
        interpolation: None,
    };
    loop {
        match t.s(i) {
            "layout" if t.s(i + 1) == "(" => {
                q.layout = true;
                let close = t.matching(i + 1);
                for k in i + 2..close {
                    if t.s(k) == "location" && t.s(k + 1) == "=" {
                        q.location = t.s(k + 2).parse().ok();
                    }
                }
                i = close + 1;
                continue;
            }
            "precision" => return None,
            "const" => (q.storage, q.storage_tok) = (Storage::Const, Some(i)),
            "uniform" => (q.storage, q.storage_tok) = (Storage::Uniform, Some(i)),
            "in" => (q.storage, q.storage_tok) = (Storage::In, Some(i)),
            "out" => (q.storage, q.storage_tok) = (Storage::Out, Some(i)),
            "attribute" => (q.storage, q.storage_tok) = (Storage::Attribute, Some(i)),
            "varying" => (q.storage, q.storage_tok) = (Storage::Varying, Some(i)),
            "flat" | "smooth" | "noperspective" => q.interpolation = Some(t.s(i).to_string()),
            "centroid" | "invariant" | "precise" => {}
            s if PRECISIONS.contains(&s) => {}
            _ => break,
        }
        i += 1;
        if i > last {
            return None;
        }
    }
    Some((q, i))
}

/// Reads an item whose type starts with the `struct` at `i`: a varying of a
/// struct type declared in place, or else a plain [`Item::Struct`].
fn parse_struct_item(t: &Tokens, q: Qualifiers, first: usize, last: usize, i: usize) -> Item {
    // `flat in struct S { ... } s;`: a varying of a struct type declared
    // in place, which needs its location like any other.
    let io = matches!(q.storage, Storage::In | Storage::Out | Storage::Varying);
    if io && t.is_ident(i + 1) && t.s(i + 2) == "{" {
        let close = t.matching(i + 2);
        if t.is_ident(close + 1) && close < last {
            return Item::Decl(GlobalDecl {
                declarators: parse_declarators(t, close + 1, last),
                struct_members: parse_members(t, i + 3, close),
                ..q.decl(t, first, last, i + 1)
            });
        }
    }
    let alone = t.is_ident(i + 1) && t.s(i + 2) == "{" && t.matching(i + 2) + 1 == last;
    Item::Struct(alone.then(|| StructDef {
        name: t.s(i + 1).to_string(),
        first,
        last,
        members: parse_members(t, i + 3, last - 1),
    }))
}

/// Reads the interface block `NAME { ... } instance;` whose name is at `i`.
fn parse_block_item(t: &Tokens, q: Qualifiers, first: usize, last: usize, i: usize) -> Item {
    let close = t.matching(i + 1);
    let members = parse_members(t, i + 2, close);
    let mut declarators = Vec::new();
    if t.is_ident(close + 1) && close < last {
        declarators = parse_declarators(t, close + 1, last);
    }
    Item::Decl(GlobalDecl {
        declarators,
        block: Some(InterfaceBlock {
            name: t.s(i).to_string(),
            name_span: t.span(i),
            members,
        }),
        ..q.decl(t, first, last, i)
    })
}

fn parse_array(t: &Tokens, i: usize) -> (Option<ArraySpec>, usize) {
    if t.s(i) != "[" {
        return (None, i);
    }
    let close = t.matching(i);
    let len = if close == i + 2 {
        t.s(i + 1).parse::<u32>().ok()
    } else {
        None
    };
    let size = (close > i + 1).then(|| (i + 1, close - 1));
    (Some(ArraySpec { len, size }), close + 1)
}

/// `a [N] = init, b, c = init ;` from token `i` to the `;` at `last`.
fn parse_declarators(t: &Tokens, mut i: usize, last: usize) -> Vec<Declarator> {
    let mut out = Vec::new();
    while i <= last && t.is_ident(i) {
        let name_tok = i;
        let (array, next) = parse_array(t, i + 1);
        i = next;
        let mut init = None;
        let mut eq_tok = None;
        if t.s(i) == "=" {
            eq_tok = Some(i);
            let end = t.find_at_depth0(i + 1, last + 1, |s| s == "," || s == ";");
            if end > i + 1 {
                init = Some((i + 1, end - 1));
            }
            i = end;
        }
        if !matches!(t.s(i), "," | ";") || i > last {
            break;
        }
        out.push(Declarator {
            name: t.s(name_tok).to_string(),
            name_span: t.span(name_tok),
            array,
            init,
            eq_tok,
            end_tok: i,
        });
        i += 1;
    }
    out
}

fn parse_members(t: &Tokens, mut i: usize, close: usize) -> Vec<BlockMember> {
    let mut out = Vec::new();
    while i < close {
        let end = t.find_at_depth0(i, close, |s| s == ";");
        let mut k = i;
        while k < end
            && (PRECISIONS.contains(&t.s(k))
                || matches!(
                    t.s(k),
                    "flat" | "smooth" | "noperspective" | "centroid" | "invariant"
                ))
        {
            k += 1;
        }
        if t.is_ident(k) {
            let ty = t.s(k).to_string();
            for d in parse_declarators(t, k + 1, end) {
                out.push(BlockMember {
                    ty: ty.clone(),
                    name: d.name,
                    name_span: d.name_span,
                    array: d.array,
                });
            }
        }
        i = end + 1;
    }
    out
}

fn parse_params(t: &Tokens, open_after: usize, close: usize) -> Vec<Param> {
    let mut out = Vec::new();
    let mut i = open_after;
    while i < close {
        let end = t.find_at_depth0(i, close, |s| s == ",");
        let mut dir = ParamDir::In;
        let mut droppable = Vec::new();
        let mut k = i;
        while k < end {
            match t.s(k) {
                "in" => {}
                "out" => dir = ParamDir::Out,
                "inout" => dir = ParamDir::InOut,
                s if s == "const" || PRECISIONS.contains(&s) => droppable.push(k),
                _ => break,
            }
            k += 1;
        }
        // A precision qualifier may also follow the direction (`in highp float x`).
        if PRECISIONS.contains(&t.s(k)) {
            droppable.push(k);
            k += 1;
        }
        if k < end && !(t.s(k) == "void" && end == k + 1) {
            let name_tok = (k + 1 < end && t.is_ident(k + 1)).then_some(k + 1);
            out.push(Param {
                dir,
                ty: t.s(k).to_string(),
                ty_tok: k,
                name: name_tok.map(|n| t.s(n).to_string()),
                name_tok,
                droppable,
            });
        }
        i = end + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::adapt::lex::tokenize;

    fn items(src: &str) -> Vec<Item> {
        let all = tokenize(src);
        parse(&Tokens::new(src, &all))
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
    fn garbage_becomes_other_items() {
        let it = items("}}} ( [ uniform ; 3 + ;");
        assert!(it.iter().all(|i| matches!(i, Item::Other)));
    }
}
