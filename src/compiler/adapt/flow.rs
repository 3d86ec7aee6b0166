//! What a stage's code does, read on its syntax tree: checks a student
//! wants before a picture is drawn.
//!
//! - Recursion is an error naming the functions and the call that closes the
//!   cycle (GLSL 1.50, section 6.1: not even static recursion is allowed);
//!   the compilers would say it with internal names and no line.
//! - A course vertex stage that never writes `gl_Position` is an error: it
//!   compiles, and draws nothing.
//! - A loop that cannot end once it starts (its condition is always true,
//!   or reads only names the loop never changes, and nothing in it breaks,
//!   returns or discards) is a warning: lavapipe cuts a loop after 65,535
//!   passes and the picture may even look right, but on a GPU the draw
//!   hangs.
//!
//! In: a [`StageScan`] (its bodies and names). Out: [`Located`] problems.
//! Refuses nothing else; a body that did not parse is not judged.

use std::collections::{HashMap, HashSet};

use super::bindings::{Located, StageScan};
use super::declarations::{Function, Item};
use super::syntax::{Body, Expr, Stmt, Tok, ASSIGNMENT_OPERATORS};
use super::AdaptProblem;
use crate::compiler::Stage;

/// The functions with parsed bodies, in source order.
fn bodies<'s>(s: &'s StageScan) -> Vec<(&'s Function, &'s Body)> {
    s.items
        .iter()
        .filter_map(|i| match i {
            Item::Function(f) => Some((f, s.body(f)?)),
            _ => None,
        })
        .collect()
}

/// Every call in `body` of a function of the stage: (callee, call token).
pub(super) fn calls<'a>(s: &StageScan<'a>, body: &Body) -> Vec<(&'a str, Tok)> {
    let t = &s.toks;
    let mut out = Vec::new();
    body.each_root(&mut |root| {
        root.walk(&mut |e| {
            if let Expr::Call { callee, .. } = e {
                if s.functions.contains_key(t.s(*callee)) {
                    out.push((t.s(*callee), *callee));
                }
            }
        })
    });
    out
}

/// Recursion among the student's functions, an error at the call that
/// closes each cycle. Only names with one definition each are followed
/// (a prototype is no definition): `vec2 f(vec2 v)` calling `float
/// f(float)` is no recursion.
pub fn recursion(s: &StageScan) -> Vec<Located> {
    let t = &s.toks;
    let defined =
        |idx: &usize| matches!(s.items.get(*idx), Some(Item::Function(f)) if f.body.is_some());
    let single = |name: &str| {
        s.functions
            .get(name)
            .is_some_and(|o| o.iter().filter(|i| defined(i)).count() == 1)
    };
    let mut graph: HashMap<&str, Vec<(&str, Tok)>> = HashMap::new();
    for (f, body) in bodies(s) {
        if single(&f.name) {
            let callees = calls(s, body).into_iter().filter(|(c, _)| single(c));
            graph.entry(t.s(f.name_tok)).or_default().extend(callees);
        }
    }
    let mut names: Vec<&str> = graph.keys().copied().collect();
    names.sort();
    // Depth first with a stack of its own (a chain of thousands of calls
    // must not exhaust the thread's stack); each cycle is reported once.
    let mut done: HashSet<&str> = HashSet::new();
    let mut reported: HashSet<Vec<&str>> = HashSet::new();
    let mut out = Vec::new();
    for &start in &names {
        if done.contains(start) {
            continue;
        }
        let mut path: Vec<&str> = vec![start];
        let mut next: Vec<usize> = vec![0];
        while let Some(&name) = path.last() {
            let k = *next.last().unwrap_or(&0);
            let edges = graph.get(name).map(Vec::as_slice).unwrap_or_default();
            let Some(&(callee, at)) = edges.get(k) else {
                done.insert(name);
                path.pop();
                next.pop();
                continue;
            };
            if let Some(n) = next.last_mut() {
                *n += 1;
            }
            if let Some(from) = path.iter().position(|&p| p == callee) {
                let mut cycle: Vec<&str> = path[from..].to_vec();
                let mut key = cycle.clone();
                key.sort();
                if reported.insert(key) {
                    cycle.push(callee);
                    out.push((
                        AdaptProblem::Recursion {
                            name: callee.to_string(),
                            cycle: cycle.join(" -> "),
                        },
                        Some(t.span(at)),
                    ));
                }
            } else if !done.contains(callee) {
                path.push(callee);
                next.push(0);
            }
        }
    }
    out
}

/// The course's checks on a vertex or fragment stage: a vertex stage
/// writes `gl_Position`, and no loop is endless.
pub fn framework(s: &StageScan, stage: Stage) -> Vec<Located> {
    if !s.names.unparsed.is_empty() {
        return Vec::new();
    }
    let mut out = Vec::new();
    let bodies = bodies(s);
    if stage == Stage::Vertex {
        let main = bodies.iter().find(|(f, _)| f.name == "main");
        let writes = bodies
            .iter()
            .any(|(_, b)| writes_anywhere(s, b, "gl_Position"));
        if let (Some((main, _)), false) = (main, writes) {
            out.push((AdaptProblem::NoPosition, Some(s.toks.span(main.name_tok))));
        }
    }
    for (_, body) in &bodies {
        body.each_stmt(&mut |stmt| {
            if let Some(why) = endless(s, stmt) {
                let kw = match stmt {
                    Stmt::While { kw, .. } | Stmt::DoWhile { kw, .. } | Stmt::For { kw, .. } => *kw,
                    _ => return,
                };
                out.push((AdaptProblem::EndlessLoop { why }, Some(s.toks.span(kw))));
            }
        });
    }
    out
}

