//! Line continuations (a backslash at the end of a line, as in a long
//! `#define`), joined for glslang's check of the original: GLSL allows them,
//! and Mesa takes them in every version, but glslang 12 refuses them before
//! GLSL 4.20 ("'line continuation': not supported for this version").
//!
//! In: a file's bytes. Out: the same number of bytes with each continuation
//! joined, every line from the end of the joined line on at its original line
//! and column (the line breaks a joined line swallowed follow its end), or
//! `None` where the file has none. Refuses nothing.

/// `bytes` with its line continuations joined, or `None` where it has none.
pub fn join_line_continuations(bytes: &[u8]) -> Option<Vec<u8>> {
    let break_after = |i: usize| -> Option<usize> {
        match bytes.get(i + 1..) {
            Some([b'\n', ..]) => Some(1),
            Some([b'\r', b'\n', ..]) => Some(2),
            _ => None,
        }
    };
    let mut out = Vec::with_capacity(bytes.len());
    // The line breaks the current logical line swallowed, owed at its end.
    let mut owed: Vec<u8> = Vec::new();
    let mut changed = false;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'\\' {
            if let Some(n) = break_after(i) {
                // `\` + break (2 or 3 bytes) -> one space now, the break later.
                out.push(b' ');
                owed.extend_from_slice(&bytes[i + 1..i + 1 + n]);
                i += 1 + n;
                changed = true;
                continue;
            }
        }
        out.push(b);
        if b == b'\n' {
            out.append(&mut owed);
        }
        i += 1;
    }
    out.append(&mut owed);
    changed.then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuations_join_and_later_lines_keep_their_place() {
        let src = b"#define A(x) \\\n  (x + \\\r\n 1)\nfloat f = A(2);\n";
        let joined = join_line_continuations(src).unwrap();
        assert_eq!(joined.len(), src.len());
        let text = String::from_utf8(joined).unwrap();
        assert_eq!(text, "#define A(x)    (x +   1)\n\n\r\nfloat f = A(2);\n");
        let at = |t: &str| t.find("float").unwrap();
        assert_eq!(at(&text), at(std::str::from_utf8(src).unwrap()));
        assert_eq!(join_line_continuations(b"a \\ b\n"), None);
    }
}
