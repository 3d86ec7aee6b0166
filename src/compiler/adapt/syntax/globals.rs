//! The global items of a stage, read by the grammar that reads the bodies:
//! qualifiers, declarations with several declarators (sizes and
//! initialisers are expressions of the tree), interface blocks, structs,
//! function prototypes and definitions (a body is skipped here by its
//! braces and parsed by [`super::parse_body`]).
//!
//! In: the significant tokens of a preprocessed stage. Out: the [`Item`]s
//! in source order. Refuses nothing: an item the grammar cannot read (a
//! syntax error, `precision highp float;`, `invariant gl_Position;`)
//! becomes [`Item::Other`], left for the compilers to report, so a syntax
//! error never stops the adapter.
//!
//! Where the grammar is lenient on purpose: a declaration's type may be any
//! name (`uniform vector3 c;` is read, so that the adapter can say that the
//! type is unknown), and the extent of an item is found first, by brackets
//! (up to a `;` outside them, or a function body's `}`), so that one bad
//! item costs no more than itself.

use std::collections::HashSet;

use super::parse::{Parsed, Parser, ASSIGNMENT};
use super::{Array, Expr, Tok};
use crate::compiler::adapt::declarations::{
    ArraySpec, BlockMember, Declarator, Function, GlobalDecl, InterfaceBlock, Item, Param,
    ParamDir, Storage, StructDef, Tokens,
};
use crate::compiler::adapt::lex::TokenKind;

const PRECISIONS: [&str; 3] = ["highp", "mediump", "lowp"];

/// Qualifiers a block member or a parameter may be written with, legal or
/// not (the compilers say which).
const MEMBER_QUALIFIERS: [&str; 12] = [
    "flat",
    "smooth",
    "noperspective",
    "centroid",
    "invariant",
    "precise",
    "in",
    "out",
    "uniform",
    "attribute",
    "varying",
    "const",
];

/// Reads the global items of a stage.
pub fn parse_unit(t: &Tokens) -> Vec<Item> {
    let n = t.toks.len();
    let mut structs = HashSet::new();
    let mut items = Vec::new();
    let mut i = 0;
    while i < n {
        if t.s(i) == ";" {
            i += 1;
            continue;
        }
        let last = item_end(t, i);
        let mut p = Parser {
            t,
            i,
            end: last + 1,
            depth: 0,
            structs: &mut structs,
            hidden: Vec::new(),
        };
        let item = match p.item() {
            Ok(item) if p.i == p.end => item,
            _ => Item::Other,
        };
        items.push(item);
        i = last + 1;
    }
    items
}

/// The last token of the item that starts at `i`: the `;` outside brackets
/// that ends it, or the `}` of a function body (a `{` after `)`).
fn item_end(t: &Tokens, i: usize) -> usize {
    let n = t.toks.len();
    let mut j = i;
    while j < n {
        match t.s(j) {
            "(" | "[" => j = t.matching(j),
            "{" => {
                let close = t.matching(j);
                if j > i && t.s(j - 1) == ")" {
                    return close;
                }
                j = close;
            }
            ";" => return j,
            _ => {}
        }
        j += 1;
    }
    n - 1
}

/// The qualifiers before an item's type.
struct Qualifiers {
    storage: Storage,
    storage_tok: Option<Tok>,
    layout: bool,
    location: Option<u32>,
    interpolation: Option<String>,
}

