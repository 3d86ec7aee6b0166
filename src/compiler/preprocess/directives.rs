//! One directive line: `#if` and its branches decide what is active,
//! `#define`/`#undef` change the macros, `#version`, `#extension` and
//! `#pragma` stay in the text, `#line` and `#error` take effect, and every
//! other line is blanked.

use std::collections::VecDeque;
use std::ops::Range;
use std::rc::Rc;

use super::expr::{self, ExprToken};
use super::lexer::PpKind;
use super::{Cond, Macro, Pp, PpProblem, XTok};

impl<'a> Pp<'a> {
    /// The directive whose `#` is token `hash`; `end` is its newline.
    pub(super) fn directive(&mut self, hash: usize, end: usize) {
        let span = self.toks[hash].span.start..self.toks[end - 1].span.end;
        let name =
            (hash + 1 < end && self.toks[hash + 1].kind == PpKind::Ident).then(|| self.s(hash + 1));
        let args = (hash + 2).min(end)..end;
        let active = self.active();
        let mut keep = false;
        if let Some(word @ ("else" | "endif")) = name.filter(|_| !args.is_empty()) {
            self.error(
                span.clone(),
                format!("`#{word}` takes nothing after it (a comment may follow)"),
            );
        }
        match name {
            Some("if" | "ifdef" | "ifndef") => self.open_if(name.unwrap_or("if"), args, &span),
            Some("elif") => self.elif(args, &span),
            Some("else") => self.else_(&span),
            Some("endif") => {
                if self.conds.pop().is_none() {
                    self.error(span.clone(), "`#endif` without `#if`");
                }
            }
            _ if !active => {}
            None if hash + 1 == end => {} // the null directive
            None => self.error(span.clone(), "`#` must be followed by a directive name"),
            Some("version") => keep = self.version(args, &span),
            Some("define") => self.define(args, &span),
            Some("undef") => self.undef(args, &span),
            Some("error") => {
                let message = match (args.start < end).then(|| self.toks[args.start].span.start) {
                    Some(from) => self.text[from..span.end].trim().to_string(),
                    None => String::new(),
                };
                self.error(span.clone(), format!("#error {message}"));
            }
            Some("line") => self.line(args, &span),
            Some("extension" | "pragma") => keep = true,
            Some(other) => {
                self.error(
                    span.clone(),
                    format!("unknown preprocessor directive `#{other}`"),
                );
            }
        }
        if active && name != Some("version") {
            self.seen_token = true;
        }
        if !keep {
            self.blanks.push(span);
        }
    }

    fn open_if(&mut self, kind: &str, args: Range<usize>, span: &Range<usize>) {
        let parent_active = self.active();
        let value = if !parent_active {
            false
        } else if kind == "if" {
            self.condition(args, span)
        } else {
            match self.one_name(args, kind, span) {
                Some(n) => self.macros.contains_key(n) == (kind == "ifdef"),
                None => false,
            }
        };
        self.conds.push(Cond {
            opened: span.clone(),
            parent_active,
            // Under an inactive parent no branch may be taken.
            taken: value || !parent_active,
            active: value,
            seen_else: false,
        });
    }

    fn elif(&mut self, args: Range<usize>, span: &Range<usize>) {
        let Some(c) = self.conds.last() else {
            return self.error(span.clone(), "`#elif` without `#if`");
        };
        if c.seen_else {
            return self.error(span.clone(), "`#elif` after `#else`");
        }
        // A branch already taken decides: the condition is not even read.
        let value = !c.taken && self.condition(args, span);
        if let Some(c) = self.conds.last_mut() {
            c.active = value;
            c.taken |= value;
        }
    }

    fn else_(&mut self, span: &Range<usize>) {
        match self.conds.last_mut() {
            None => self.error(span.clone(), "`#else` without `#if`"),
            Some(c) if c.seen_else => self.error(span.clone(), "`#else` after `#else`"),
            Some(c) => {
                c.seen_else = true;
                c.active = c.parent_active && !c.taken;
                c.taken = true;
            }
        }
    }