/// The name an lvalue writes: `v` of `v`, `v.xy`, `v[i]`, `(v)`.
fn root(e: &Expr) -> Option<Tok> {
    match e {
        Expr::Name(t) => Some(*t),
        Expr::Field { base, .. } | Expr::Index { base, .. } => root(base),
        Expr::Paren { inner, .. } => root(inner),
        _ => None,
    }
}

/// The names `e` may write: assigned, incremented or decremented, or passed
/// to a user function or to `modf` (the one built-in of GLSL 1.10-1.50 with
/// an `out` parameter).
fn written<'a>(s: &StageScan<'a>, e: &Expr, out: &mut HashSet<&'a str>) {
    let t = &s.toks;
    e.walk(&mut |x| match x {
        Expr::Binary { lhs, op, .. } if ASSIGNMENT_OPERATORS.contains(&t.s(*op)) => {
            out.extend(root(lhs).map(|r| t.s(r)));
        }
        Expr::Prefix { op, operand } | Expr::Postfix { operand, op }
            if matches!(t.s(*op), "++" | "--") =>
        {
            out.extend(root(operand).map(|r| t.s(r)));
        }
        Expr::Call { callee, args, .. }
            if s.functions.contains_key(t.s(*callee)) || t.s(*callee) == "modf" =>
        {
            out.extend(args.iter().filter_map(root).map(|r| t.s(r)));
        }
        _ => {}
    });
}

fn writes_anywhere(s: &StageScan, body: &Body, name: &str) -> bool {
    let mut names = HashSet::new();
    body.each_root(&mut |root| written(s, root, &mut names));
    names.contains(name)
}

/// Why the loop `stmt` cannot end once it starts, if it cannot.
fn endless(s: &StageScan, stmt: &Stmt) -> Option<String> {
    let t = &s.toks;
    let (cond, body, step) = match stmt {
        Stmt::While { cond, body, .. } => (Some(cond.expr()), &**body, None),
        Stmt::DoWhile { cond, body, .. } => (Some(cond), &**body, None),
        Stmt::For {
            cond, step, body, ..
        } => (cond.as_ref().map(|c| c.expr()), &**body, step.as_ref()),
        _ => return None,
    };
    if escapes(t, body, 0) {
        return None;
    }
    // What the loop writes, and whether it calls the student's functions
    // (which may change any global).
    let mut writes = HashSet::new();
    let mut calls_user = false;
    let exprs: Vec<&Expr> = cond.into_iter().chain(step).collect();
    let mut visit = |e: &Expr| {
        written(s, e, &mut writes);
        e.walk(&mut |x| {
            if let Expr::Call { callee, .. } = x {
                calls_user |= s.functions.contains_key(t.s(*callee));
            }
        });
    };
    exprs.iter().for_each(|e| visit(e));
    body.each_stmt(&mut |st| st.each_direct_root(&mut visit));
    let Some(cond) = cond else {
        return Some("it has no condition".into());
    };
    let mut reads = Vec::new();
    let mut pure = true;
    cond.walk(&mut |x| match x {
        Expr::Name(n) => reads.push(t.s(*n)),
        Expr::Call { callee, .. } if s.functions.contains_key(t.s(*callee)) => pure = false,
        _ => {}
    });
    if !pure {
        return None;
    }
    if reads.is_empty() {
        let literal = matches!(cond, Expr::Literal(l) if t.s(*l) == "true");
        return literal.then(|| "its condition is always true".into());
    }
    if calls_user
        || reads
            .iter()
            .any(|r| writes.contains(r) || r.starts_with("gl_"))
    {
        return None;
    }
    reads.sort();
    reads.dedup();
    let names: Vec<String> = reads.iter().map(|r| format!("`{r}`")).collect();
    Some(format!(
        "its condition reads only {}, which the loop never changes",
        names.join(", ")
    ))
}

/// Whether something in `st` leaves the loop around it: a `return` or
/// `discard` anywhere, a `break` not inside a nested loop or `switch`
/// (`depth` counts those).
fn escapes(t: &super::declarations::Tokens, st: &Stmt, depth: usize) -> bool {
    match st {
        Stmt::Jump { kw, .. } => match t.s(*kw) {
            "return" | "discard" => true,
            "break" => depth == 0,
            _ => false,
        },
        Stmt::Block { stmts, .. } => stmts.iter().any(|s| escapes(t, s, depth)),
        Stmt::Switch { stmts, .. } => stmts.iter().any(|s| escapes(t, s, depth + 1)),
        Stmt::If {
            then, otherwise, ..
        } => escapes(t, then, depth) || otherwise.as_ref().is_some_and(|o| escapes(t, o, depth)),
        Stmt::While { body, .. } | Stmt::DoWhile { body, .. } | Stmt::For { body, .. } => {
            escapes(t, body, depth + 1)
        }
        Stmt::Decl(_) | Stmt::Expr { .. } | Stmt::Empty(_) | Stmt::Label { .. } => false,
    }
}
