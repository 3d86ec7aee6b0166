//! The GLSL preprocessor: the first stage of every compile, before the adapter.
//!
//! In: one stage's text as the student wrote it. Out: [`Preprocessed`], the
//! text the rest of the compile reads: comments, directives and the lines of
//! inactive `#if` branches are blanked (every byte but a newline becomes a
//! space, so they keep their places), macros are expanded, and the `#version`,
//! `#extension` and `#pragma` lines stay. Every line of the output is the same
//! line of the input, and [`PreprocessMap`] takes any byte back to the
//! student's, a macro's expansion to its use and its definition.
//!
//! What it reads follows the GLSL 1.50 specification's preprocessor (section
//! 3.3) and Mesa's GL compiler where the specification leaves room: object-like
//! and function-like `#define`, `#undef`, `#if`/`#elif` with `defined` and the
//! integer operators (`expr`), `#ifdef`/`#ifndef`/`#else`/`#endif`, the null
//! directive, `#line`, `#error`, `#pragma`, `#extension`, `__LINE__`,
//! `__FILE__`, `__VERSION__`, `GL_core_profile`, token pasting with `##`, and
//! backslash-newline joins ([`join_line_continuations`]); words GLSL 4.40
//! reserves and the file's version does not are respelled (`words`). The
//! files: `lexer` (tokens), `directives` (one directive line), `expr` (`#if`
//! conditions), `map` (back to the student's bytes), and here the driver and
//! macro expansion. Refuses, as [`PpProblem`]s on the
//! student's bytes: `#error`, malformed directives, a macro redefined
//! differently, reserved names (`GL_`), wrong argument counts, an unterminated
//! `#if` or comment, a `#version` after anything but comments, expansions past
//! [`MAX_EXPANDED_TOKENS`]. Never panics, on any input.

mod expr;
mod lexer;
mod map;
mod words;

pub use map::{Expansion, PreprocessMap};

use std::collections::{HashMap, VecDeque};
use std::ops::Range;
use std::rc::Rc;

use lexer::{kind_of, lex, PpKind, PpToken};

/// The most tokens the macro expansions of one file may produce: a
/// definition that doubles at each level (`#define B A A`) grows
/// exponentially, and the file is refused before it exhausts the memory.
pub const MAX_EXPANDED_TOKENS: usize = 1 << 20;

/// Function-like macro calls nested in each other's arguments, at most.
const MAX_NESTED_CALLS: usize = 128;

/// The GLSL extensions whose macros are defined: those shadelab takes.
const EXTENSION_MACROS: [&str; 1] = ["GL_ARB_explicit_attrib_location"];

/// Something the preprocessor refuses or warns about, on the student's bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PpProblem {
    pub message: String,
    pub span: Range<usize>,
    pub warning: bool,
    /// Another place the message speaks of (the earlier definition).
    pub related: Option<(Range<usize>, String)>,
}

/// A stage, preprocessed.
#[derive(Debug, Clone)]
pub struct Preprocessed {
    pub text: String,
    pub map: PreprocessMap,
    /// The `#version` number; 110 where none is declared.
    pub version: u32,
    pub warnings: Vec<PpProblem>,
    /// Names the file's version leaves free that GLSL 4.40 reserves, and how
    /// the text spells them: (in the text, as the student wrote it).
    pub renamed: Vec<(String, String)>,
}

