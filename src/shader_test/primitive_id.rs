//! `gl_PrimitiveID` counted as GL counts it when quads, quad strips and
//! polygons are drawn as triangles.
//!
//! In: a fragment stage's text. Out: the text with each use of
//! `gl_PrimitiveID` read as `(gl_PrimitiveID >> shadelab_PrimitiveShift)`, and
//! that uniform declared before the first declaration (on the same line, so
//! every line keeps its number). The runner sets the shift per draw
//! ([`shift`]): 1 where each GL primitive is two triangles (a quad), 31 for a
//! polygon (one primitive however many triangles), 0 where Vulkan's count is
//! GL's. Refuses nothing.

use crate::compiler::adapt::lex::{tokenize, TokenKind};

use super::commands::DrawMode;

/// The uniform holding the shift.
pub const SHIFT_UNIFORM: &str = "shadelab_PrimitiveShift";

/// How far Vulkan's primitive number is shifted right to give GL's for `mode`.
pub fn shift(mode: DrawMode) -> i32 {
    match mode {
        DrawMode::Quads | DrawMode::QuadStrip => 1,
        DrawMode::Polygon => 31,
        _ => 0,
    }
}

/// The fragment text reading GL's primitive number.
pub fn rewrite(text: &str) -> String {
    let toks = tokenize(text);
    let mut out = String::with_capacity(text.len() + 64);
    let mut declared = false;
    for (i, t) in toks.iter().enumerate() {
        let w = &text[t.span.clone()];
        if !declared && !t.is_trivia() {
            out.push_str(&format!("uniform int {SHIFT_UNIFORM}; "));
            declared = true;
        }
        let after_dot = i > 0 && &text[toks[i - 1].span.clone()] == ".";
        match w {
            "gl_PrimitiveID" if t.kind == TokenKind::Ident && !after_dot => {
                out.push_str(&format!("(gl_PrimitiveID >> {SHIFT_UNIFORM})"))
            }
            _ => out.push_str(w),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uses_are_shifted_and_lines_keep_their_numbers() {
        let fs = "#version 150\n#extension GL_ARB_x : enable\nout vec4 c;\nvoid main() { c = vec4(gl_PrimitiveID); }\n";
        let r = rewrite(fs);
        let lines: Vec<&str> = r.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1], "#extension GL_ARB_x : enable");
        assert_eq!(lines[2], "uniform int shadelab_PrimitiveShift; out vec4 c;");
        assert!(lines[3].contains("vec4((gl_PrimitiveID >> shadelab_PrimitiveShift))"));
        assert_eq!(shift(DrawMode::Quads), 1);
        assert_eq!(shift(DrawMode::Triangles), 0);
    }
}
