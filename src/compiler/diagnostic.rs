//! Errors and warnings on the student's own file, line and column.
//!
//! Every stage reports [`Diagnostic`]s whose spans are byte ranges into the file
//! the student wrote (the adapter's source map takes naga's and glslang's
//! positions on the adapted text back there). Out: human text with snippets of
//! the student's file ([`render_human`], codespan-reporting, the renderer naga
//! itself uses) or JSON for tools ([`render_json`]). Refuses nothing: a span past
//! the end of a file, or a file that is not UTF-8, still renders (clamped, lossy).

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Note,
    Warning,
    Error,
}

/// Which part of the toolchain said it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Origin {
    Adapter,
    Naga,
    Glslang,
    SpirvVal,
    Link,
    Io,
}

/// A secondary place in a (possibly other) file, e.g. the other stage's
/// declaration in a link error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Label {
    pub file: PathBuf,
    /// Byte range in that file's original text.
    pub span: Range<usize>,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostic {
    pub severity: Severity,
    pub origin: Origin,
    pub message: String,
    /// The file the primary span is in.
    pub file: PathBuf,
    /// Byte range in the original file; `None` when the place is unknown
    /// (the whole file).
    pub span: Option<Range<usize>>,
    /// 1-based line and column of the span's start, filled from the original text.
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub labels: Vec<Label>,
    pub notes: Vec<String>,
}

impl Diagnostic {
    /// A diagnostic on the whole of `file` (no span yet).
    pub fn new(
        severity: Severity,
        origin: Origin,
        file: impl Into<PathBuf>,
        message: impl Into<String>,
    ) -> Diagnostic {
        Diagnostic {
            severity,
            origin,
            message: message.into(),
            file: file.into(),
            span: None,
            line: None,
            column: None,
            labels: Vec::new(),
            notes: Vec::new(),
        }
    }

    pub fn error(origin: Origin, file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Diagnostic::new(Severity::Error, origin, file, message)
    }

    pub fn warning(origin: Origin, file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Diagnostic::new(Severity::Warning, origin, file, message)
    }

    /// Places the diagnostic at `span` of `original` (the file's text), filling
    /// in line and column.
    pub fn at(mut self, span: Range<usize>, original: &str) -> Self {
        let span = clamp(span, original.len());
        let (line, column) = line_column(original, span.start);
        self.span = Some(span);
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    pub fn with_label(mut self, label: Label) -> Self {
        self.labels.push(label);
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

fn clamp(span: Range<usize>, len: usize) -> Range<usize> {
    let start = span.start.min(len);
    start..span.end.clamp(start, len)
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    (line, text[line_start..offset].chars().count() + 1)
}

/// The byte range of 1-based `line` in `text`, without its line break;
/// `None` past the end.
pub fn line_span(text: &str, line: usize) -> Option<Range<usize>> {
    let mut start = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let trimmed = l.trim_end_matches(['\n', '\r']);
            return Some(start..start + trimmed.len());
        }
        start += l.len();
    }
    None
}

/// The files diagnostics point into, by path as shown to the user.
#[derive(Debug, Default, Clone)]
pub struct SourceTexts {
    texts: HashMap<PathBuf, String>,
}

impl SourceTexts {
    pub fn new() -> SourceTexts {
        SourceTexts::default()
    }

    /// Adds a file's bytes; non-UTF-8 bytes are shown as U+FFFD.
    pub fn add(&mut self, path: &Path, bytes: &[u8]) {
        self.texts.insert(
            path.to_path_buf(),
            String::from_utf8_lossy(bytes).into_owned(),
        );
    }

