//! Errors and warnings on the student's own file, line and column.
//!
//! Every stage reports [`Diagnostic`]s whose spans are byte ranges into the file
//! the student wrote (the adapter's source map takes naga's and glslang's
//! positions on the adapted text back there).

use serde::Serialize;
use std::ops::Range;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Note,
    Warning,
    Error,
}

/// Which part of the toolchain said it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Label {
    pub file: PathBuf,
    /// Byte range in that file's original text.
    pub span: Range<usize>,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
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
