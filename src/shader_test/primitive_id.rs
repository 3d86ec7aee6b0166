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

use super::commands::DrawMode;
use super::fixed_function::rewrite_identifiers;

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
    let declaration = format!("uniform int {SHIFT_UNIFORM}; ");
    rewrite_identifiers(text, &declaration, |w| {
        (w == "gl_PrimitiveID").then(|| format!("(gl_PrimitiveID >> {SHIFT_UNIFORM})"))
    })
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
