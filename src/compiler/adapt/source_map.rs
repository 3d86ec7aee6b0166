//! Edits on the original text, and the map from the adapted text back to it.
//!
//! In: the student's text and a set of [`Edit`]s (replace a byte range with pieces
//! of new text and re-rendered original ranges). Out: the adapted text and a
//! [`SourceMap`] in which every adapted byte maps to an original byte: copied text
//! to itself, inserted text to the place it was inserted for. Refuses edits that
//! overlap without nesting: such an edit is dropped rather than corrupting the text
//! (the rules that create edits never produce them).

use std::ops::Range;
use std::sync::Arc;

use crate::compiler::preprocess::{Expansion, PreprocessMap};

/// One part of an edit's replacement.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// New text; its bytes map onto `anchor` (byte `i` to `anchor.start + i`,
    /// clamped to the anchor's last byte), so a renamed identifier keeps its column.
    Text { text: String, anchor: Range<usize> },
    /// A range of the original, rendered with the edits nested inside it.
    Original(Range<usize>),
}

/// Replace `range` of the original with `pieces`. An empty range inserts.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    pub range: Range<usize>,
    pub pieces: Vec<Piece>,
    /// The edit applies only where the range stands; a piece that copies exactly
    /// this range elsewhere shows the original (e.g. a moved initialiser, or an
    /// argument replaced by a temporary that is also copied into and out of).
    pub local: bool,
}

impl Edit {
    pub fn replace(range: Range<usize>, text: impl Into<String>) -> Edit {
        Edit {
            pieces: vec![Piece::Text {
                text: text.into(),
                anchor: range.clone(),
            }],
            range,
            local: false,
        }
    }

    pub fn insert(at: usize, text: impl Into<String>) -> Edit {
        Edit {
            range: at..at,
            pieces: vec![Piece::Text {
                text: text.into(),
                anchor: at..at,
            }],
            local: false,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Segment {
    adapted_start: usize,
    len: usize,
    /// Copied text: the original offset of its first byte. Inserted text: the
    /// anchor's start.
    original_start: usize,
    /// 0 for copied text (offsets advance together); for inserted text the
    /// anchor's length, which bounds how far the offsets advance.
    anchor_len: usize,
    copied: bool,
}

/// Adapted byte offset -> original byte offset, and the same for lines.
///
/// The edits are made on the preprocessed text; once [`SourceMap::through`]
/// has joined the preprocessor's map, "original" is the student's file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SourceMap {
    segments: Vec<Segment>,
    adapted_line_starts: Vec<usize>,
    original_line_starts: Vec<usize>,
    original_len: usize,
    /// The preprocessed text's length and its map to the student's bytes.
    preprocessed: Option<(usize, Arc<PreprocessMap>)>,
}

fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            text.bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i + 1),
        )
        .collect()
}

impl SourceMap {
    /// Byte offset in the adapted text -> byte offset in the student's original file.
    pub fn to_original(&self, adapted_offset: usize) -> usize {
        let Some(edited) = self.edited_offset(adapted_offset) else {
            return 0;
        };
        match &self.preprocessed {
            Some((len, pp)) => pp.to_source(edited.min(*len)),
            None => edited,
        }
        .min(self.original_len)
    }

    /// An adapted byte -> the byte of the text the edits were made on (the
    /// preprocessed text, once [`SourceMap::through`] has joined its map).
    fn edited_offset(&self, adapted_offset: usize) -> Option<usize> {
        let idx = self
            .segments
            .partition_point(|s| s.adapted_start <= adapted_offset);
        let seg = idx.checked_sub(1).and_then(|i| self.segments.get(i))?;
        let delta = adapted_offset - seg.adapted_start;
        let limit = if seg.copied { seg.len } else { seg.anchor_len };
        Some(seg.original_start + delta.min(limit.saturating_sub(1)))
    }

    /// The map continued through the preprocessor's, onto `source` (the
    /// student's text the preprocessed text was made from).
    pub fn through(
        mut self,
        pp: &PreprocessMap,
        preprocessed_len: usize,
        source: &str,
    ) -> SourceMap {
        self.original_line_starts = line_starts(source);
        self.original_len = source.len();
        self.preprocessed = Some((preprocessed_len, Arc::new(pp.clone())));
        self
    }

    /// The macro expansion an adapted byte comes from, if any.
    pub fn expansion_at(&self, adapted_offset: usize) -> Option<&Expansion> {
        let (len, pp) = self.preprocessed.as_ref()?;
        pp.expansion_at(self.edited_offset(adapted_offset)?.min(*len))
    }

    /// Adapted 1-based line -> original 1-based line (glslang reports lines only).
    pub fn line_to_original(&self, adapted_line: usize) -> usize {
        let Some(&start) = self.adapted_line_starts.get(adapted_line.saturating_sub(1)) else {
            return self.original_line_starts.len();
        };
        self.original_line_of(self.to_original(start))
    }

    /// The 1-based line of an original byte offset.
    pub fn original_line_of(&self, original_offset: usize) -> usize {
        self.original_line_starts
            .partition_point(|&s| s <= original_offset)
            .max(1)
    }

    /// 1-based (line, column) of an original byte offset; the column counts bytes.
    pub fn original_line_column(&self, original_offset: usize) -> (usize, usize) {
        let line = self.original_line_of(original_offset);
        let start = self.original_line_starts[line - 1];
        (line, original_offset.saturating_sub(start) + 1)
    }
}

