//! Declarations naga refuses although GLSL allows them:
//!
//! - a prototype of a function already declared or defined above it
//!   (`float f(vec4 v);` after `f`'s body, as a program of several shaders
//!   joined into one text has): naga says "Prototype already defined". The
//!   repeated prototype declares nothing new and goes.
//! - an array declared without a size, which GLSL sizes implicitly: by its
//!   initialiser (`float a[] = float[](1.0, 2.0);` has 2 elements) or, for
//!   one without, by the largest constant index the stage uses (`float a[];`
//!   then `a[5]`: 6 elements, GLSL 1.10 section 4.1.9). naga leaves such an
//!   array unsized, which its validator refuses. The size is written in.
//!
//! - functions declared after a function that calls them (`float f(float);
//!   float g(float);` with `f` calling `g`: prototypes at the top, the
//!   helpers after `main`, as students write them): naga numbers functions
//!   in the order they are first declared and its validator wants every
//!   callee numbered before its caller ("depends on [1] ... which has not
//!   been processed yet"). Each callee that is not declared yet gets a
//!   prototype right before its caller's first declaration, callees first,
//!   and its own prototypes further down go.
//!
//! In: a [`StageScan`]. Out: edits in [`GapEdits`]. Refuses nothing: an
//! array indexed by anything but an integer literal, or used whole, is left
//! as written.

use std::collections::{BTreeSet, HashMap};

use super::super::bindings::StageScan;
use super::super::declarations::{Function, Item, Storage, Tokens};
use super::super::flow::calls;
use super::super::source_map::{Edit, Piece};
use super::super::syntax::{is_builtin_type, Binding, Expr, Stmt, Tok};
use super::{functions, GapEdits};

/// A prototype after a declaration or definition of the same function.
pub(super) fn repeated_prototypes(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    let all: Vec<&Function> = functions(s).collect();
    for (k, f) in all.iter().enumerate() {
        let repeated = f.body.is_none()
            && all[..k]
                .iter()
                .any(|e| e.name == f.name && signature(t, e) == signature(t, f));
        if repeated {
            drop_prototype(t, f, g);
        }
    }
}

/// Removes prototype `f`: from after the item before it to its `;`.
fn drop_prototype(t: &Tokens, f: &Function, g: &mut GapEdits) {
    let close = t.matching(f.name_tok + 1);
    if t.s(close + 1) == ";" {
        g.edits
            .push(Edit::replace(t.range(item_start(t, f), close + 1), ""));
    }
}

/// The first token of a function's declaration: the one after the item
/// before it.
fn item_start(t: &Tokens, f: &Function) -> usize {
    (0..f.name_tok)
        .rev()
        .find(|&i| matches!(t.s(i), ";" | "}"))
        .map_or(0, |i| i + 1)
}