/// `text` with each backslash-newline removed, so that a name or number split
/// by one is whole again (C's second translation phase, which Mesa applies in
/// every GLSL version). The text keeps its length and every line after a
/// joined one its place: the line breaks a joined line swallowed follow its
/// end, after as many spaces as the backslashes took.
pub fn join_line_continuations(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains('\\') {
        return text.into();
    }
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    // What the current logical line owes at its end: spaces, then breaks.
    let (mut spaces, mut breaks) = (0usize, Vec::new());
    let mut i = 0;
    while i < bytes.len() {
        let n = match bytes.get(i..i + 3) {
            Some([b'\\', b'\n', ..]) => 2,
            Some([b'\\', b'\r', b'\n']) => 3,
            _ if bytes.get(i..) == Some(b"\\\n") => 2,
            _ => 0,
        };
        if n > 0 {
            spaces += 1;
            breaks.extend_from_slice(&bytes[i + 1..i + n]);
            i += n;
            continue;
        }
        if bytes[i] == b'\n' || (bytes[i] == b'\r' && bytes.get(i + 1) == Some(&b'\n')) {
            out.extend(std::iter::repeat_n(b' ', spaces));
            let end = if bytes[i] == b'\r' { i + 2 } else { i + 1 };
            out.extend_from_slice(&bytes[i..end]);
            out.append(&mut breaks);
            spaces = 0;
            i = end;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    out.extend(std::iter::repeat_n(b' ', spaces));
    out.append(&mut breaks);
    // Only ASCII bytes moved.
    String::from_utf8(out).map_or_else(|_| text.into(), Into::into)
}

/// Preprocesses one stage. `Err` holds every error found (and the warnings).
pub fn preprocess(text: &str) -> Result<Preprocessed, Vec<PpProblem>> {
    let joined = join_line_continuations(text);
    let text: &str = &joined;
    let lexed = lex(text);
    let mut pp = Pp::new(text, &lexed.tokens);
    if let Some(at) = lexed.unterminated_comment {
        pp.error(at..at + 2, "unterminated block comment: `/*` without `*/`");
    }
    pp.blanks.extend(lexed.comments.iter().cloned());
    pp.run();
    if pp.problems.iter().any(|p| !p.warning) {
        return Err(pp.problems);
    }
    let (out, map) = pp.output();
    Ok(Preprocessed {
        text: out,
        map,
        version: pp.version,
        warnings: pp.problems,
        renamed: pp.renamed.into_iter().map(|(w, n)| (n, w)).collect(),
    })
}

/// A macro predefined with a value that depends on where it is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Builtin {
    Line,
    File,
    Version,
}

#[derive(Debug)]
struct Macro {
    /// `Some`: function-like, with these parameters.
    params: Option<Vec<String>>,
    body: Vec<XTok>,
    /// The macro's name on its `#define` line; empty for predefined macros.
    defined: Range<usize>,
    builtin: Option<Builtin>,
}

impl Macro {
    fn predefined(&self) -> bool {
        self.defined.is_empty()
    }

    fn same_definition(&self, other: &Macro) -> bool {
        self.params == other.params
            && self.body.len() == other.body.len()
            && self
                .body
                .iter()
                .zip(&other.body)
                .enumerate()
                .all(|(k, (a, b))| a.text == b.text && (k == 0 || a.space_before == b.space_before))
    }
}

/// A token during expansion: its text, and the macros it may no longer
/// expand (C's hide set, so `#define x x + 1` stops).
#[derive(Debug, Clone)]
struct XTok {
    kind: PpKind,
    text: Rc<str>,
    space_before: bool,
    hide: Rc<Vec<Rc<str>>>,
}

impl XTok {
    fn is(&self, text: &str) -> bool {
        &*self.text == text
    }

    fn number(value: impl ToString) -> XTok {
        XTok {
            kind: PpKind::Number,
            text: value.to_string().into(),
            space_before: true,
            hide: Rc::default(),
        }
    }
}

/// An open `#if`.
struct Cond {
    /// The `#if` line, for an unterminated one.
    opened: Range<usize>,
    parent_active: bool,
    /// A branch was taken (or, under an inactive parent, none may be).
    taken: bool,
    active: bool,
    seen_else: bool,
}

/// Where a macro call reads its arguments from the source.
struct Cursor {
    /// The next source token.
    pos: usize,
    /// The end of the last source token consumed.
    consumed_end: usize,
}

struct Pp<'a> {
    text: &'a str,
    toks: &'a [PpToken],
    macros: HashMap<Rc<str>, Rc<Macro>>,
    conds: Vec<Cond>,
    blanks: Vec<Range<usize>>,
    /// (use, expanded text, what it expands).
    expansions: Vec<(Range<usize>, String, Expansion)>,
    problems: Vec<PpProblem>,
    version: u32,
    /// A token has been read that `#version` may not follow.
    seen_token: bool,
    line_starts: Vec<usize>,
    /// `#line`: the number a line reports minus its physical number.
    line_delta: i64,
    budget: usize,
    /// `words`: a reserved-later word -> its spelling in the text.
    renamed: Vec<(String, String)>,
    /// Where the text respells such a word outside expansions.
    respelled: Vec<(Range<usize>, String)>,
}