    /// The single name `#ifdef`, `#ifndef` and `#undef` take.
    fn one_name(&mut self, args: Range<usize>, what: &str, span: &Range<usize>) -> Option<&'a str> {
        match args.clone().next() {
            Some(k) if self.toks[k].kind == PpKind::Ident => Some(self.s(k)),
            _ => {
                self.error(span.clone(), format!("`#{what}` needs a macro name"));
                None
            }
        }
    }

    /// `#if`/`#elif`: `defined` read, macros expanded, the integer evaluated.
    /// An error counts as false.
    fn condition(&mut self, args: Range<usize>, span: &Range<usize>) -> bool {
        let toks: Vec<XTok> = args.map(|k| self.xtok(k)).collect();
        let result = self
            .defined(toks)
            .and_then(|t| {
                let line = self.line_of(span.start) as i64 + self.line_delta;
                self.expand(t.into(), None, 0, line)
            })
            // A macro may expand to `defined X`, which Mesa reads too.
            .and_then(|t| self.defined(t))
            .and_then(|t| {
                let e: Vec<ExprToken> = t.iter().map(|t| (t.kind, &*t.text)).collect();
                expr::evaluate(&e)
            });
        match result {
            Ok(v) => v != 0,
            Err(message) => {
                self.error(span.clone(), format!("in `#if`: {message}"));
                false
            }
        }
    }

    /// `defined X` and `defined ( X )` replaced by 1 or 0.
    fn defined(&self, toks: Vec<XTok>) -> Result<Vec<XTok>, String> {
        let mut out = Vec::with_capacity(toks.len());
        let mut it = toks.into_iter().peekable();
        while let Some(t) = it.next() {
            if !(t.kind == PpKind::Ident && t.is("defined")) {
                out.push(t);
                continue;
            }
            let paren = it.peek().is_some_and(|p| p.is("("));
            if paren {
                it.next();
            }
            let name = match it.next() {
                Some(n) if n.kind == PpKind::Ident => n,
                _ => return Err("`defined` needs a macro name".into()),
            };
            if paren && !it.next().is_some_and(|p| p.is(")")) {
                return Err("`defined(` without its `)`".into());
            }
            out.push(XTok::number(self.macros.contains_key(&*name.text) as i32));
        }
        Ok(out)
    }

    /// `#version N [profile]`: only comments and white space may come before
    /// it. The adapter judges the number; here it is what `__VERSION__` reads.
    fn version(&mut self, args: Range<usize>, span: &Range<usize>) -> bool {
        if self.seen_token {
            self.error(
                span.clone(),
                "`#version` must come first: only comments and white space may stand before it",
            );
            return false;
        }
        self.seen_token = true;
        let words: Vec<&str> = args.map(|k| self.s(k)).collect();
        let mut words = words.into_iter();
        if let Some(n) = words.next().and_then(|w| w.parse::<u32>().ok()) {
            self.version = n;
        }
        let profile = words.next();
        if self.version >= 130 {
            // GLSL 1.30, section 4.5.4: defined in both stages.
            self.predefine("GL_FRAGMENT_PRECISION_HIGH", vec![XTok::number(1)], None);
        }
        if self.version >= 150 {
            let name = match profile {
                Some("compatibility") => "GL_compatibility_profile",
                _ => "GL_core_profile",
            };
            self.predefine(name, vec![XTok::number(1)], None);
        }
        true
    }

    fn define(&mut self, args: Range<usize>, span: &Range<usize>) {
        let Some(k) = args
            .clone()
            .next()
            .filter(|&k| self.toks[k].kind == PpKind::Ident)
        else {
            return self.error(span.clone(), "`#define` needs a macro name");
        };
        let name = self.s(k);
        let name_span = self.toks[k].span.clone();
        if name == "defined" {
            return self.error(name_span, "`defined` cannot be a macro name");
        }
        if name.starts_with("GL_") {
            return self.error(
                name_span,
                format!("`{name}`: macro names beginning with `GL_` are reserved"),
            );
        }
        if name.contains("__") {
            self.warn(
                name_span.clone(),
                format!("`{name}`: names containing `__` are reserved"),
            );
        }
        let mut body_start = k + 1;
        let params = if body_start < args.end
            && self.s(body_start) == "("
            && !self.toks[body_start].space_before
        {
            match self.parameters(body_start + 1, args.end) {
                Ok((params, after)) => {
                    body_start = after;
                    Some(params)
                }
                Err(message) => {
                    return self.error(span.clone(), format!("`#define {name}`: {message}"))
                }
            }
        } else {
            None
        };
        let body: Vec<XTok> = (body_start..args.end).map(|j| self.xtok(j)).collect();
        if body.iter().any(|t| t.is("#")) {
            return self.error(
                span.clone(),
                format!("`#define {name}`: `#` (stringification) is not part of GLSL, which has no strings"),
            );
        }
        let new = Macro {
            params,
            body,
            defined: name_span.clone(),
            builtin: None,
        };
        if let Some(old) = self.macros.get(name) {
            if old.predefined() {
                return self.error(
                    name_span,
                    format!("`{name}` is predefined and cannot be redefined"),
                );
            }
            if !old.same_definition(&new) {
                let at = old.defined.clone();
                self.problems.push(PpProblem {
                    message: format!(
                        "macro `{name}` is redefined with a different body; `#undef {name}` first"
                    ),
                    span: name_span,
                    warning: false,
                    related: Some((at, "first defined here".into())),
                });
                return;
            }
        }
        self.macros.insert(name.into(), Rc::new(new));
    }

    /// The parameter names from token `k` (after the `(`); the index after the `)`.
    fn parameters(&self, mut k: usize, end: usize) -> Result<(Vec<String>, usize), String> {
        let mut params: Vec<String> = Vec::new();
        if k < end && self.s(k) == ")" {
            return Ok((params, k + 1));
        }
        loop {
            match (k < end).then(|| (self.toks[k].kind, self.s(k))) {
                Some((PpKind::Ident, p)) if params.iter().any(|q| q == p) => {
                    return Err(format!("the parameter `{p}` is named twice"))
                }
                Some((PpKind::Ident, p)) => params.push(p.to_string()),
                _ => return Err("a parameter name is expected".into()),
            }
            k += 1;
            match (k < end).then(|| self.s(k)) {
                Some(",") => k += 1,
                Some(")") => return Ok((params, k + 1)),
                _ => return Err("`,` or `)` is expected after a parameter".into()),
            }
        }
    }

    fn undef(&mut self, args: Range<usize>, span: &Range<usize>) {
        let Some(name) = self.one_name(args, "undef", span) else {
            return;
        };
        if name.starts_with("GL_") {
            return self.error(
                span.clone(),
                format!("`{name}`: macro names beginning with `GL_` are reserved"),
            );
        }
        match self.macros.get(name) {
            // Mesa's GL compiler keeps them too, with a warning.
            Some(m) if m.predefined() => {
                self.warn(
                    span.clone(),
                    format!("`{name}` is predefined and stays defined"),
                );
            }
            _ => {
                self.macros.remove(name);
            }
        }
    }

    /// `#line N [source]`: the next line is line N.
    fn line(&mut self, args: Range<usize>, span: &Range<usize>) {
        let toks: Vec<XTok> = args.map(|k| self.xtok(k)).collect();
        let line = self.line_of(span.start) as i64 + self.line_delta;
        // Mesa takes numbers only here, not expressions (`#line 40 + 2`).
        let numbers: Option<Vec<i64>> = self
            .expand(VecDeque::from(toks), None, 0, line)
            .ok()
            .and_then(|t| {
                t.iter()
                    .map(|t| {
                        (t.kind == PpKind::Number)
                            .then(|| t.text.parse::<i64>().ok())
                            .flatten()
                    })
                    .collect()
            });
        match numbers.as_deref() {
            Some([n] | [n, _]) => self.line_delta = n - (self.line_of(span.start) as i64 + 1),
            _ => self.error(
                span.clone(),
                "`#line` takes a line number and, optionally, a source string number",
            ),
        }
    }
}