    pub fn get(&self, path: &Path) -> Option<&str> {
        self.texts.get(path).map(String::as_str)
    }
}

fn severity(s: Severity) -> cs::Severity {
    match s {
        Severity::Note => cs::Severity::Note,
        Severity::Warning => cs::Severity::Warning,
        Severity::Error => cs::Severity::Error,
    }
}

/// Renders diagnostics as plain text with snippets, the way rustc and naga do:
/// `error: message`, `--> file:line:column`, the student's line with a caret.
pub fn render_human(diagnostics: &[Diagnostic], sources: &SourceTexts) -> String {
    let mut files = SimpleFiles::new();
    let mut ids: HashMap<PathBuf, usize> = HashMap::new();
    let mut id_of = |path: &Path, files: &mut SimpleFiles<String, String>| -> usize {
        *ids.entry(path.to_path_buf()).or_insert_with(|| {
            files.add(
                path.display().to_string(),
                sources.get(path).unwrap_or_default().to_string(),
            )
        })
    };
    let config = term::Config::default();
    let mut out = String::new();
    for d in diagnostics {
        let file_id = id_of(&d.file, &mut files);
        let text_len = sources.get(&d.file).map(str::len).unwrap_or(0);
        let mut labels = Vec::new();
        let mut notes = d.notes.clone();
        match &d.span {
            Some(span) => labels.push(cs::Label::primary(file_id, clamp(span.clone(), text_len))),
            None => notes.insert(0, format!("in {}", d.file.display())),
        }
        for l in &d.labels {
            let id = id_of(&l.file, &mut files);
            let len = sources.get(&l.file).map(str::len).unwrap_or(0);
            labels.push(
                cs::Label::secondary(id, clamp(l.span.clone(), len))
                    .with_message(l.message.clone()),
            );
        }
        let diagnostic = cs::Diagnostic::new(severity(d.severity))
            .with_message(format!("{} ({})", d.message, origin_name(d.origin)))
            .with_labels(labels)
            .with_notes(notes);
        match term::emit_into_string(&config, &files, &diagnostic) {
            Ok(text) => out.push_str(&text),
            // Only a file missing from `sources` gets here; say it without a snippet.
            Err(_) => out.push_str(&format!(
                "{:?}: {}: {}\n",
                d.severity,
                d.file.display(),
                d.message
            )),
        }
    }
    out
}

fn origin_name(o: Origin) -> &'static str {
    match o {
        Origin::Adapter => "shadelab",
        Origin::Naga => "naga",
        Origin::Glslang => "glslang",
        Origin::SpirvVal => "spirv-val",
        Origin::Link => "link",
        Origin::Io => "io",
    }
}

/// Renders diagnostics as a JSON array (the fields of [`Diagnostic`]).
pub fn render_json(diagnostics: &[Diagnostic]) -> String {
    serde_json::to_string_pretty(diagnostics).unwrap_or_else(|_| "[]".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_characters_from_one() {
        let text = "ab\ncdé\nfg";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 3), (2, 1));
        assert_eq!(line_column(text, 8), (3, 1));
        assert_eq!(line_column(text, 7), (2, 4));
        assert_eq!(line_span(text, 2), Some(3..7));
        assert_eq!(line_span(text, 4), None);
    }

    #[test]
    fn human_output_shows_the_students_line_with_a_caret() {
        let text = "#version 150\nvoid main() { oops; }\n";
        let mut sources = SourceTexts::new();
        sources.add(Path::new("glsl/fsX.txt"), text.as_bytes());
        let start = text.find("oops").unwrap();
        let d = Diagnostic::error(
            Origin::Glslang,
            "glsl/fsX.txt",
            "'oops': undeclared identifier",
        )
        .at(start..start + 4, text)
        .with_note("declare it first");
        assert_eq!((d.line, d.column), (Some(2), Some(15)));
        let out = render_human(&[d], &sources);
        assert!(
            out.contains("error: 'oops': undeclared identifier (glslang)"),
            "{out}"
        );
        assert!(out.contains("glsl/fsX.txt:2:15"), "{out}");
        assert!(out.contains("void main() { oops; }"), "{out}");
        assert!(out.contains("^^^^"), "{out}");
        assert!(out.contains("declare it first"), "{out}");
    }

    #[test]
    fn out_of_range_spans_and_unknown_files_still_render() {
        let d = Diagnostic::error(Origin::Naga, "a.txt", "boom").at(50..90, "short");
        assert_eq!(d.span, Some(5..5));
        let out = render_human(&[d], &SourceTexts::new());
        assert!(out.contains("boom"), "{out}");
    }

    #[test]
    fn json_round_trips() {
        let d = Diagnostic::warning(Origin::Adapter, "a.txt", "w").at(0..1, "x");
        let json = render_json(std::slice::from_ref(&d));
        let back: Vec<Diagnostic> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, vec![d]);
    }
}
