//! naga's gaps, closed in the text: what naga's GLSL front end lacks, rejects or
//! miscompiles, rewritten into forms it compiles correctly.
//!
//! In: a [`StageScan`] and its [`StagePlan`]. Out: [`GapEdits`]: edits, helper
//! functions for the shared header, and the renames they introduce. Refuses
//! nothing: a form it cannot rewrite safely is left as written (the driver then
//! falls back to glslang), never rewritten into something that means otherwise.
//!
//! Closed here: `modf` and `matrixCompMult` (generated helpers), global
//! initialisers that are not constants (moved to the start of `main`, which naga
//! would otherwise drop), `a && f()` / `a || ++x` with an effect on the right
//! (a conditional, which naga lowers to a branch, so it short-circuits),
//! struct members, array elements and components passed as `out`/`inout`
//! arguments (copied through a temporary, naga's SPIR-V writer panics on them),
//! `return 0;` in float functions, unary minus on unsigned values and `%`
//! between an integer vector and a scalar (`integer_operands`), and
//! a prototype repeated after its function, callees declared after their
//! callers, arrays declared without a size
//! (`declarations`), and `do`-`while` loops (a `for` loop that
//! tests the condition at the top of every pass but the first: naga's `continue`
//! in a `do`-`while` skips the condition, and its condition sees the body's
//! declarations).

use std::collections::BTreeSet;

use super::bindings::StageScan;
use super::declarations::{Function, Item, Storage};
use super::rewrite::fresh_name;
use super::source_map::{Edit, Piece};
use super::syntax::{Expr, Stmt, ASSIGNMENT_OPERATORS};
use super::StagePlan;
use crate::interface::GlslType;

mod declarations;
mod integer_operands;
mod out_arguments;
use declarations::{callees_first, implicit_array_sizes, repeated_prototypes};
use integer_operands::integer_operands;
use out_arguments::out_arguments;

#[derive(Default)]
pub struct GapEdits {
    pub edits: Vec<Edit>,
    /// Helper functions for the top of the stage.
    pub helpers: String,
    /// (adapted, original) names.
    pub renames: Vec<(String, String)>,
}

const MODF_TYPES: [&str; 4] = ["float", "vec2", "vec3", "vec4"];
/// Every matrix type with its column count (GLSL 1.20 has the non-square ones).
const MATRIX_TYPES: [(&str, usize); 9] = [
    ("mat2", 2),
    ("mat3", 3),
    ("mat4", 4),
    ("mat2x3", 2),
    ("mat2x4", 2),
    ("mat3x2", 3),
    ("mat3x4", 3),
    ("mat4x2", 4),
    ("mat4x3", 4),
];

pub fn close(s: &StageScan, plan: &StagePlan) -> GapEdits {
    let mut g = GapEdits::default();
    let taken = &s.idents;
    missing_builtins(s, taken, &mut g);
    return_int_literals(s, &mut g);
    global_initialisers(s, plan, &mut g);
    short_circuits(s, &mut g);
    out_arguments(s, taken, &mut g);
    parameter_qualifiers(s, &mut g);
    do_while_loops(s, taken, &mut g);
    integer_operands(s, &mut g);
    repeated_prototypes(s, &mut g);
    callees_first(s, &mut g);
    implicit_array_sizes(s, &mut g);
    g
}

fn text(t: impl Into<String>, anchor: std::ops::Range<usize>) -> Piece {
    Piece::Text {
        text: t.into(),
        anchor,
    }
}

