//! A GLSL tokenizer that keeps every byte.
//!
//! In: the student's source text. Out: tokens with byte spans that tile the input
//! exactly (whitespace, comments and preprocessor lines are tokens too), so the
//! rewriter can copy any stretch of the original verbatim. Refuses nothing: bytes
//! it does not understand become [`TokenKind::Unknown`] tokens and an unterminated
//! block comment runs to the end of the text, flagged so the adapter can warn.

use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokenKind {
    Whitespace,
    LineComment,
    BlockComment {
        terminated: bool,
    },
    /// A whole preprocessor line (`#version 150`), continuation lines included,
    /// without the final newline.
    Preprocessor,
    Ident,
    Number,
    Punct,
    Unknown,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    pub kind: TokenKind,
    pub span: Range<usize>,
}

impl Token {
    /// Whitespace, comments and preprocessor lines: invisible to the declaration
    /// parser.
    pub fn is_trivia(&self) -> bool {
        matches!(
            self.kind,
            TokenKind::Whitespace
                | TokenKind::LineComment
                | TokenKind::BlockComment { .. }
                | TokenKind::Preprocessor
        )
    }
}

/// Longest operators first, so `<<=` wins over `<<` and `<`.
const PUNCTS: [&str; 24] = [
    "<<=", ">>=", "&&", "||", "^^", "==", "!=", "<=", ">=", "++", "--", "+=", "-=", "*=", "/=",
    "%=", "&=", "|=", "^=", "<<", ">>", "::", "->", "##",
];

/// Splits `text` into tokens whose spans cover it without gaps or overlaps.
pub fn tokenize(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    // A `#` starts a directive only as the first non-blank character of a line.
    let mut line_start = true;
    while i < bytes.len() {
        let start = i;
        let b = bytes[i];
        let kind = if b == b'\n' || b == b'\r' || b == b' ' || b == b'\t' || b == 0x0b || b == 0x0c
        {
            while i < bytes.len() && matches!(bytes[i], b'\n' | b'\r' | b' ' | b'\t' | 0x0b | 0x0c)
            {
                if bytes[i] == b'\n' {
                    line_start = true;
                }
                i += 1;
            }
            tokens.push(Token {
                kind: TokenKind::Whitespace,
                span: start..i,
            });
            continue;
        } else if b == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            TokenKind::LineComment
        } else if b == b'/' && bytes.get(i + 1) == Some(&b'*') {
            i += 2;
            let mut terminated = false;
            while i < bytes.len() {
                if bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/') {
                    i += 2;
                    terminated = true;
                    break;
                }
                i += 1;
            }
            TokenKind::BlockComment { terminated }
        } else if b == b'#' && line_start {
            while i < bytes.len() && bytes[i] != b'\n' {
                // A backslash-newline continues the directive on the next line.
                if bytes[i] == b'\\' && bytes.get(i + 1) == Some(&b'\n') {
                    i += 1;
                } else if bytes[i] == b'\\'
                    && bytes.get(i + 1) == Some(&b'\r')
                    && bytes.get(i + 2) == Some(&b'\n')
                {
                    i += 2;
                }
                i += 1;
            }
            // Keep a trailing `\r` out of the directive, as the newline's partner.
            if i > start && bytes[i - 1] == b'\r' {
                i -= 1;
            }
            TokenKind::Preprocessor
        } else if b.is_ascii_alphabetic() || b == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            TokenKind::Ident
        } else if b.is_ascii_digit()
            || (b == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            i = number_end(bytes, i);
            TokenKind::Number
        } else if b.is_ascii_punctuation() {
            let rest = &bytes[i..];
            let len = PUNCTS
                .iter()
                .find(|p| rest.starts_with(p.as_bytes()))
                .map_or(1, |p| p.len());
            i += len;
            TokenKind::Punct
        } else {
            // One whole UTF-8 character, so spans stay on character boundaries.
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            i += len;
            TokenKind::Unknown
        };
        line_start = false;
        tokens.push(Token {
            kind,
            span: start..i,
        });
    }
    tokens
}

/// The end of a numeric literal starting at `i`: digits, a fraction, an exponent,
/// hex digits and the `u`/`f`/`lf` suffixes.
fn number_end(bytes: &[u8], mut i: usize) -> usize {
    if bytes[i] == b'0' && matches!(bytes.get(i + 1), Some(b'x' | b'X')) {
        i += 2;
        while i < bytes.len() && bytes[i].is_ascii_hexdigit() {
            i += 1;
        }
    } else {
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'.' {
            i += 1;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
        }
        if i < bytes.len() && matches!(bytes[i], b'e' | b'E') {
            let mut j = i + 1;
            if j < bytes.len() && matches!(bytes[j], b'+' | b'-') {
                j += 1;
            }
            if j < bytes.len() && bytes[j].is_ascii_digit() {
                i = j;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
        }
    }
    while i < bytes.len() && matches!(bytes[i], b'u' | b'U' | b'f' | b'F' | b'l' | b'L') {
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<(TokenKind, &str)> {
        tokenize(text)
            .into_iter()
            .filter(|t| t.kind != TokenKind::Whitespace)
            .map(|t| (t.kind, &text[t.span]))
            .collect()
    }

    #[test]
    fn spans_tile_the_input() {
        let text = "#version 150\nuniform float a = 1.5e-3;/* c */ // d\nx<<=y && z; é";
        let tokens = tokenize(text);
        let mut at = 0;
        for t in &tokens {
            assert_eq!(t.span.start, at);
            at = t.span.end;
        }
        assert_eq!(at, text.len());
    }

    #[test]
    fn recognises_directives_numbers_and_operators() {
        let k = kinds("#version 150 core\nfloat a = .5f + 2u; b <<= 1;");
        assert_eq!(k[0], (TokenKind::Preprocessor, "#version 150 core"));
        assert!(k.contains(&(TokenKind::Number, ".5f")));
        assert!(k.contains(&(TokenKind::Number, "2u")));
        assert!(k.contains(&(TokenKind::Punct, "<<=")));
    }

    #[test]
    fn hash_inside_a_line_is_not_a_directive() {
        let k = kinds("a # b");
        assert_eq!(k[1], (TokenKind::Punct, "#"));
    }

    #[test]
    fn unterminated_comment_runs_to_the_end() {
        let k = kinds("a /* open");
        assert_eq!(
            k[1],
            (TokenKind::BlockComment { terminated: false }, "/* open")
        );
    }

    #[test]
    fn continued_directive_is_one_token() {
        let k = kinds("#define A \\\n 1\nb");
        assert_eq!(k[0], (TokenKind::Preprocessor, "#define A \\\n 1"));
        assert_eq!(k[1], (TokenKind::Ident, "b"));
    }
}