/// Applies `edits` to `original`; returns the adapted text and its map.
pub fn apply(original: &str, edits: Vec<Edit>) -> (String, SourceMap) {
    // Inserts at a place before the edit that starts there, outer edits before
    // the ones nested in them, otherwise in the order the rules made them.
    let mut edits: Vec<(usize, Edit)> = edits.into_iter().enumerate().collect();
    edits.sort_by(|(ia, a), (ib, b)| {
        a.range
            .start
            .cmp(&b.range.start)
            .then((!a.range.is_empty()).cmp(&!b.range.is_empty()))
            .then(b.range.end.cmp(&a.range.end))
            .then(ia.cmp(ib))
    });
    let edits: Vec<Edit> = edits.into_iter().map(|(_, e)| e).collect();
    let mut out = Output::default();
    render(original, &edits, 0..original.len(), false, &mut out);
    let map = SourceMap {
        adapted_line_starts: line_starts(&out.text),
        original_line_starts: line_starts(original),
        original_len: original.len(),
        preprocessed: None,
        segments: out.segments,
    };
    (out.text, map)
}

#[derive(Default)]
struct Output {
    text: String,
    segments: Vec<Segment>,
}

impl Output {
    fn copy(&mut self, original: &str, range: Range<usize>) {
        self.push(&original[range.clone()], range.start, 0, true);
    }

    fn insert(&mut self, text: &str, anchor: &Range<usize>) {
        self.push(text, anchor.start, anchor.len(), false);
    }

    /// Appends `text` with its segment; empty text adds nothing.
    fn push(&mut self, text: &str, original_start: usize, anchor_len: usize, copied: bool) {
        if text.is_empty() {
            return;
        }
        self.segments.push(Segment {
            adapted_start: self.text.len(),
            len: text.len(),
            original_start,
            anchor_len,
            copied,
        });
        self.text.push_str(text);
    }
}

/// Renders `range` of the original with the edits inside it. `nested`: this is
/// a piece re-rendering original text, where inserts on its boundaries belong
/// to the text around it and a `local` edit of exactly this range is not applied.
fn render(original: &str, edits: &[Edit], range: Range<usize>, nested: bool, out: &mut Output) {
    let mut cursor = range.start;
    let mut i = edits.partition_point(|e| e.range.start < range.start);
    while i < edits.len() && edits[i].range.start <= range.end {
        let e = &edits[i];
        let boundary_insert = nested
            && e.range.is_empty()
            && (e.range.start == range.start || e.range.start == range.end);
        let own_local = nested && e.local && e.range == range;
        if !boundary_insert
            && !own_local
            && e.range.start >= cursor
            && e.range.end <= range.end
            && range_ok(original, &e.range)
        {
            out.copy(original, cursor..e.range.start);
            for piece in &e.pieces {
                match piece {
                    Piece::Text { text, anchor } => out.insert(text, anchor),
                    Piece::Original(r) if range_ok(original, r) => {
                        render(original, edits, r.clone(), true, out)
                    }
                    Piece::Original(_) => {}
                }
            }
            cursor = e.range.end;
        }
        i += 1;
    }
    out.copy(original, cursor..range.end);
}

fn range_ok(original: &str, r: &Range<usize>) -> bool {
    r.start <= r.end
        && r.end <= original.len()
        && original.is_char_boundary(r.start)
        && original.is_char_boundary(r.end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copied_text_maps_to_itself() {
        let (text, map) = apply("abc\ndef", vec![]);
        assert_eq!(text, "abc\ndef");
        for i in 0..text.len() {
            assert_eq!(map.to_original(i), i);
        }
        assert_eq!(map.line_to_original(2), 2);
    }

    #[test]
    fn inserted_lines_map_to_their_anchor() {
        let src = "#version 150\nfloat x;\n";
        let (text, map) = apply(
            src,
            vec![Edit::replace(9..12, "450"), Edit::insert(13, "// header\n")],
        );
        assert_eq!(text, "#version 450\n// header\nfloat x;\n");
        assert_eq!(map.line_to_original(2), 2);
        assert_eq!(map.line_to_original(3), 2);
        let x = text.find('x').unwrap();
        assert_eq!(map.to_original(x), src.find('x').unwrap());
        assert_eq!(map.to_original(10), 10);
    }

    #[test]
    fn renamed_identifier_keeps_its_columns() {
        let src = "a sample b";
        let (text, map) = apply(src, vec![Edit::replace(2..8, "sample_")]);
        assert_eq!(text, "a sample_ b");
        assert_eq!(map.to_original(3), 3);
        assert_eq!(map.to_original(8), 7);
        assert_eq!(map.to_original(10), 9);
    }

    #[test]
    fn moved_text_keeps_nested_edits_and_maps_home() {
        // Move "f(sample)" behind "main{" and rename `sample` inside it.
        let src = "x = f(sample); main{}";
        let init = 4..13;
        let edits = vec![
            Edit {
                local: true,
                ..Edit::replace(init.clone(), "")
            },
            Edit::replace(6..12, "sample_"),
            Edit {
                range: 20..20,
                pieces: vec![
                    Piece::Text {
                        text: "x = ".into(),
                        anchor: 0..1,
                    },
                    Piece::Original(init),
                    Piece::Text {
                        text: ";".into(),
                        anchor: 13..14,
                    },
                ],
                local: false,
            },
        ];
        let (text, map) = apply(src, edits);
        assert_eq!(text, "x = ; main{x = f(sample_);}");
        let moved = text.rfind("f(").unwrap();
        assert_eq!(map.to_original(moved), 4);
    }
}
