//! Integer operations naga's validator refuses although GLSL defines them:
//! unary minus on `uint` and `uvecN` (GLSL wraps it modulo 2^32), and `%`
//! or `%=` between an integer vector and a scalar (GLSL spreads the scalar
//! over the vector, as for every other arithmetic operator). Both are
//! rewritten with operands of one type: `-u` is `(uvec2(0u) - u)`, `v % s`
//! is `v % uvec2(s)`, which is what GLSL computes.
//!
//! In: a [`StageScan`]. Out: edits in [`GapEdits`]. Refuses nothing: an
//! operand whose type is not plainly known (anything but a variable, a
//! parameter or an integer literal, or an array) is left as written.

use std::collections::HashMap;

use super::super::bindings::StageScan;
use super::super::declarations::Item;
use super::super::source_map::Edit;
use super::super::syntax::{Binding, Condition, Expr, Stmt, Tok};
use super::{functions, GapEdits};

pub(super) fn integer_operands(s: &StageScan, g: &mut GapEdits) {
    let locals = local_types(s);
    let type_of = |e: &Expr| operand_type(s, &locals, e);
    for body in &s.bodies {
        body.each_root(&mut |root| {
            root.walk(&mut |e| match e {
                Expr::Prefix { op, operand } if s.toks.s(*op) == "-" => {
                    if let Some(ty) = type_of(operand).filter(|t| t.kind == 'u') {
                        let (_, last) = operand.tokens();
                        g.edits.push(Edit::replace(
                            s.toks.span(*op),
                            format!("({}(0u) - ", ty.name),
                        ));
                        g.edits
                            .push(Edit::insert(s.toks.span(last).end, ")".to_string()));
                    }
                }
                Expr::Binary { lhs, op, rhs } if matches!(s.toks.s(*op), "%" | "%=") => {
                    let (Some(a), Some(b)) = (type_of(lhs), type_of(rhs)) else {
                        return;
                    };
                    if a.kind != b.kind {
                        return;
                    }
                    let (vector, scalar) = match (a.size, b.size) {
                        (n, 1) if n > 1 => (a, rhs),
                        (1, n) if n > 1 && s.toks.s(*op) == "%" => (b, lhs),
                        _ => return,
                    };
                    let (first, last) = scalar.tokens();
                    g.edits.push(Edit::insert(
                        s.toks.span(first).start,
                        format!("{}(", vector.name),
                    ));
                    g.edits
                        .push(Edit::insert(s.toks.span(last).end, ")".to_string()));
                }
                _ => {}
            })
        });
    }
}

/// An integer type: `int`, `uint`, `ivecN` or `uvecN`.
#[derive(Debug, Clone, Copy)]
struct IntType {
    name: &'static str,
    /// `i` or `u`.
    kind: char,
    /// Components: 1 for a scalar.
    size: usize,
}

fn int_type(name: &str) -> Option<IntType> {
    const TYPES: [&str; 8] = [
        "int", "ivec2", "ivec3", "ivec4", "uint", "uvec2", "uvec3", "uvec4",
    ];
    let k = TYPES.iter().position(|t| *t == name)?;
    Some(IntType {
        name: TYPES[k],
        kind: if k < 4 { 'i' } else { 'u' },
        size: if k % 4 == 0 { 1 } else { k % 4 + 1 },
    })
}

/// The integer type of a variable, a parameter or a literal, through
/// parentheses; `None` for anything else.
fn operand_type(s: &StageScan, locals: &HashMap<Tok, String>, e: &Expr) -> Option<IntType> {
    let t = &s.toks;
    match e {
        Expr::Paren { inner, .. } => operand_type(s, locals, inner),
        Expr::Literal(k) => {
            let text = t.s(*k).to_ascii_lowercase();
            let hex = text.starts_with("0x");
            let integer = text.starts_with(|c: char| c.is_ascii_digit())
                && !text.contains('.')
                && (hex || !text.contains(['e', 'f']));
            let unsigned = text.ends_with('u');
            integer.then(|| int_type(if unsigned { "uint" } else { "int" }))?
        }
        Expr::Name(k) => match s.names.get(*k) {
            Binding::Local(decl) => int_type(locals.get(&decl)?),
            Binding::Global => global_type(s, t.s(*k)).and_then(int_type),
            _ => None,
        },
        _ => None,
    }
}

/// The type of the global variable `name` that is not an array.
fn global_type<'s>(s: &'s StageScan, name: &str) -> Option<&'s str> {
    s.items.iter().find_map(|item| match item {
        Item::Decl(d) if d.block.is_none() => d
            .declarators
            .iter()
            .find(|x| x.name == name && x.array.is_none())
            .map(|_| d.ty.as_str()),
        _ => None,
    })
}

/// The type of every local and parameter that is not an array, by the token
/// that declares it.
fn local_types(s: &StageScan) -> HashMap<Tok, String> {
    let t = &s.toks;
    let mut types = HashMap::new();
    for f in functions(s) {
        for p in &f.params {
            if let Some(name) = p.name_tok.filter(|&n| t.s(n + 1) != "[") {
                types.insert(name, p.ty.clone());
            }
        }
    }
    for body in &s.bodies {
        body.each_stmt(&mut |stmt| {
            let decls: Vec<(Tok, Tok)> = match stmt {
                Stmt::Decl(d) if d.ty.array.is_none() => d
                    .declarators
                    .iter()
                    .filter(|x| x.array.is_none())
                    .map(|x| (x.name, d.ty.name))
                    .collect(),
                Stmt::While {
                    cond: Condition::Decl { ty, name, .. },
                    ..
                }
                | Stmt::For {
                    cond: Some(Condition::Decl { ty, name, .. }),
                    ..
                } if ty.array.is_none() => vec![(*name, ty.name)],
                _ => Vec::new(),
            };
            for (name, ty) in decls {
                types.insert(name, t.s(ty).to_string());
            }
        });
    }
    types
}