/// `modf` and `matrixCompMult` -> generated helpers (unless the student defines
/// functions by those names).
fn missing_builtins(s: &StageScan, taken: &BTreeSet<&str>, g: &mut GapEdits) {
    let t = &s.toks;
    for builtin in ["modf", "matrixCompMult"] {
        if s.functions.contains_key(builtin) {
            continue;
        }
        let calls: Vec<usize> = (0..t.toks.len())
            .filter(|&i| t.s(i) == builtin && t.s(i + 1) == "(" && !(i > 0 && t.s(i - 1) == "."))
            .collect();
        if calls.is_empty() {
            continue;
        }
        let helper = fresh_name(&format!("shadelab_{builtin}"), taken);
        for i in calls {
            g.edits.push(Edit::replace(t.span(i), helper.clone()));
        }
        if builtin == "modf" {
            for ty in MODF_TYPES {
                g.helpers.push_str(&format!(
                    " {ty} {helper}({ty} x, out {ty} i) {{ i = trunc(x); return x - trunc(x); }}"
                ));
            }
        } else {
            for (ty, n) in MATRIX_TYPES {
                let cols: Vec<String> = (0..n).map(|c| format!("a[{c}] * b[{c}]")).collect();
                g.helpers.push_str(&format!(
                    " {ty} {helper}({ty} a, {ty} b) {{ return {ty}({}); }}",
                    cols.join(", ")
                ));
            }
        }
        g.renames.push((helper, builtin.to_string()));
    }
}

fn functions<'s>(s: &'s StageScan) -> impl Iterator<Item = &'s Function> {
    s.items.iter().filter_map(|i| match i {
        Item::Function(f) => Some(f),
        _ => None,
    })
}

/// `return 0;` (or `return -1;`) in a float function -> `return 0.0;`.
fn return_int_literals(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    for f in functions(s).filter(|f| f.ret_ty == "float") {
        let Some(body) = s.body(f) else {
            continue;
        };
        body.each_stmt(&mut |stmt| {
            let Stmt::Jump { value: Some(v), .. } = stmt else {
                return;
            };
            let literal = match v {
                Expr::Prefix { op, operand } if t.s(*op) == "-" => &**operand,
                v => v,
            };
            if let Expr::Literal(n) = literal {
                if t.s(*n).bytes().all(|b| b.is_ascii_digit()) {
                    g.edits
                        .push(Edit::replace(t.span(*n), format!("{}.0", t.s(*n))));
                }
            }
        });
    }
}

/// Globals initialised from anything but literals and constructors: naga drops
/// such initialisers, so they become assignments at the start of `main`, in
/// declaration order.
fn global_initialisers(s: &StageScan, plan: &StagePlan, g: &mut GapEdits) {
    let t = &s.toks;
    let Some((open, _)) = functions(s).find(|f| f.name == "main").and_then(|f| f.body) else {
        return;
    };
    let at = t.span(open).end;
    for item in &s.items {
        let Item::Decl(d) = item else { continue };
        if d.storage != Storage::None || d.block.is_some() || d.first > open {
            continue;
        }
        for decl in &d.declarators {
            let (Some(init), Some(eq)) = (&decl.init, decl.eq_tok) else {
                continue;
            };
            let (a, b) = init.tokens();
            let constant = (a..=b).all(|i| {
                !t.is_ident(i)
                    || matches!(t.s(i), "true" | "false" | "float" | "int" | "uint" | "bool")
                    || GlslType::from_name(t.s(i)).is_some()
            });
            if constant {
                continue;
            }
            let init = t.range(a, b);
            // From the end of the declarator's name (or array size) to the end of
            // the initialiser, so no blank is left before the `;`.
            g.edits
                .push(Edit::replace(t.span(eq - 1).end..init.end, ""));
            let name = plan.keyword_renames.get(&decl.name).unwrap_or(&decl.name);
            g.edits.push(Edit {
                range: at..at,
                pieces: vec![
                    text(format!(" {name} = "), decl.name_span.clone()),
                    Piece::Original(init.clone()),
                    text(";", init.end.saturating_sub(1)..init.end),
                ],
                local: false,
            });
        }
    }
}

/// `const in float x` / `highp float x` parameters -> `in float x` /
/// `float x`: naga rejects both qualifiers on parameters.
fn parameter_qualifiers(s: &StageScan, g: &mut GapEdits) {
    for f in functions(s) {
        for p in &f.params {
            for &k in &p.droppable {
                let span = s.toks.span(k);
                // Take the blank after the qualifier too, so the columns of the
                // rest stay readable.
                let end = if s.text[span.end..].starts_with(' ') {
                    span.end + 1
                } else {
                    span.end
                };
                g.edits.push(Edit::replace(span.start..end, ""));
            }
        }
    }
}

