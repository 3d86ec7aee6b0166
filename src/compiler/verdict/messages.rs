//! The compilers' messages placed on the student's files: glslang's on the
//! original text (a link message on the declarations it names), naga's and
//! glslang's on the adapted text mapped back through the adapter's source map.

use super::{PositionMap, StageJob};
use crate::compiler::diagnostic::{line_column, line_span, Diagnostic, Label, Origin, Severity};
use crate::compiler::glslang::GlslangMessage;
use crate::compiler::naga_path::NagaError;
use crate::compiler::{ShaderSource, Stage};

/// The original text of a source, for placing diagnostics.
pub fn original_text(src: &ShaderSource) -> String {
    String::from_utf8_lossy(&src.bytes).into_owned()
}

/// glslang's messages on the original files -> diagnostics there. A message
/// without a file (a link error) goes on the first file, with the place of the
/// name it mentions in each file when that can be found.
pub fn original_messages(messages: &[GlslangMessage], stages: &[&ShaderSource]) -> Vec<Diagnostic> {
    let texts: Vec<String> = stages.iter().map(|s| original_text(s)).collect();
    // Where the adapter's parser stopped in each stage, read on the first
    // syntax error: glslang names a syntax error's line only.
    let mut stops: Vec<Option<Vec<std::ops::Range<usize>>>> = vec![None; stages.len()];
    let mut out = Vec::new();
    for m in messages {
        // In `-l` mode glslang calls the vertex stage "unknown stage".
        let message = m
            .message
            .replace("unknown stage stage", "vertex stage")
            .replace("unknown stage", "vertex");
        let named_stage = m.stage.or_else(|| {
            let v = message.contains("vertex");
            let f = message.contains("fragment");
            match (v, f) {
                (true, false) => Some(Stage::Vertex),
                (false, true) => Some(Stage::Fragment),
                _ => None,
            }
        });
        let m = &GlslangMessage {
            message,
            stage: named_stage,
            ..m.clone()
        };
        let index = m
            .stage
            .and_then(|st| stages.iter().position(|s| s.stage == st))
            .unwrap_or(0);
        let Some(src) = stages.get(index) else {
            continue;
        };
        let text = &texts[index];
        let mut d = Diagnostic::new(m.severity, Origin::Glslang, &src.path, &m.message);
        match m.line {
            Some(line) => {
                // glslang read the preprocessed text: a token it names that
                // the line does not spell came from a macro used there.
                match expansion_on_line(text, line, m.token.as_deref()) {
                    Some((span, note)) => {
                        d = d.at(span, text);
                        d.notes.push(note);
                    }
                    None => {
                        let stop = m
                            .message
                            .contains("syntax error")
                            .then(|| {
                                let places = stops[index].get_or_insert_with(|| syntax_stops(src));
                                places
                                    .iter()
                                    .find(|p| line_column(text, p.start).0 == line)
                                    .cloned()
                            })
                            .flatten();
                        if let Some(span) =
                            stop.or_else(|| token_span(text, line, m.token.as_deref()))
                        {
                            d = d.at(span, text);
                        }
                    }
                }
                // A redefinition: the first declaration is the other place.
                if let Some(name) = redefined(&m.message) {
                    let first = declaration_span(text, name).filter(|f| Some(f) != d.span.as_ref());
                    if let Some(first) = first {
                        d = d.with_label(Label {
                            file: src.path.clone(),
                            span: first,
                            message: format!("`{name}` is declared here first"),
                        });
                    }
                }
            }
            None => {
                // `Types must match: ... " float k" ... " int k"`: point at `k`.
                if let Some(name) = linked_name(&m.message) {
                    let places: Vec<(usize, std::ops::Range<usize>)> = texts
                        .iter()
                        .enumerate()
                        .filter_map(|(i, t)| declaration_span(t, &name).map(|s| (i, s)))
                        .collect();
                    let primary = places
                        .iter()
                        .find(|(i, _)| stages[*i].stage == Stage::Fragment)
                        .or(places.first());
                    if let Some((i, span)) = primary.cloned() {
                        d = Diagnostic::new(m.severity, Origin::Link, &stages[i].path, &m.message)
                            .at(span, &texts[i]);
                        for (j, s) in places.iter().filter(|(j, _)| *j != i) {
                            d = d.with_label(Label {
                                file: stages[*j].path.clone(),
                                span: s.clone(),
                                message: format!("`{name}` is declared here too"),
                            });
                        }
                    }
                }
            }
        }
        out.push(d);
    }
    out
}