/// Callees declared before their callers, as naga's validator needs.
pub(super) fn callees_first(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    let all: Vec<&Function> = functions(s).filter(|f| f.name != "main").collect();
    // By name (overloads together): the first declaration and the callees
    // of every definition.
    let mut first: Vec<&str> = Vec::new();
    let mut callees: HashMap<&str, BTreeSet<&str>> = HashMap::new();
    for f in &all {
        if !first.contains(&f.name.as_str()) {
            first.push(&f.name);
        }
        if let Some(body) = s.body(f) {
            let called = callees.entry(&f.name).or_default();
            called.extend(
                calls(s, body)
                    .into_iter()
                    .map(|(c, _)| c)
                    .filter(|c| *c != "main"),
            );
        }
    }
    // Where the stage first spells each name.
    let mut first_use: HashMap<&str, usize> = HashMap::new();
    for i in (0..t.toks.len()).filter(|&i| t.is_ident(i)) {
        first_use.entry(t.s(i)).or_insert(i);
    }
    let mut declared: BTreeSet<&str> = BTreeSet::new();
    let mut hoisted: BTreeSet<&str> = BTreeSet::new();
    for &name in &first {
        let mut pending = Vec::new();
        for &c in callees.get(name).into_iter().flatten() {
            post_order(c, name, &callees, &mut declared, &mut pending);
        }
        declared.insert(name);
        if pending.is_empty() {
            continue;
        }
        let Some(caller) = all.iter().find(|f| f.name == name) else {
            continue;
        };
        let start = item_start(t, caller);
        let headers: Vec<&&Function> = all
            .iter()
            .filter(|f| pending.contains(&f.name.as_str()) && f.body.is_some())
            .collect();
        // A header that names something declared below the caller (a struct,
        // a constant array size) cannot move above it: left as written. A
        // name the stage first spells after `start` is declared after it.
        let late_name = headers.iter().any(|d| {
            let params: Vec<usize> = d.params.iter().filter_map(|p| p.name_tok).collect();
            (item_start(t, d)..t.matching(d.name_tok + 1)).any(|i| {
                t.is_ident(i)
                    && i != d.name_tok
                    && !params.contains(&i)
                    && !is_builtin_type(t.s(i))
                    && !PARAMETER_WORDS.contains(&t.s(i))
                    && first_use.get(t.s(i)).is_some_and(|&k| k >= start)
            })
        });
        if late_name {
            continue;
        }
        let mut pieces = Vec::new();
        for c in &pending {
            // A prototype per overload with a body: its header as written.
            for d in headers.iter().filter(|f| f.name == *c) {
                let close = t.matching(d.name_tok + 1);
                pieces.push(Piece::Original(t.range(item_start(t, d), close)));
                pieces.push(Piece::Text {
                    text: "; ".into(),
                    anchor: t.span(close),
                });
            }
            hoisted.insert(c);
        }
        let at = t.span(start).start;
        g.edits.push(Edit {
            range: at..at,
            pieces,
            local: false,
        });
    }
    // The hoisted functions' own prototypes would now repeat them.
    for f in all
        .iter()
        .filter(|f| f.body.is_none() && hoisted.contains(f.name.as_str()))
    {
        drop_prototype(t, f, g);
    }
}

/// The qualifiers a function header may spell.
const PARAMETER_WORDS: [&str; 9] = [
    "in",
    "out",
    "inout",
    "const",
    "highp",
    "mediump",
    "lowp",
    "precise",
    "invariant",
];

/// Declares `name`'s callees, then `name`, unless declared already (or
/// `name` is `caller` itself: recursion, refused elsewhere).
fn post_order<'n>(
    name: &'n str,
    caller: &'n str,
    callees: &HashMap<&'n str, BTreeSet<&'n str>>,
    declared: &mut BTreeSet<&'n str>,
    pending: &mut Vec<&'n str>,
) {
    if name == caller || declared.contains(name) {
        return;
    }
    // Marked first, so that a cycle (refused elsewhere) cannot loop here.
    declared.insert(name);
    for &c in callees.get(name).into_iter().flatten() {
        post_order(c, caller, callees, declared, pending);
    }
    pending.push(name);
}

/// A function's parameter types, each with its array part as written.
fn signature(t: &Tokens, f: &Function) -> Vec<String> {
    f.params
        .iter()
        .map(|p| {
            let mut ty = p.ty.clone();
            if let Some(n) = p.name_tok.filter(|&n| t.s(n + 1) == "[") {
                for i in n + 1..=t.matching(n + 1) {
                    ty.push_str(t.s(i));
                }
            }
            ty
        })
        .collect()
}