/// The most `&&`/`||` in one expression that is rewritten.
const MAX_CHAIN: usize = 64;

/// `a && f()` -> `((a) ? (f()) : false)`, `a || f()` -> `((a) ? true : (f()))`
/// where the right side has an effect: it calls a user function, increments,
/// decrements or assigns (`a && ++x > 0.0`). The operands are the tree's; an
/// expression with more than [`MAX_CHAIN`] `&&`/`||` is left to glslang
/// rather than nested that deep.
fn short_circuits(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    let logical = |e: &Expr| match e {
        Expr::Binary { op, .. } => matches!(t.s(*op), "&&" | "||"),
        _ => false,
    };
    for body in &s.bodies {
        body.each_root(&mut |root| {
            let mut count = 0usize;
            root.walk(&mut |e| count += usize::from(logical(e)));
            if count > MAX_CHAIN {
                return;
            }
            root.walk(&mut |e| {
                let Expr::Binary { lhs, op, rhs } = e else {
                    return;
                };
                if !logical(e) || !has_effect(s, rhs) {
                    return;
                }
                let and = t.s(*op) == "&&";
                let (a, b) = (
                    t.range(lhs.tokens().0, lhs.tokens().1),
                    t.range(rhs.tokens().0, rhs.tokens().1),
                );
                let opspan = t.span(*op);
                let mid = if and { ") ? (" } else { ") ? true : (" };
                let end = if and { ") : false)" } else { "))" };
                g.edits.push(Edit {
                    range: a.start..b.end,
                    pieces: vec![
                        text("((", a.start..a.start + 1),
                        Piece::Original(a),
                        text(mid, opspan),
                        Piece::Original(b.clone()),
                        text(end, b.end.saturating_sub(1)..b.end),
                    ],
                    local: false,
                });
            });
        });
    }
}

/// Whether evaluating `e` changes something: a call of a user function,
/// `++`/`--`, or an assignment.
fn has_effect(s: &StageScan, e: &Expr) -> bool {
    let t = &s.toks;
    let mut effect = false;
    e.walk(&mut |x| {
        effect |= match x {
            Expr::Call { callee, .. } => s.functions.contains_key(t.s(*callee)),
            Expr::Prefix { op, .. } | Expr::Postfix { op, .. } => matches!(t.s(*op), "++" | "--"),
            Expr::Binary { op, .. } => ASSIGNMENT_OPERATORS.contains(&t.s(*op)),
            _ => false,
        }
    });
    effect
}

/// `do BODY while (C);` -> `for (bool F = true; ; F = false) { if (!F && !(C))
/// break; BODY }`: the same loop, in a form naga compiles as GLSL means it.
fn do_while_loops(s: &StageScan, taken: &BTreeSet<&str>, g: &mut GapEdits) {
    let t = &s.toks;
    let mut counter = 0usize;
    for body in &s.bodies {
        body.each_stmt(&mut |stmt| {
            let Stmt::DoWhile { kw, cond, semi, .. } = stmt else {
                return;
            };
            let first = fresh_name(&format!("shadelab_first{counter}"), taken);
            counter += 1;
            let (c0, c1) = cond.tokens();
            let cond = t.range(c0, c1);
            let at = t.span(*kw);
            g.edits.push(Edit {
                range: at.clone(),
                pieces: vec![
                    text(
                        format!(
                            "for (bool {first} = true; ; {first} = false) {{ if (!{first} && !("
                        ),
                        at.clone(),
                    ),
                    Piece::Original(cond.clone()),
                    text(")) break;", at),
                ],
                local: false,
            });
            // `while (C);` after the body: the `while` is the token after
            // the body, and its `(` the next.
            let w = c0 - 2;
            let tail = t.span(w).start..t.span(*semi).end;
            g.edits.push(Edit::replace(tail, "}"));
        });
    }
}
