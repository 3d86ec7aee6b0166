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
//! would otherwise drop), `a && f()` / `a || f()` with a user function on the
//! right (a conditional, which naga lowers to a branch, so it short-circuits),
//! struct members, array elements and components passed as `out`/`inout`
//! arguments (copied through a temporary, naga's SPIR-V writer panics on them),
//! and `return 0;` in float functions.

use std::collections::{BTreeMap, BTreeSet};

use super::bindings::StageScan;
use super::declarations::{Function, Item, ParamDir, Storage, Tokens};
use super::rewrite::fresh_name;
use super::source_map::{Edit, Piece};
use super::StagePlan;
use crate::interface::GlslType;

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

/// `return 0;` in a float function -> `return 0.0;`.
fn return_int_literals(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    for f in functions(s) {
        let Some((open, close)) = f.body else {
            continue;
        };
        if f.ret_ty != "float" {
            continue;
        }
        for i in open..close {
            if t.s(i) != "return" {
                continue;
            }
            let n = if t.s(i + 1) == "-" { i + 2 } else { i + 1 };
            let lit = t.s(n);
            if t.s(n + 1) == ";" && !lit.is_empty() && lit.bytes().all(|b| b.is_ascii_digit()) {
                g.edits.push(Edit::replace(t.span(n), format!("{lit}.0")));
            }
        }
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
            let (Some((a, b)), Some(eq)) = (decl.init, decl.eq_tok) else {
                continue;
            };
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

/// The longest `&&`/`||` chain that is rewritten.
const MAX_CHAIN: usize = 64;
/// How far (in tokens) an operand or statement is looked for.
const SCAN_LIMIT: usize = 4096;

const ASSIGN: [&str; 11] = [
    "=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "|=", "^=",
];

/// `a && f()` -> `((a) ? (f()) : false)`, `a || f()` -> `((a) ? true : (f()))`
/// where the right side calls a user function.
fn short_circuits(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    for f in functions(s) {
        let Some((open, close)) = f.body else {
            continue;
        };
        for i in open + 1..close {
            let op = t.s(i);
            if op != "&&" && op != "||" {
                continue;
            }
            let and = op == "&&";
            let stop_left = |w: &str| {
                matches!(w, "(" | "[" | "{" | "}" | ";" | "," | "?" | ":" | "return")
                    || ASSIGN.contains(&w)
                    || (and && matches!(w, "||" | "^^"))
            };
            let stop_right = |w: &str| {
                matches!(w, ")" | "]" | "}" | "{" | ";" | "," | "?" | ":")
                    || ASSIGN.contains(&w)
                    || w == "||"
                    || (and && matches!(w, "&&" | "^^"))
            };
            // Operands are scanned within bounds: a longer chain or operand is
            // left to glslang rather than rewritten in quadratic time or nested
            // without limit.
            let mut operators = 0usize;
            let mut j = i - 1;
            let left = loop {
                if j <= open {
                    break Some(open + 1);
                }
                if i - j > SCAN_LIMIT || operators > MAX_CHAIN {
                    break None;
                }
                let w = t.s(j);
                if matches!(w, ")" | "]") {
                    match t.opening(j, open.max(j.saturating_sub(SCAN_LIMIT))) {
                        Some(o) => j = o - 1,
                        None => break None,
                    }
                    continue;
                }
                if stop_left(w) {
                    break Some(j + 1);
                }
                operators += usize::from(matches!(w, "&&" | "||" | "^^"));
                j -= 1;
            };
            let mut j = i + 1;
            let right = loop {
                if j >= close {
                    break Some(close - 1);
                }
                if j - i > SCAN_LIMIT || operators > MAX_CHAIN {
                    break None;
                }
                let w = t.s(j);
                if matches!(w, "(" | "[") {
                    j = t.matching(j) + 1;
                    continue;
                }
                if stop_right(w) {
                    break Some(j - 1);
                }
                operators += usize::from(matches!(w, "&&" | "||" | "^^"));
                j += 1;
            };
            let (Some(left), Some(right)) = (left, right) else {
                continue;
            };
            if left >= i || right <= i {
                continue;
            }
            let calls_user =
                (i + 1..=right).any(|k| t.s(k + 1) == "(" && s.functions.contains_key(t.s(k)));
            if !calls_user {
                continue;
            }
            let (a, b) = (t.range(left, i - 1), t.range(i + 1, right));
            let opspan = t.span(i);
            let mid = if and { ") ? (" } else { ") ? true : (" };
            let end = if and { ") : false)" } else { "))" };
            g.edits.push(Edit {
                range: a.start..b.end,
                pieces: vec![
                    text("((", a.start..a.start + 1),
                    Piece::Original(a),
                    text(mid, opspan.clone()),
                    Piece::Original(b.clone()),
                    text(end, b.end.saturating_sub(1)..b.end),
                ],
                local: false,
            });
        }
    }
}

/// One `out`/`inout` argument that is not a plain variable.
struct OutArg {
    ty: String,
    /// Token indices of the argument (inclusive).
    first: usize,
    last: usize,
}

/// A statement whose calls pass [`OutArg`]s, to be wrapped in temporaries.
struct OutStatement {
    /// Token indices of its first token and of the `;` that ends it.
    start: usize,
    stop: usize,
    /// Whether it is the unbraced body of `if`/`else`/`while`/`for`.
    braces: bool,
    args: Vec<OutArg>,
}

/// `f(s.m)` with an `out`/`inout` parameter -> a temporary copied in before the
/// statement and back after it.
fn out_arguments(s: &StageScan, taken: &BTreeSet<&str>, g: &mut GapEdits) {
    let mut counter = 0usize;
    for f in functions(s) {
        let Some((open, close)) = f.body else {
            continue;
        };
        for statement in out_statements(s, open, close) {
            copy_through_temporaries(&s.toks, f, &statement, taken, &mut counter, g);
        }
    }
}

/// The statements of the body `open..close` that pass [`OutArg`]s, in source order.
fn out_statements(s: &StageScan, open: usize, close: usize) -> Vec<OutStatement> {
    let t = &s.toks;
    // Statement start token -> the statement.
    let mut statements: BTreeMap<usize, OutStatement> = BTreeMap::new();
    for i in open + 1..close {
        if !(t.is_ident(i) && t.s(i + 1) == "(") {
            continue;
        }
        let Some(overloads) = s.functions.get(t.s(i)) else {
            continue;
        };
        let paren = i + 1;
        let Some(end) = t.matching_within(paren, SCAN_LIMIT) else {
            continue;
        };
        let args = call_arguments(t, paren, end);
        let candidates: Vec<&Function> = overloads
            .iter()
            .filter_map(|&fi| match s.items.get(fi) {
                Some(Item::Function(c)) if c.params.len() == args.len() => Some(c),
                _ => None,
            })
            .collect();
        let Some(first) = candidates.first() else {
            continue;
        };
        for (p, &(a, b)) in args.iter().enumerate() {
            let param = &first.params[p];
            // An array parameter would need an array temporary: left as is.
            let array_param = param.name_tok.is_some_and(|n| t.s(n + 1) == "[");
            if param.dir == ParamDir::In || b < a || array_param || !is_lvalue(t, a, b) {
                continue;
            }
            // Overloads that disagree on this parameter: leave it to glslang.
            if candidates
                .iter()
                .any(|c| c.params[p].ty != param.ty || c.params[p].dir != param.dir)
            {
                continue;
            }
            let Some((start, stop, braces)) = statement_of(t, open, close, i) else {
                continue;
            };
            let entry = statements.entry(start).or_insert(OutStatement {
                start,
                stop,
                braces,
                args: Vec::new(),
            });
            entry.args.push(OutArg {
                ty: param.ty.clone(),
                first: a,
                last: b,
            });
        }
    }
    statements.into_values().collect()
}

/// The arguments of the call whose parentheses are at `paren` and `end`, as
/// token indices (inclusive; `b < a` for an empty one).
fn call_arguments(t: &Tokens, paren: usize, end: usize) -> Vec<(usize, usize)> {
    let mut args = Vec::new();
    let mut k = paren + 1;
    while k < end {
        let e = t.find_at_depth0(k, end, |w| w == ",");
        args.push((k, e.saturating_sub(1)));
        k = e + 1;
    }
    args
}

/// Edits that copy each argument of `st` through a temporary before the
/// statement and back after it (braced, or through a return temporary).
fn copy_through_temporaries(
    t: &Tokens,
    f: &Function,
    st: &OutStatement,
    taken: &BTreeSet<&str>,
    counter: &mut usize,
    g: &mut GapEdits,
) {
    let (start, stop, braces) = (st.start, st.stop, st.braces);
    let is_return = t.s(start) == "return";
    let is_decl = t.is_ident(start) && t.is_ident(start + 1) && t.s(start) != "return"
        || t.s(start) == "const";
    if (is_return && (f.ret_ty == "void" || braces)) || (is_decl && braces) {
        return;
    }
    let open_brace = !is_decl;
    let mut pre = vec![text(if open_brace { "{ " } else { "" }, t.span(start))];
    let mut post = Vec::new();
    for arg in &st.args {
        let lv = t.range(arg.first, arg.last);
        let tmp = fresh_name(&format!("shadelab_tmp{counter}"), taken);
        *counter += 1;
        pre.push(text(format!("{} {tmp} = ", arg.ty), lv.clone()));
        pre.push(Piece::Original(lv.clone()));
        pre.push(text("; ", lv.clone()));
        post.push(text(" ", lv.clone()));
        post.push(Piece::Original(lv.clone()));
        post.push(text(format!(" = {tmp};"), lv.clone()));
        g.edits.push(Edit {
            local: true,
            ..Edit::replace(lv, tmp)
        });
    }
    let end = t.span(stop).end;
    if is_return {
        let ret = fresh_name("shadelab_ret", taken);
        pre.push(text(format!("{} {ret} =", f.ret_ty), t.span(start)));
        g.edits.push(Edit {
            range: t.span(start),
            pieces: pre,
            local: false,
        });
        post.push(text(format!(" return {ret}; }}"), t.span(stop)));
    } else {
        g.edits.push(Edit {
            range: t.span(start).start..t.span(start).start,
            pieces: pre,
            local: false,
        });
        if open_brace {
            post.push(text(" }", t.span(stop)));
        }
    }
    g.edits.push(Edit {
        range: end..end,
        pieces: post,
        local: false,
    });
}

/// `s.m`, `a[i].v`, `v.x`: a variable with member, element or component
/// selection (a plain variable needs no temporary; anything else is no lvalue).
fn is_lvalue(t: &Tokens, a: usize, b: usize) -> bool {
    if !t.is_ident(a) || a == b {
        return false;
    }
    let mut k = a + 1;
    while k <= b {
        match t.s(k) {
            "." if t.is_ident(k + 1) => k += 2,
            "[" => match t.matching_within(k, b - k + 1) {
                Some(close) => k = close + 1,
                None => return false,
            },
            _ => return false,
        }
    }
    k == b + 1
}

/// The statement around token `at` in a body: (first token, `;` token, whether
/// it is the unbraced body of `if`/`else`/`while`/`for`). `None` where the call
/// sits in a condition or loop header, which a temporary cannot wrap.
fn statement_of(t: &Tokens, open: usize, close: usize, at: usize) -> Option<(usize, usize, bool)> {
    let mut j = at;
    let (start, braces) = loop {
        j -= 1;
        if j <= open {
            break (open + 1, false);
        }
        if at - j > SCAN_LIMIT {
            return None;
        }
        match t.s(j) {
            ";" | "{" | "}" => break (j + 1, false),
            "else" => break (j + 1, true),
            "do" => return None,
            "(" | "[" => {
                if matches!(t.s(j.saturating_sub(1)), "if" | "while" | "for" | "switch") {
                    return None;
                }
            }
            ")" | "]" => {
                let o = t.opening(j, open.max(j.saturating_sub(SCAN_LIMIT)))?;
                if matches!(t.s(o.saturating_sub(1)), "if" | "while" | "for") {
                    break (j + 1, true);
                }
                j = o;
            }
            _ => {}
        }
    };
    // Forward to the `;` that ends the statement; the call may sit inside
    // brackets that close before it.
    let mut depth = 0isize;
    for stop in at..close.min(at + SCAN_LIMIT) {
        match t.s(stop) {
            "(" | "[" => depth += 1,
            ")" | "]" => depth -= 1,
            ";" if depth <= 0 => return Some((start, stop, braces)),
            "{" | "}" => return None,
            _ => {}
        }
    }
    None
}
