//! `out`/`inout` arguments that are not plain variables (`f(s.m)`, `f(v[i])`,
//! `f(v.x)`), copied through a temporary before the statement and back after
//! it: naga's SPIR-V writer panics on them. Each index is read once, before the
//! call, as GL evaluates the argument's lvalue.
//!
//! In: a [`StageScan`]. Out: edits in [`GapEdits`]. Refuses nothing: a call it
//! cannot wrap (in a loop header or condition, an array parameter, overloads
//! that disagree) is left as written.

use std::collections::{BTreeMap, BTreeSet};

use super::super::bindings::StageScan;
use super::super::declarations::{Function, Item, ParamDir, Tokens};
use super::super::rewrite::fresh_name;
use super::super::source_map::{Edit, Piece};
use super::{functions, text, GapEdits, SCAN_LIMIT};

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
pub(super) fn out_arguments(s: &StageScan, taken: &BTreeSet<&str>, g: &mut GapEdits) {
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
        let lvalue = frozen_lvalue(t, arg.first, arg.last, taken, counter, &mut pre);
        pre.push(text(format!("{} {tmp} = ", arg.ty), lv.clone()));
        pre.extend(lvalue.iter().cloned());
        pre.push(text("; ", lv.clone()));
        post.push(text(" ", lv.clone()));
        post.extend(lvalue);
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

/// The lvalue of tokens `a..=b` with each index that is not an integer literal
/// read once into an `int` temporary, declared in `pre`: GL evaluates an
/// `out`/`inout` argument's lvalue once, before the call, so the copy back
/// writes where the copy in read even when the call changes the index
/// (`f(i, v[i])` with `inout int i`).
fn frozen_lvalue(
    t: &Tokens,
    a: usize,
    b: usize,
    taken: &BTreeSet<&str>,
    counter: &mut usize,
    pre: &mut Vec<Piece>,
) -> Vec<Piece> {
    let lv = t.range(a, b);
    let mut pieces = Vec::new();
    let mut from = lv.start;
    let mut k = a + 1;
    while k <= b {
        if t.s(k) != "[" {
            k += 1;
            continue;
        }
        let Some(close) = t.matching_within(k, b - k + 1) else {
            break;
        };
        let literal = close == k + 2 && t.s(k + 1).bytes().all(|c| c.is_ascii_digit());
        if !literal && close > k + 1 {
            let idx = fresh_name(&format!("shadelab_idx{counter}"), taken);
            *counter += 1;
            let index = t.span(k + 1).start..t.span(close - 1).end;
            pre.push(text(format!("int {idx} = int("), index.clone()));
            pre.push(Piece::Original(index.clone()));
            pre.push(text("); ", index.clone()));
            pieces.push(Piece::Original(from..t.span(k).end));
            pieces.push(text(idx, index));
            from = t.span(close).start;
        }
        k = close + 1;
    }
    pieces.push(Piece::Original(from..lv.end));
    pieces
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
