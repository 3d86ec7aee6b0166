//! The map from preprocessed text back to the student's bytes.
//!
//! Blanked comments, directives and inactive lines keep their length, so they
//! map byte for byte; a macro's expansion maps onto its use (the name, and the
//! arguments of a function-like macro) and remembers which macro it came from
//! and where that macro was defined.

use std::ops::Range;

/// A macro use, expanded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Expansion {
    pub name: String,
    /// The use in the student's text.
    pub used: Range<usize>,
    /// The `#define` line's macro name in the student's text.
    pub defined: Range<usize>,
    /// What it expanded to, its tokens one space apart.
    pub expanded: String,
}

#[derive(Debug, Clone, PartialEq, Eq)]
struct Segment {
    out_start: usize,
    src_start: usize,
    /// The source bytes it covers; the same as its own length where copied.
    src_len: usize,
    /// `Some(k)`: `expansions[k]`.
    expansion: Option<usize>,
    /// Its bytes map onto the source range clamped to its last byte (new
    /// text: an expansion or a respelled word), not byte for byte.
    clamped: bool,
}

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct PreprocessMap {
    segments: Vec<Segment>,
    expansions: Vec<Expansion>,
    source_len: usize,
}

impl PreprocessMap {
    /// Builds the map while the output is written: call [`copied`](Self::copied)
    /// and [`expanded`](Self::expanded) in output order.
    pub fn new(source_len: usize) -> PreprocessMap {
        PreprocessMap {
            source_len,
            ..PreprocessMap::default()
        }
    }

    pub fn copied(&mut self, out_start: usize, src: Range<usize>) {
        if src.is_empty() {
            return;
        }
        // Adjacent copies merge, so a file without macros is one segment.
        if let Some(last) = self.segments.last_mut() {
            if !last.clamped
                && last.src_start + last.src_len == src.start
                && last.out_start + last.src_len == out_start
            {
                last.src_len += src.len();
                return;
            }
        }
        self.segments.push(Segment {
            out_start,
            src_start: src.start,
            src_len: src.len(),
            expansion: None,
            clamped: false,
        });
    }

    /// New text standing for `src` (a respelled word).
    pub fn replaced(&mut self, out_start: usize, src: Range<usize>) {
        self.segments.push(Segment {
            out_start,
            src_start: src.start,
            src_len: src.len(),
            expansion: None,
            clamped: true,
        });
    }

    pub fn expanded(&mut self, out_start: usize, expansion: Expansion) {
        self.segments.push(Segment {
            out_start,
            src_start: expansion.used.start,
            src_len: expansion.used.len(),
            expansion: Some(self.expansions.len()),
            clamped: true,
        });
        self.expansions.push(expansion);
    }

    fn segment(&self, out: usize) -> Option<&Segment> {
        let idx = self.segments.partition_point(|s| s.out_start <= out);
        idx.checked_sub(1).and_then(|i| self.segments.get(i))
    }

    /// A byte of the preprocessed text -> the student's byte it came from
    /// (inside an expansion: the start of the use).
    pub fn to_source(&self, out: usize) -> usize {
        let Some(seg) = self.segment(out) else {
            return out.min(self.source_len);
        };
        // An expansion is one place, its use's start, whatever part of its
        // text a message is about; a respelled word keeps its columns.
        let delta = match (seg.expansion, seg.clamped) {
            (Some(_), _) => 0,
            (None, true) => (out - seg.out_start).min(seg.src_len.saturating_sub(1)),
            (None, false) => out - seg.out_start,
        };
        (seg.src_start + delta).min(self.source_len)
    }

    /// A range of the preprocessed text -> the student's range.
    pub fn range_to_source(&self, out: Range<usize>) -> Range<usize> {
        let start = self.to_source(out.start);
        let end = if out.end > out.start {
            self.to_source(out.end - 1) + 1
        } else {
            start
        };
        start..end.max(start)
    }

    /// The expansion a byte of the preprocessed text is part of.
    pub fn expansion_at(&self, out: usize) -> Option<&Expansion> {
        self.segment(out)
            .and_then(|s| s.expansion)
            .and_then(|k| self.expansions.get(k))
    }

    pub fn expansions(&self) -> &[Expansion] {
        &self.expansions
    }
}