impl<'a> Pp<'a> {
    fn new(text: &'a str, toks: &'a [PpToken]) -> Pp<'a> {
        let mut pp = Pp {
            text,
            toks,
            macros: HashMap::new(),
            conds: Vec::new(),
            blanks: Vec::new(),
            expansions: Vec::new(),
            problems: Vec::new(),
            version: 110,
            seen_token: false,
            line_starts: std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
            line_delta: 0,
            budget: MAX_EXPANDED_TOKENS,
            renamed: Vec::new(),
            respelled: Vec::new(),
        };
        for (name, builtin) in [
            ("__LINE__", Builtin::Line),
            ("__FILE__", Builtin::File),
            ("__VERSION__", Builtin::Version),
        ] {
            pp.predefine(name, Vec::new(), Some(builtin));
        }
        for name in EXTENSION_MACROS {
            pp.predefine(name, vec![XTok::number(1)], None);
        }
        pp
    }

    fn predefine(&mut self, name: &str, body: Vec<XTok>, builtin: Option<Builtin>) {
        let m = Macro {
            params: None,
            body,
            defined: 0..0,
            builtin,
        };
        self.macros.insert(name.into(), Rc::new(m));
    }

    fn s(&self, k: usize) -> &'a str {
        &self.text[self.toks[k].span.clone()]
    }

    fn error(&mut self, span: Range<usize>, message: impl Into<String>) {
        self.problems.push(PpProblem {
            message: message.into(),
            span,
            warning: false,
            related: None,
        });
    }

    fn warn(&mut self, span: Range<usize>, message: impl Into<String>) {
        self.problems.push(PpProblem {
            message: message.into(),
            span,
            warning: true,
            related: None,
        });
    }

    fn active(&self) -> bool {
        self.conds.last().is_none_or(|c| c.active)
    }

    fn line_of(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= offset).max(1)
    }

    fn xtok(&self, k: usize) -> XTok {
        XTok {
            kind: self.toks[k].kind,
            text: self.s(k).into(),
            space_before: self.toks[k].space_before,
            hide: Rc::default(),
        }
    }

    /// The index of the newline that ends the line starting at `k` (or the end).
    fn line_end(&self, k: usize) -> usize {
        (k..self.toks.len())
            .find(|&j| self.toks[j].kind == PpKind::Newline)
            .unwrap_or(self.toks.len())
    }

    fn run(&mut self) {
        let mut k = 0;
        while k < self.toks.len() {
            if self.toks[k].kind == PpKind::Newline {
                k += 1;
                continue;
            }
            let end = self.line_end(k);
            if self.s(k) == "#" {
                self.directive(k, end);
                k = end + 1;
            } else if !self.active() {
                self.blanks
                    .push(self.toks[k].span.start..self.toks[end - 1].span.end);
                k = end + 1;
            } else {
                self.seen_token = true;
                k = self.text_line(k);
            }
        }
        for c in std::mem::take(&mut self.conds) {
            self.error(c.opened, "this `#if` has no `#endif`");
        }
    }

    /// Expands the macros of one line of code; returns the index after it
    /// (after the last line an argument list ran to).
    fn text_line(&mut self, mut k: usize) -> usize {
        while k < self.toks.len() && self.toks[k].kind != PpKind::Newline {
            let word = self.s(k);
            k = match self.macros.get(word).cloned() {
                Some(m) if self.toks[k].kind == PpKind::Ident => self.expand_use(k, &m),
                _ if self.toks[k].kind == PpKind::Ident
                    && words::is_free_in(word, self.version)
                    && !(word == "layout" && self.next_is(k, "(")) =>
                {
                    let name = self.spelling(word);
                    let used = self.toks[k].span.clone();
                    self.respelled.push((used, name));
                    k + 1
                }
                _ => k + 1,
            };
        }
        k + 1
    }

    /// Expands the use of `m` at source token `k`; returns the next source token.
    fn expand_use(&mut self, k: usize, m: &Macro) -> usize {
        let name = self.s(k);
        let mut cursor = Cursor {
            pos: k + 1,
            consumed_end: self.toks[k].span.end,
        };
        let seed = VecDeque::from([self.xtok(k)]);
        let line = self.line_of(self.toks[k].span.start) as i64 + self.line_delta;
        match self.expand(seed, Some(&mut cursor), 0, line) {
            // A function-like macro's name without arguments is just a name.
            Ok(out) if cursor.pos == k + 1 && out.len() == 1 && out[0].is(name) => k + 1,
            Ok(out) => {
                let used = self.toks[k].span.start..cursor.consumed_end;
                let mut text = String::with_capacity(out.len() * 4 + 2);
                for t in &out {
                    text.push(' ');
                    if t.kind == PpKind::Ident && words::is_free_in(&t.text, self.version) {
                        let name = self.spelling(&t.text);
                        text.push_str(&name);
                    } else {
                        text.push_str(&t.text);
                    }
                }
                text.push(' ');
                // Lines an argument list spans stay lines.
                text.extend(self.text[used.clone()].matches('\n'));
                let info = Expansion {
                    name: name.to_string(),
                    used: used.clone(),
                    defined: m.defined.clone(),
                    expanded: text.trim().to_string(),
                };
                self.expansions.push((used, text, info));
                cursor.pos
            }
            Err(message) => {
                let span = self.toks[k].span.start..cursor.consumed_end;
                self.error(span, message);
                cursor.pos.max(k + 1)
            }
        }
    }

    /// Whether the token after `k` is `text`.
    fn next_is(&self, k: usize, text: &str) -> bool {
        self.toks
            .get(k + 1)
            .is_some_and(|t| &self.text[t.span.clone()] == text)
    }

    /// How a word GLSL 4.40 reserves is spelled where the file's version
    /// leaves it a name.
    fn spelling(&mut self, word: &str) -> String {
        if let Some((_, n)) = self.renamed.iter().find(|(w, _)| *w == word) {
            return n.clone();
        }
        let (text, toks) = (self.text, self.toks);
        let taken = |n: &str| toks.iter().any(|t| &text[t.span.clone()] == n);
        let name = words::fresh(word, &taken);
        self.renamed.push((word.to_string(), name.clone()));
        name
    }

    /// The next source token for an argument list: lines may end inside one,
    /// but a directive may not start there.
    fn next_source(&self, cursor: &mut Cursor, consume: bool) -> Option<XTok> {
        let mut pos = cursor.pos;
        while pos < self.toks.len() && self.toks[pos].kind == PpKind::Newline {
            if self.next_is(pos, "#") {
                return None;
            }
            pos += 1;
        }
        if pos >= self.toks.len() {
            return None;
        }
        let t = self.xtok(pos);
        if consume {
            cursor.pos = pos + 1;
            cursor.consumed_end = self.toks[pos].span.end;
        }
        Some(t)
    }

    fn spend(&mut self, n: usize, name: &str) -> Result<(), String> {
        match self.budget.checked_sub(n) {
            Some(left) => {
                self.budget = left;
                Ok(())
            }
            None => Err(format!(
                "the expansion of `{name}` grows past {MAX_EXPANDED_TOKENS} tokens; a macro that uses another twice at each level grows exponentially"
            )),
        }
    }

    /// Expands `pending` until nothing in it is a macro left to expand; a
    /// function-like macro at its end takes its arguments from the source
    /// through `cursor`, where there is one. `line` is what `__LINE__` reads.
    fn expand(
        &mut self,
        mut pending: VecDeque<XTok>,
        mut cursor: Option<&mut Cursor>,
        depth: usize,
        line: i64,
    ) -> Result<Vec<XTok>, String> {
        let mut out = Vec::new();
        while let Some(mut t) = pending.pop_front() {
            let m = match self.macros.get(&*t.text) {
                Some(m) if t.kind == PpKind::Ident && !t.hide.contains(&t.text) => m.clone(),
                _ => {
                    // Only an argument's expansion (depth > 0) is scanned
                    // again; elsewhere the set would only hold memory.
                    if depth == 0 {
                        t.hide = Rc::default();
                    }
                    out.push(t);
                    continue;
                }
            };
            if let Some(builtin) = m.builtin {
                let mut n = XTok::number(match builtin {
                    Builtin::Line => line,
                    Builtin::File => 0,
                    Builtin::Version => self.version as i64,
                });
                n.space_before = t.space_before;
                out.push(n);
                continue;
            }
            let mut hide = (*t.hide).clone();
            hide.push(t.text.clone());
            let hide = Rc::new(hide);
            let body = match &m.params {
                None => substitute(&m, &[], &[], &hide),
                Some(params) => {
                    let paren = match pending.front() {
                        Some(p) => p.is("("),
                        None => cursor
                            .as_deref_mut()
                            .and_then(|c| self.next_source(c, false))
                            .is_some_and(|p| p.is("(")),
                    };
                    if !paren {
                        out.push(t);
                        continue;
                    }
                    if depth >= MAX_NESTED_CALLS {
                        return Err(format!(
                            "macro calls are nested more than {MAX_NESTED_CALLS} deep in the arguments of `{}`",
                            t.text
                        ));
                    }
                    let args = self.arguments(&t.text, &mut pending, cursor.as_deref_mut())?;
                    let arity_ok = args.len() == params.len()
                        || (params.is_empty() && args.len() == 1 && args[0].is_empty());
                    if !arity_ok {
                        return Err(format!(
                            "macro `{}` takes {} argument{} but is given {}",
                            t.text,
                            params.len(),
                            if params.len() == 1 { "" } else { "s" },
                            args.len()
                        ));
                    }
                    let mut expanded = Vec::with_capacity(args.len());
                    for a in &args {
                        expanded.push(self.expand(
                            a.iter().cloned().collect(),
                            None,
                            depth + 1,
                            line,
                        )?);
                    }
                    substitute(&m, &args, &expanded, &hide)
                }
            };
            self.spend(body.len() + 1, &t.text)?;
            let mut body = body;
            if let Some(first) = body.first_mut() {
                first.space_before = t.space_before;
            }
            for b in body.into_iter().rev() {
                pending.push_front(b);
            }
        }
        Ok(out)
    }

    /// The arguments of a call whose `(` is next, split at top-level commas.
    fn arguments(
        &mut self,
        name: &str,
        pending: &mut VecDeque<XTok>,
        mut cursor: Option<&mut Cursor>,
    ) -> Result<Vec<Vec<XTok>>, String> {
        let mut next = |pp: &Pp| {
            pending
                .pop_front()
                .or_else(|| cursor.as_deref_mut().and_then(|c| pp.next_source(c, true)))
        };
        next(self);
        let mut args = vec![Vec::new()];
        let mut nesting = 0usize;
        loop {
            let Some(t) = next(self) else {
                return Err(format!("the call of macro `{name}` has no closing `)`"));
            };
            match &*t.text {
                "(" => nesting += 1,
                ")" if nesting == 0 => break,
                ")" => nesting -= 1,
                "," if nesting == 0 => {
                    args.push(Vec::new());
                    continue;
                }
                _ => {}
            }
            self.spend(1, name)?;
            if let Some(a) = args.last_mut() {
                a.push(t);
            }
        }
        Ok(args)
    }

    fn output(&self) -> (String, PreprocessMap) {
        let mut bytes = self.text.as_bytes().to_vec();
        for r in &self.blanks {
            for b in bytes.get_mut(r.clone()).unwrap_or_default() {
                if *b != b'\n' {
                    *b = b' ';
                }
            }
        }
        // Blanks cover whole characters, so the text stays UTF-8.
        let blanked = String::from_utf8(bytes)
            .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
        // Expansions and respelled words, in text order.
        let mut edits: Vec<(&Range<usize>, &str, Option<&Expansion>)> = self
            .expansions
            .iter()
            .map(|(r, t, e)| (r, t.as_str(), Some(e)))
            .chain(self.respelled.iter().map(|(r, t)| (r, t.as_str(), None)))
            .collect();
        edits.sort_by_key(|e| e.0.start);
        let mut out = String::with_capacity(blanked.len());
        let mut map = PreprocessMap::new(self.text.len());
        let mut at = 0;
        for (used, text, info) in edits {
            if used.start < at || used.end > blanked.len() {
                continue;
            }
            map.copied(out.len(), at..used.start);
            out.push_str(&blanked[at..used.start]);
            match info {
                Some(e) => map.expanded(out.len(), e.clone()),
                None => map.replaced(out.len(), used.clone()),
            }
            out.push_str(text);
            at = used.end;
        }
        map.copied(out.len(), at..blanked.len());
        out.push_str(&blanked[at..]);
        (out, map)
    }
}