impl Qualifiers {
    fn decl(self, t: &Tokens, first: Tok, last: Tok, ty_tok: Tok) -> GlobalDecl {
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

impl Parser<'_, '_> {
    fn item(&mut self) -> Parsed<Item> {
        let first = self.i;
        let last = self.end - 1;
        if self.peek() == "precision" {
            return Err(self.error("a declaration"));
        }
        let q = self.qualifiers()?;
        if self.peek() == "struct" {
            return self.struct_item(q, first, last);
        }
        let ty_tok = self.any_name("a type")?;
        // An interface block: `in NAME { ... } instance;`.
        if self.peek() == "{" && matches!(q.storage, Storage::In | Storage::Out | Storage::Uniform)
        {
            let members = self.members()?;
            let declarators = self.declarators(None)?;
            return Ok(Item::Decl(GlobalDecl {
                declarators,
                block: Some(InterfaceBlock {
                    name: self.t.s(ty_tok).to_string(),
                    name_span: self.t.span(ty_tok),
                    members,
                }),
                ..q.decl(self.t, first, last, ty_tok)
            }));
        }
        // An array type (`float[3] a`): each declarator without a size of
        // its own is an array of that size.
        let type_array = self.array()?.map(|a| self.spec(a));
        let name = self.any_name("a name")?;
        if self.peek() == "(" {
            return self.function(ty_tok, name);
        }
        self.i = name;
        let declarators = self.declarators(type_array)?;
        Ok(Item::Decl(GlobalDecl {
            declarators,
            ..q.decl(self.t, first, last, ty_tok)
        }))
    }

    /// Any identifier (a type may be a name the compilers then refuse).
    fn any_name(&mut self, expected: &'static str) -> Parsed<Tok> {
        match self.i < self.end && self.t.is_ident(self.i) {
            true => Ok(self.bump()),
            false => Err(self.error(expected)),
        }
    }

    /// Storage, interpolation, precision, `invariant`, `centroid` and
    /// `layout(...)`; refuses an item that is only qualifiers.
    fn qualifiers(&mut self) -> Parsed<Qualifiers> {
        let mut q = Qualifiers {
            storage: Storage::None,
            storage_tok: None,
            layout: false,
            location: None,
            interpolation: None,
        };
        loop {
            let storage = match self.peek() {
                "const" => Storage::Const,
                "uniform" => Storage::Uniform,
                "in" => Storage::In,
                "out" => Storage::Out,
                "attribute" => Storage::Attribute,
                "varying" => Storage::Varying,
                "layout" => {
                    q.layout = true;
                    q.location = self.layout()?.or(q.location);
                    continue;
                }
                "flat" | "smooth" | "noperspective" => {
                    q.interpolation = Some(self.peek().to_string());
                    self.bump();
                    continue;
                }
                w if PRECISIONS.contains(&w)
                    || matches!(w, "centroid" | "invariant" | "precise") =>
                {
                    self.bump();
                    continue;
                }
                _ => return Ok(q),
            };
            q.storage = storage;
            q.storage_tok = Some(self.bump());
        }
    }

    /// `layout(id [= value], ...)`: the location, where one is written as a
    /// number.
    fn layout(&mut self) -> Parsed<Option<u32>> {
        self.bump();
        self.expect("(")?;
        let mut location = None;
        loop {
            let id = self.any_name("a layout qualifier")?;
            if self.eat("=").is_some() {
                let value = self.expr(ASSIGNMENT)?;
                if self.t.s(id) == "location" {
                    location = literal(self, &value);
                }
            }
            if self.eat(",").is_none() {
                self.expect(")")?;
                return Ok(location);
            }
        }
    }

    /// `struct S { ... } [declarators];`: a varying of a struct type
    /// declared in place (`flat in struct S { ... } s;`, which needs its
    /// location like any other), or else an [`Item::Struct`]: its
    /// definition where it stands alone.
    fn struct_item(&mut self, q: Qualifiers, first: Tok, last: Tok) -> Parsed<Item> {
        self.bump();
        let name = self.any_name("a struct name")?;
        self.structs.insert(self.t.s(name));
        let members = self.members()?;
        if self.peek() == ";" {
            self.bump();
            return Ok(Item::Struct(Some(StructDef {
                name: self.t.s(name).to_string(),
                first,
                last,
                members,
            })));
        }
        let declarators = self.declarators(None)?;
        if matches!(q.storage, Storage::In | Storage::Out | Storage::Varying) {
            return Ok(Item::Decl(GlobalDecl {
                declarators,
                struct_members: members,
                ..q.decl(self.t, first, last, name)
            }));
        }
        Ok(Item::Struct(None))
    }

    /// Skips the qualifiers at the cursor (storage, interpolation,
    /// precision, `invariant`, `centroid`, `layout(...)`); whether there
    /// were any.
    fn skip_qualifiers(&mut self) -> bool {
        let start = self.i;
        loop {
            match self.peek() {
                "layout" if self.s(self.i + 1) == "(" => {
                    self.i = self.t.matching(self.i + 1).min(self.end) + 1;
                }
                w if PRECISIONS.contains(&w) || MEMBER_QUALIFIERS.contains(&w) => {
                    self.bump();
                }
                _ => return self.i > start,
            }
        }
    }

    /// `{ T a, b[2]; ... }` of a struct or a block.
    fn members(&mut self) -> Parsed<Vec<BlockMember>> {
        self.expect("{")?;
        let mut out = Vec::new();
        while self.eat("}").is_none() {
            // `smooth out vec4 v;`, `layout(row_major) mat4 m;`: what a
            // member's qualifiers say is the compilers' to judge.
            self.skip_qualifiers();
            let ty = self.any_name("a member's type")?;
            let type_array = self.array()?.map(|a| self.spec(a));
            loop {
                let name = self.any_name("a member's name")?;
                let array = self.array()?.map(|a| self.spec(a));
                out.push(BlockMember {
                    ty: self.t.s(ty).to_string(),
                    name: self.t.s(name).to_string(),
                    name_span: self.t.span(name),
                    array: array.or_else(|| type_array.clone()),
                });
                if self.eat(",").is_none() {
                    break;
                }
            }
            self.expect(";")?;
        }
        Ok(out)
    }

    /// `a [N] = init, b, c = init ;` up to and with the `;` (none: a
    /// block or struct without an instance).
    fn declarators(&mut self, type_array: Option<ArraySpec>) -> Parsed<Vec<Declarator>> {
        let mut out = Vec::new();
        if self.eat(";").is_some() {
            return Ok(out);
        }
        loop {
            let name = self.any_name("a name")?;
            let array = self
                .array()?
                .map(|a| self.spec(a))
                .or_else(|| type_array.clone());
            let eq_tok = self.eat("=");
            let init = match eq_tok {
                Some(_) => Some(self.expr(ASSIGNMENT)?),
                None => None,
            };
            let end_tok = self.i;
            out.push(Declarator {
                name: self.t.s(name).to_string(),
                name_span: self.t.span(name),
                array,
                init,
                eq_tok,
                end_tok,
            });
            if self.eat(",").is_none() {
                self.expect(";")?;
                return Ok(out);
            }
        }
    }

    /// An array part as the items keep it, with its size where that is a
    /// literal (`constants::resolve_array_sizes` evaluates the others).
    fn spec(&self, a: Array) -> ArraySpec {
        let size = a.size.map(|e| *e);
        ArraySpec {
            len: size.as_ref().and_then(|e| literal(self, e)),
            size,
        }
    }

    /// `NAME(params)` and `;` or a body, after the return type at `ret`.
    fn function(&mut self, ret: Tok, name: Tok) -> Parsed<Item> {
        let open = self.bump();
        let close = self.t.matching(open);
        let params = self.params(close)?;
        self.i = close + 1;
        let body = match self.peek() {
            "{" => {
                let end = self.t.matching(self.i);
                let body = (self.i, end);
                self.i = end + 1;
                Some(body)
            }
            _ => {
                self.expect(";")?;
                None
            }
        };
        Ok(Item::Function(Function {
            ret_ty: self.t.s(ret).to_string(),
            name: self.t.s(name).to_string(),
            name_tok: name,
            params,
            body,
        }))
    }

    /// The parameters between the `(` just read and `close`.
    fn params(&mut self, close: Tok) -> Parsed<Vec<Param>> {
        let mut out = Vec::new();
        if self.peek() == "void" && self.i + 1 == close {
            return Ok(out);
        }
        while self.i < close {
            let mut dir = ParamDir::In;
            let mut droppable = Vec::new();
            loop {
                match self.peek() {
                    "in" => {}
                    "out" => dir = ParamDir::Out,
                    "inout" => dir = ParamDir::InOut,
                    w if w == "const" || PRECISIONS.contains(&w) => droppable.push(self.i),
                    // Not a parameter's qualifier (`layout(...)` is global
                    // only): read past, for the checks that refuse it.
                    _ if self.skip_qualifiers() => continue,
                    _ => break,
                }
                self.bump();
            }
            let ty_tok = self.any_name("a parameter's type")?;
            self.array()?;
            let name_tok = match self.t.is_ident(self.i) && self.i < close {
                true => Some(self.bump()),
                false => None,
            };
            self.array()?;
            out.push(Param {
                dir,
                ty: self.t.s(ty_tok).to_string(),
                ty_tok,
                name: name_tok.map(|n| self.t.s(n).to_string()),
                name_tok,
                droppable,
            });
            if self.i < close {
                self.expect(",")?;
            }
        }
        match self.i == close {
            true => Ok(out),
            false => Err(self.error(")")),
        }
    }
}

/// The value of an integer literal expression.
fn literal(p: &Parser, e: &Expr) -> Option<u32> {
    match e {
        Expr::Literal(k) if p.t.toks[*k].kind == TokenKind::Number => p.t.s(*k).parse().ok(),
        _ => None,
    }
}
