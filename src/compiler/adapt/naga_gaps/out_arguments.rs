//! `out`/`inout` arguments that are not plain variables (`f(s.m)`, `f(v[i])`,
//! `f(v.x)`), copied through a temporary before the statement and back after
//! it: naga's SPIR-V writer panics on them. Each index is read once, before the
//! call, as GL evaluates the argument's lvalue.
//!
//! In: a [`StageScan`]. Out: edits in [`GapEdits`]. Refuses nothing: a call it
//! cannot wrap (in a loop header or condition, an array parameter, overloads
//! that disagree) is left as written.

use std::collections::BTreeSet;

use super::super::bindings::StageScan;
use super::super::declarations::{Function, Item, ParamDir, Tokens};
use super::super::rewrite::fresh_name;
use super::super::source_map::{Edit, Piece};
use super::super::syntax::{Expr, Stmt};
use super::{functions, text, GapEdits};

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
        let Some(body) = s.body(f) else {
            continue;
        };
        let mut simple = Vec::new();
        simple_statements(&body.stmts, false, &mut simple);
        for (stmt, braces) in simple {
            if let Some(statement) = out_statement(s, stmt, braces) {
                copy_through_temporaries(&s.toks, f, &statement, taken, &mut counter, g);
            }
        }
    }
}

/// The statements a temporary can wrap: expression statements, declarations
/// and `return`s, each with whether it is the unbraced body of
/// `if`/`else`/`while`/`for` (`unbraced`). Loop headers, conditions and
/// the unbraced body of a `do` are not among them.
fn simple_statements<'b>(stmts: &'b [Stmt], unbraced: bool, out: &mut Vec<(&'b Stmt, bool)>) {
    for stmt in stmts {
        match stmt {
            Stmt::Expr { .. } | Stmt::Decl(_) | Stmt::Jump { .. } => out.push((stmt, unbraced)),
            Stmt::Block { stmts, .. } | Stmt::Switch { stmts, .. } => {
                simple_statements(stmts, false, out)
            }
            Stmt::If {
                then, otherwise, ..
            } => {
                simple_statements(std::slice::from_ref(then), true, out);
                if let Some(o) = otherwise {
                    simple_statements(std::slice::from_ref(o), true, out);
                }
            }
            Stmt::While { body, .. } | Stmt::For { body, .. } => {
                simple_statements(std::slice::from_ref(body), true, out)
            }
            Stmt::DoWhile { body, .. } => {
                if let Stmt::Block { stmts, .. } = &**body {
                    simple_statements(stmts, false, out)
                }
            }
            Stmt::Empty(_) | Stmt::Label { .. } => {}
        }
    }
}

/// The [`OutArg`]s that the calls of user functions in `stmt` pass, if any.
fn out_statement(s: &StageScan, stmt: &Stmt, braces: bool) -> Option<OutStatement> {
    let t = &s.toks;
    let (start, stop, roots): (usize, usize, Vec<&Expr>) = match stmt {
        Stmt::Expr { expr, semi } => (expr.tokens().0, *semi, vec![expr]),
        Stmt::Decl(d) => (
            d.first,
            d.semi,
            d.declarators
                .iter()
                .filter_map(|n| n.init.as_ref())
                .collect(),
        ),
        Stmt::Jump {
            kw,
            value: Some(v),
            semi,
        } => (*kw, *semi, vec![v]),
        _ => return None,
    };
    let mut args = Vec::new();
    for root in roots {
        root.walk(&mut |e| {
            let Expr::Call {
                callee,
                args: given,
                ..
            } = e
            else {
                return;
            };
            let Some(overloads) = s.functions.get(t.s(*callee)) else {
                return;
            };
            let candidates: Vec<&Function> = overloads
                .iter()
                .filter_map(|&fi| match s.items.get(fi) {
                    Some(Item::Function(c)) if c.params.len() == given.len() => Some(c),
                    _ => None,
                })
                .collect();
            let Some(first) = candidates.first() else {
                return;
            };
            for (p, arg) in given.iter().enumerate() {
                let (a, b) = arg.tokens();
                let param = &first.params[p];
                // An array parameter would need an array temporary: left as is.
                let array_param = param.name_tok.is_some_and(|n| t.s(n + 1) == "[");
                if param.dir == ParamDir::In || array_param || !is_lvalue(arg) {
                    continue;
                }
                // Overloads that disagree on this parameter: leave it to glslang.
                if candidates
                    .iter()
                    .any(|c| c.params[p].ty != param.ty || c.params[p].dir != param.dir)
                {
                    continue;
                }
                args.push(OutArg {
                    ty: param.ty.clone(),
                    first: a,
                    last: b,
                });
            }
        });
    }
    (!args.is_empty()).then_some(OutStatement {
        start,
        stop,
        braces,
        args,
    })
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
fn is_lvalue(e: &Expr) -> bool {
    fn selects_from_variable(e: &Expr) -> bool {
        match e {
            Expr::Name(_) => true,
            Expr::Field { base, .. } | Expr::Index { base, .. } => selects_from_variable(base),
            _ => false,
        }
    }
    matches!(e, Expr::Field { .. } | Expr::Index { .. }) && selects_from_variable(e)
}
