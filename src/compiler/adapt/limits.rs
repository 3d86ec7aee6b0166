//! How large a stage may be for the compilers to take it safely: how deep
//! its expressions nest (compilers parse and lower them recursively, and a
//! deep one could exhaust the stack and abort the whole process), and how
//! large it grows when every call is inlined, as the Vulkan driver's compiler
//! does (lavapipe inlines every function before it compiles): a call tree
//! that doubles at each level (`f1` calls `f2` twice, `f2` calls `f3` twice,
//! ...) is a few lines of GLSL and billions of statements once inlined, and
//! the driver would take all the machine's memory over it.
//!
//! A uniform is also refused where it alone would not fit the uniform block
//! the device binds ([`MAX_UNIFORM_BYTES`]): `uniform float a[100000000]`
//! compiles, and would then ask for gigabytes at every draw.
//!
//! In: a stage's tokens, or its [`StageScan`], or one uniform's type and
//! length. Out: the problem, at the first bracket or operator past
//! [`MAX_NESTING`] or [`MAX_OPERATORS`], at `main` where its inlined size
//! passes [`MAX_INLINED_TOKENS`], or at the uniform. Refuses nothing else.

use std::collections::{HashMap, HashSet};

use super::bindings::{Located, StageScan};
use super::declarations::Item;
use super::lex::{Token, TokenKind};
use super::AdaptProblem;

/// The most brackets open at once, and the most operators in one statement,
/// that a stage may have. Compilers parse and lower expressions recursively, so
/// an expression deeper than this could exhaust the stack and abort the whole
/// process; hand-written shaders stay far below (the course's deepest
/// statement has about 40 operators).
pub const MAX_NESTING: usize = 128;
pub const MAX_OPERATORS: usize = 1000;

/// The first place a stage goes past [`MAX_NESTING`] or [`MAX_OPERATORS`].
pub fn nesting_limit(text: &str, all: &[Token]) -> Option<Located> {
    let mut depth = 0usize;
    let mut operators = 0usize;
    for t in all.iter().filter(|t| !t.is_trivia()) {
        let piece = &text[t.span.clone()];
        match piece {
            "(" | "[" | "{" => {
                depth += 1;
                if depth > MAX_NESTING {
                    let problem = AdaptProblem::TooDeep {
                        what: format!("more than {MAX_NESTING} brackets open at once"),
                    };
                    return Some((problem, Some(t.span.clone())));
                }
            }
            ")" | "]" | "}" => depth = depth.saturating_sub(1),
            ";" => operators = 0,
            _ if t.kind == TokenKind::Punct && piece != "," && piece != "." => {
                operators += 1;
                if operators > MAX_OPERATORS {
                    let problem = AdaptProblem::TooDeep {
                        what: format!("more than {MAX_OPERATORS} operators in one statement"),
                    };
                    return Some((problem, Some(t.span.clone())));
                }
            }
            _ => {}
        }
    }
    None
}

/// The most tokens `main` may take with every call inlined: about a hundred
/// times the largest hand-written shader of piglit's execution tests.
pub const MAX_INLINED_TOKENS: u64 = 1 << 20;

/// The most bytes of the uniform block one uniform may take: 64 KiB, Vulkan's
/// `maxUniformBufferRange` on lavapipe and most GPUs (and GL's usual
/// `GL_MAX_UNIFORM_BLOCK_SIZE`).
pub const MAX_UNIFORM_BYTES: u64 = 1 << 16;

/// The std140 bytes of a uniform of `ty` (an array of `len`), when it passes
/// [`MAX_UNIFORM_BYTES`].
pub fn uniform_too_large(ty: crate::interface::GlslType, len: Option<u32>) -> Option<u64> {
    let (size, _) = ty.std140_size_align();
    let bytes = match len {
        // std140: every array element starts on 16 bytes.
        Some(n) => u64::from(size.div_ceil(16) * 16) * u64::from(n),
        None => u64::from(size),
    };
    (bytes > MAX_UNIFORM_BYTES).then_some(bytes)
}

/// The problem, where `main` inlines to more than [`MAX_INLINED_TOKENS`].
pub fn call_tree_too_large(s: &StageScan) -> Option<Located> {
    if inlined_size(s) <= MAX_INLINED_TOKENS {
        return None;
    }
    let at = s
        .functions
        .get("main")
        .and_then(|m| m.first())
        .and_then(|&i| match s.items.get(i) {
            Some(Item::Function(f)) => Some(s.toks.span(f.name_tok)),
            _ => None,
        });
    Some((AdaptProblem::CallTreeTooLarge, at))
}

/// The tokens of the bodies of `main` (its largest overload) with the
/// bodies of the functions it calls inlined, saturating. A function met
/// again while its own size is worked out (recursion, which GLSL forbids)
/// counts nothing more. Depth first with a stack of its own: a chain of
/// thousands of calls must not exhaust the thread's stack.
fn inlined_size(s: &StageScan) -> u64 {
    let mut sizes: HashMap<&str, u64> = HashMap::new();
    let mut open: HashSet<&str> = HashSet::new();
    let mut stack: Vec<(&str, bool)> = vec![("main", false)];
    while let Some((name, callees_done)) = stack.pop() {
        if callees_done {
            let size = bodies(s, name)
                .map(|(own, calls)| {
                    calls.iter().fold(own, |n, c| {
                        n.saturating_add(sizes.get(c).copied().unwrap_or(0))
                    })
                })
                .max()
                .unwrap_or(0);
            sizes.insert(name, size);
            open.remove(name);
        } else if !sizes.contains_key(name) && open.insert(name) {
            stack.push((name, true));
            for (_, calls) in bodies(s, name) {
                stack.extend(calls.into_iter().map(|c| (c, false)));
            }
        }
    }
    sizes.get("main").copied().unwrap_or(0)
}

/// Each body of the overloads of `name`: its own tokens, and the names of
/// the student's functions it calls, once per call.
fn bodies<'s>(s: &'s StageScan, name: &str) -> impl Iterator<Item = (u64, Vec<&'s str>)> + 's {
    let t = &s.toks;
    let overloads = s.functions.get(name).map(Vec::as_slice).unwrap_or_default();
    overloads.iter().filter_map(move |&idx| {
        let Some(Item::Function(f)) = s.items.get(idx) else {
            return None;
        };
        let (open, close) = f.body?;
        let calls = (open..close)
            .filter(|&k| t.is_ident(k) && t.s(k + 1) == "(" && s.functions.contains_key(t.s(k)))
            .map(|k| t.s(k))
            .collect();
        Some(((close.saturating_sub(open) + 1) as u64, calls))
    })
}