/// glslang's words for a type of the adapted text, without what the adapter
/// added (`layout( location=0) smooth out highp 4-component vector of float`
/// is `out 4-component vector of float` in the student's file).
fn without_adapted_qualifiers(message: &str) -> String {
    let mut out = message.to_string();
    while let Some(start) = out.find("layout(") {
        let Some(len) = out[start..].find(") ") else {
            break;
        };
        out.replace_range(start..start + len + 2, "");
    }
    for q in ["smooth ", "highp ", "mediump ", "lowp "] {
        out = out.replace(q, "");
    }
    out
}

/// glslang's placeless messages that a placed error says better: "Missing
/// entry point" follows from a syntax error that hid `main`, "No function
/// definition (body) found" (with a mangled name) from one that hid a
/// function defined after it, and "Recursion detected" (with internal
/// names) from the recursion the adapter names on its line.
const FOLLOW_ON: [&str; 3] = [
    "Missing entry point",
    "Recursion detected",
    "No function definition (body) found",
];

/// A failed verdict's diagnostics as a person reads them: errors before
/// warnings; a placeless follow-on message ([`FOLLOW_ON`]) dropped where
/// another error has a place; a note on what to do where the compiler's
/// words do not say it.
pub fn explained(found: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let placed_error = found.iter().any(|d| d.is_error() && d.line.is_some());
    let follow_on = |d: &Diagnostic| FOLLOW_ON.iter().any(|m| d.message.contains(m));
    let (mut errors, warnings): (Vec<Diagnostic>, Vec<Diagnostic>) = found
        .into_iter()
        .filter(|d| !(placed_error && d.line.is_none() && follow_on(d)))
        .partition(Diagnostic::is_error);
    for d in &mut errors {
        if let Some(note) = advice(&d.message) {
            if !d.notes.contains(&note) {
                d.notes.push(note);
            }
        }
    }
    errors.extend(warnings);
    errors
}

/// The name of glslang's `'NAME': redefinition`.
fn redefined(message: &str) -> Option<&str> {
    Some(message.strip_prefix('\'')?.split_once("': redefinition")?.0)
}

/// What to do about a compiler message whose words do not say it.
fn advice(message: &str) -> Option<String> {
    if message.contains("'location'") && message.contains("not supported for this version") {
        return Some(
            "GLSL 1.50 assigns locations by name: leave `layout(location = N)` out, or enable it with `#extension GL_ARB_explicit_attrib_location : enable` after `#version`".into(),
        );
    }
    let name = redefined(message)?;
    crate::interface::vertex_input(name).map(|v| {
        format!(
            "`{name}` is the framework's vertex input `in {} {name}`; a vertex shader's inputs and outputs share one name space, so give the output another name (the same in the fragment shader)",
            v.ty
        )
    })
}

/// Where `token`, which `line` of `text` does not spell, came from a macro
/// used on that line: the use's span and the note naming the macro.
fn expansion_on_line(
    text: &str,
    line: usize,
    token: Option<&str>,
) -> Option<(std::ops::Range<usize>, String)> {
    let token = token.filter(|t| !t.is_empty())?;
    let span = line_span(text, line)?;
    if find_word(&text[span.clone()], token).is_some() {
        return None;
    }
    let pre = crate::compiler::preprocess::preprocess(text).ok()?;
    let e = pre
        .map
        .expansions()
        .iter()
        .find(|e| span.contains(&e.used.start) && find_word(&e.expanded, token).is_some())?;
    Some((
        e.used.clone(),
        crate::compiler::adapt::expansion_note(e, text),
    ))
}

/// The span of `token` on 1-based `line` of `text`, else the line's text
/// without its indentation.
fn token_span(text: &str, line: usize, token: Option<&str>) -> Option<std::ops::Range<usize>> {
    let span = line_span(text, line).or_else(|| {
        // glslang reports errors at the end of input on the line after the last.
        let last = text.lines().count().max(1);
        line_span(text, last)
    })?;
    let line_text = &text[span.clone()];
    if let Some(tok) = token.filter(|t| !t.is_empty()) {
        if let Some(i) = find_word(line_text, tok) {
            return Some(span.start + i..span.start + i + tok.len());
        }
    }
    let indent = line_text.len() - line_text.trim_start().len();
    Some(span.start + indent..span.end)
}

/// Where the adapter's parser stopped in `src`'s bodies that do not parse,
/// in its bytes: the token a syntax error is at (read as a generic file, so
/// that any version's file is read).
fn syntax_stops(src: &ShaderSource) -> Vec<std::ops::Range<usize>> {
    crate::compiler::adapt::read_syntax(src, true).map_or(Vec::new(), |r| r.places)
}

