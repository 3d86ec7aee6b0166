//! Preprocessing tokens, as GLSL's preprocessor reads them.
//!
//! In: a stage's text. Out: [`PpToken`]s with byte spans, newlines as tokens of
//! their own (a directive ends at the first newline outside a comment), and the
//! spans of the comments, which the preprocessor blanks. A comment is one space:
//! a block comment that spans lines does not end the directive it sits in, as
//! in C. Backslash-newlines are already joined (`join_line_continuations`).
//! Refuses nothing: an unterminated block comment is
//! reported by the preprocessor, and bytes that are no token become
//! [`PpKind::Other`] tokens of one character.

use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PpKind {
    Ident,
    Number,
    Punct,
    Other,
    Newline,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PpToken {
    pub kind: PpKind,
    pub span: Range<usize>,
    /// White space or a comment stands right before it.
    pub space_before: bool,
}

/// What the lexer found.
pub struct Lexed {
    pub tokens: Vec<PpToken>,
    /// Every comment, `//` and `/* */`, whole.
    pub comments: Vec<Range<usize>>,
    /// Where a `/*` without `*/` starts.
    pub unterminated_comment: Option<usize>,
}

/// Longest operators first, so `<<=` wins over `<<` and `<`.
const PUNCTS: [&str; 22] = [
    "<<=", ">>=", "&&", "||", "^^", "==", "!=", "<=", ">=", "++", "--", "+=", "-=", "*=", "/=",
    "%=", "&=", "|=", "^=", "<<", ">>", "##",
];

pub fn lex(text: &str) -> Lexed {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut comments = Vec::new();
    let mut unterminated_comment = None;
    let mut space = false;
    let mut i = 0;
    while i < bytes.len() {
        let start = i;
        let b = bytes[i];
        let kind = match b {
            b'\n' => {
                i += 1;
                PpKind::Newline
            }
            b' ' | b'\t' | b'\r' | 0x0b | 0x0c => {
                i += 1;
                space = true;
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                // A `\r` before the newline belongs to the line ending.
                let end = if i > start && bytes[i - 1] == b'\r' {
                    i - 1
                } else {
                    i
                };
                comments.push(start..end);
                space = true;
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                let mut closed = false;
                while i < bytes.len() {
                    if bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/') {
                        i += 2;
                        closed = true;
                        break;
                    }
                    i += 1;
                }
                if !closed {
                    unterminated_comment = Some(start);
                }
                comments.push(start..i);
                space = true;
                continue;
            }
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                PpKind::Ident
            }
            b'0'..=b'9' => {
                i = number_end(bytes, i);
                PpKind::Number
            }
            b'.' if bytes.get(i + 1).is_some_and(u8::is_ascii_digit) => {
                i = number_end(bytes, i);
                PpKind::Number
            }
            _ if b.is_ascii_punctuation() => {
                let rest = &bytes[i..];
                i += PUNCTS
                    .iter()
                    .find(|p| rest.starts_with(p.as_bytes()))
                    .map_or(1, |p| p.len());
                PpKind::Punct
            }
            _ => {
                // One whole character, so spans stay on character boundaries.
                i += text[i..].chars().next().map_or(1, char::len_utf8);
                PpKind::Other
            }
        };
        tokens.push(PpToken {
            kind,
            span: start..i,
            space_before: space,
        });
        space = kind == PpKind::Newline;
    }
    Lexed {
        tokens,
        comments,
        unterminated_comment,
    }
}

/// The end of a preprocessing number starting at `i`: digits, letters, `_`,
/// `.`, and a sign right after an exponent's `e` (so `1.5e-3f` is one token).
fn number_end(bytes: &[u8], mut i: usize) -> usize {
    let hex = bytes[i] == b'0' && matches!(bytes.get(i + 1), Some(b'x' | b'X'));
    while i < bytes.len() {
        let c = bytes[i];
        if (c == b'+' || c == b'-') && !hex && matches!(bytes[i - 1], b'e' | b'E') {
            i += 1;
        } else if c.is_ascii_alphanumeric() || c == b'_' || c == b'.' {
            i += 1;
        } else {
            break;
        }
    }
    i
}

/// The kind of a token made by pasting (`##`), read from its text.
pub fn kind_of(text: &str) -> PpKind {
    match text.as_bytes().first() {
        Some(b'a'..=b'z' | b'A'..=b'Z' | b'_') => PpKind::Ident,
        Some(b'0'..=b'9' | b'.') => PpKind::Number,
        Some(c) if c.is_ascii_punctuation() => PpKind::Punct,
        _ => PpKind::Other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(text: &str) -> Vec<&str> {
        lex(text)
            .tokens
            .into_iter()
            .map(|t| {
                if t.kind == PpKind::Newline {
                    "\\n"
                } else {
                    &text[t.span]
                }
            })
            .collect()
    }

    #[test]
    fn a_block_comment_across_lines_is_one_space_not_a_newline() {
        assert_eq!(
            texts("#define A 1 /* x\n y */ + 2\nb"),
            ["#", "define", "A", "1", "+", "2", "\\n", "b"]
        );
    }

    #[test]
    fn numbers_keep_exponents_and_suffixes() {
        assert_eq!(texts("1.5e-3f+0x1Fu .5"), ["1.5e-3f", "+", "0x1Fu", ".5"]);
    }

    #[test]
    fn comments_are_recorded_and_an_open_one_is_flagged() {
        let l = lex("a // c\r\nb /* open");
        assert_eq!(l.comments, [2..6, 10..17]);
        assert_eq!(l.unterminated_comment, Some(10));
    }
}