/// Arrays declared `[]`, sized from their initialiser or their uses.
pub(super) fn implicit_array_sizes(s: &StageScan, g: &mut GapEdits) {
    let t = &s.toks;
    for item in &s.items {
        // Only plain globals: a uniform or varying without a size is the
        // interface's to refuse or to size.
        let Item::Decl(d) = item else { continue };
        if !matches!(d.storage, Storage::None | Storage::Const) || d.block.is_some() {
            continue;
        }
        for x in &d.declarators {
            let Some(name) = token_at(t, x.name_span.start) else {
                continue;
            };
            if t.s(name + 1) != "[" || t.s(name + 2) != "]" {
                continue;
            }
            // GLSL lets a later declaration give the size (`float a[];`
            // then `float a[4];`): that one decides.
            let declarations = s
                .items
                .iter()
                .filter_map(|i| match i {
                    Item::Decl(d) => {
                        Some(d.declarators.iter().filter(|y| y.name == x.name).count())
                    }
                    _ => None,
                })
                .sum::<usize>();
            if declarations > 1 {
                continue;
            }
            let size = match &x.init {
                Some(init) => initialiser_size(t, init, g),
                None => largest_index(s, name, |b| b == Binding::Global),
            };
            if let Some(n) = size {
                g.edits
                    .push(Edit::insert(t.span(name + 1).end, n.to_string()));
            }
        }
    }
    for body in &s.bodies {
        body.each_stmt(&mut |stmt| {
            let Stmt::Decl(d) = stmt else { return };
            for x in &d.declarators {
                let Some(a) = x.array.as_ref().filter(|a| a.size.is_none()) else {
                    continue;
                };
                let size = match &x.init {
                    Some(init) => initialiser_size(t, init, g),
                    None => largest_index(s, x.name, |b| b == Binding::Local(x.name)),
                };
                if let Some(n) = size {
                    g.edits
                        .push(Edit::insert(t.span(a.open).end, n.to_string()));
                }
            }
        });
    }
}

/// The token that starts at byte `at`.
fn token_at(t: &Tokens, at: usize) -> Option<Tok> {
    let k = t.toks.partition_point(|tok| tok.span.start < at);
    (t.span(k).start == at).then_some(k)
}

/// The most elements an array sized from its initialiser may have. Past it
/// the array is left unsized, for glslang's SPIR-V: lavapipe compiles
/// naga's SPIR-V of a large constant array read at a computed index far
/// more slowly (piglit's `fs-vec4-const-array-indirect-access-*`, Mesa's
/// shader cache off: 64 elements 1.2 s against glslang's 1.7 s, 128
/// elements over 10 s against 5.4 s).
const MAX_SIZED_ELEMENTS: usize = 64;

/// The element count of an array constructor `T[](a, b, ...)` or
/// `T[N](...)`; an unsized constructor gets the count written in too.
fn initialiser_size(t: &Tokens, init: &Expr, g: &mut GapEdits) -> Option<usize> {
    let Expr::Call {
        array: Some(a),
        args,
        ..
    } = init
    else {
        return None;
    };
    if args.len() > MAX_SIZED_ELEMENTS {
        return None;
    }
    if a.size.is_none() {
        g.edits
            .push(Edit::insert(t.span(a.open).end, args.len().to_string()));
    }
    (!args.is_empty()).then_some(args.len())
}

/// One more than the largest index of `name`'s uses (those `is_use` says
/// are of this array), when every use is indexed by an integer literal.
fn largest_index(s: &StageScan, name: Tok, is_use: impl Fn(Binding) -> bool) -> Option<usize> {
    let t = &s.toks;
    let word = t.s(name);
    let mut largest: Option<usize> = None;
    for i in name + 1..t.toks.len() {
        if t.s(i) != word || !is_use(s.names.get(i)) || (i > 0 && t.s(i - 1) == ".") {
            continue;
        }
        if t.s(i + 1) != "[" || t.s(i + 3) != "]" {
            return None;
        }
        // GLSL sizes are `int`s: past that, glslang's own implicit sizing
        // (the fallback) says what is wrong.
        let k: usize = t
            .s(i + 2)
            .parse()
            .ok()
            .filter(|&k: &usize| k < i32::MAX as usize)?;
        largest = Some(largest.map_or(k, |l| l.max(k)));
    }
    largest.map(|k| k + 1)
}