/// The first occurrence of `word` in `text` not inside a longer identifier.
fn find_word(text: &str, word: &str) -> Option<usize> {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut from = 0;
    while let Some(i) = text[from..].find(word).map(|i| i + from) {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        let word_is_ident = word.chars().all(is_ident);
        if !word_is_ident || (!before.is_some_and(is_ident) && !after.is_some_and(is_ident)) {
            return Some(i);
        }
        from = i + word.len().max(1);
    }
    None
}

/// The name a glslang link message is about: the last word of its first
/// quoted declaration (`" float k"` -> `k`).
fn linked_name(message: &str) -> Option<String> {
    let start = message.find('"')? + 1;
    let end = message[start..].find('"')? + start;
    let decl = message[start..end].trim();
    let name = decl.rsplit(' ').next()?;
    let name = name.split('[').next()?;
    (!name.is_empty()).then(|| name.to_string())
}

/// Where `name` is declared at file scope (a line that starts with a storage
/// qualifier and names it).
fn declaration_span(text: &str, name: &str) -> Option<std::ops::Range<usize>> {
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        let qualified = [
            "uniform",
            "in ",
            "out ",
            "varying",
            "attribute",
            "flat",
            "smooth",
            "noperspective",
            "centroid",
        ]
        .iter()
        .any(|q| t.starts_with(q));
        if qualified {
            if let Some(i) = find_word(line, name) {
                return Some(start + i..start + i + name.len());
            }
        }
        start += line.len();
    }
    None
}

/// Adapted byte range -> original byte range.
fn map_span(map: &dyn PositionMap, span: std::ops::Range<usize>) -> std::ops::Range<usize> {
    let start = map.to_original(span.start);
    let end = if span.end > span.start {
        map.to_original(span.end - 1) + 1
    } else {
        start
    };
    start..end.max(start)
}

/// naga's error on a stage -> a diagnostic on the student's file.
pub(super) fn naga_diagnostic(
    err: &NagaError,
    job: &StageJob,
    severity: Severity,
) -> Vec<Diagnostic> {
    let text = original_text(job.original);
    let file = &job.original.path;
    let place = |d: Diagnostic, span: &Option<std::ops::Range<usize>>| match span {
        Some(s) => {
            let mut d = d.at(map_span(job.map, s.clone()), &text);
            d.notes.extend(job.map.expansion_note(s.start, &text));
            d
        }
        None => d,
    };
    match err {
        NagaError::Parse(messages) => messages
            .iter()
            .map(|m| {
                place(
                    Diagnostic::new(severity, Origin::Naga, file, &m.message),
                    &m.span,
                )
            })
            .collect(),
        NagaError::Invalid(m) => {
            let mut d = place(
                Diagnostic::new(
                    severity,
                    Origin::Naga,
                    file,
                    format!("naga's validator: {}", m.message),
                ),
                &m.span,
            );
            d.notes.extend(m.notes.iter().cloned());
            vec![d]
        }
        NagaError::Write(_) | NagaError::Panicked(_) => {
            vec![Diagnostic::new(
                severity,
                Origin::Naga,
                file,
                err.to_string(),
            )]
        }
    }
}

/// glslang's messages on the adapted text -> diagnostics on the student's files.
pub(super) fn adapted_messages(messages: &[GlslangMessage], jobs: &[StageJob]) -> Vec<Diagnostic> {
    messages
        .iter()
        .filter(|m| m.severity == Severity::Error)
        .filter_map(|m| {
            let job = jobs
                .iter()
                .find(|j| Some(j.original.stage) == m.stage)
                .or(jobs.first())?;
            let text = original_text(job.original);
            let message = without_adapted_qualifiers(&m.message);
            let mut d = Diagnostic::error(Origin::Glslang, &job.original.path, message);
            if let Some(line) = m.line {
                let line = job.map.line_to_original(line);
                if let Some(span) = token_span(&text, line, m.token.as_deref()) {
                    d = d.at(span, &text);
                }
            }
            Some(d)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glslangs_types_lose_the_adapters_qualifiers() {
        assert_eq!(
            without_adapted_qualifiers("'assign': cannot convert from ' const float' to 'layout( location=0) smooth out highp 4-component vector of float'"),
            "'assign': cannot convert from ' const float' to 'out 4-component vector of float'"
        );
    }

    #[test]
    fn words_are_found_whole() {
        assert_eq!(find_word("kk k", "k"), Some(3));
        assert_eq!(find_word("a_k k_", "k"), None);
        assert_eq!(
            linked_name("Types must match: stage: \" float k\" x"),
            Some("k".into())
        );
    }
}