/// A macro's body with its parameters replaced: by the argument as written
/// next to `##`, by the expanded argument elsewhere; `a ## b` pasted into one
/// token. Every token gets `hide`.
fn substitute(
    m: &Macro,
    args: &[Vec<XTok>],
    expanded: &[Vec<XTok>],
    hide: &Rc<Vec<Rc<str>>>,
) -> Vec<XTok> {
    let params = m.params.as_deref().unwrap_or(&[]);
    let mut out: Vec<XTok> = Vec::with_capacity(m.body.len());
    let mut paste_next = false;
    for (j, bt) in m.body.iter().enumerate() {
        if bt.is("##") {
            paste_next = !out.is_empty();
            continue;
        }
        let pasted = paste_next || m.body.get(j + 1).is_some_and(|n| n.is("##"));
        let param = (bt.kind == PpKind::Ident)
            .then(|| params.iter().position(|p| *p == *bt.text))
            .flatten();
        let mut toks = match param {
            Some(p) if pasted => args.get(p).cloned().unwrap_or_default(),
            Some(p) => expanded.get(p).cloned().unwrap_or_default(),
            None => vec![bt.clone()],
        };
        if let Some(first) = toks.first_mut() {
            first.space_before = bt.space_before;
        }
        let mut toks = toks.into_iter();
        if std::mem::take(&mut paste_next) {
            if let (Some(last), Some(first)) = (out.last_mut(), toks.next()) {
                let text: Rc<str> = format!("{}{}", last.text, first.text).into();
                last.kind = kind_of(&text);
                last.text = text;
            }
        }
        out.extend(toks);
    }
    for t in &mut out {
        // A body's own tokens share the call's set; only an argument's
        // tokens, which bring sets of their own, need the union.
        if t.hide.is_empty() {
            t.hide = hide.clone();
            continue;
        }
        let mut h = (*t.hide).clone();
        for name in hide.iter() {
            if !h.contains(name) {
                h.push(name.clone());
            }
        }
        t.hide = Rc::new(h);
    }
    out
}

mod directives;

#[cfg(test)]
mod tests;
