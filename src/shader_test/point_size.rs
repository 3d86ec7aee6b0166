//! GL's point size for the points a file draws.
//!
//! In: the vertex stage's text, and whether the `[test]` commands enable
//! `GL_PROGRAM_POINT_SIZE`. Out: the text with its `main` renamed and a new
//! `main` that calls it and then writes `gl_PointSize`: 1.0, GL's
//! `glPointSize` default, which GL draws with unless program point size is on
//! (then the shader's own value stands, and 1.0 only where it writes none).
//! Vulkan takes a point's size from the shader alone and needs it written.
//! Refuses nothing.

use super::fixed_function::{mentions, rewrite_identifiers};

/// What `main` is renamed to.
const POINT_MAIN: &str = "shadelab_point_main";

/// The text to draw points with, or `None` where it already gives GL's size.
pub fn rewrite(text: &str, program_point_size: bool) -> Option<String> {
    let writes = mentions(text, "gl_PointSize");
    if writes && program_point_size {
        return None;
    }
    let mut out = rewrite_identifiers(text, "", |w| (w == "main").then(|| POINT_MAIN.into()));
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(&format!(
        "void main()\n{{\n    {POINT_MAIN}();\n    gl_PointSize = 1.0;\n}}\n"
    ));
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_get_gls_size_unless_the_program_sets_its_own() {
        let vs = "#version 130\nvoid main() { gl_Position = vec4(0.0); }\n";
        let r = rewrite(vs, false).unwrap();
        assert!(r.contains("void shadelab_point_main() {"), "{r}");
        assert!(
            r.ends_with("    shadelab_point_main();\n    gl_PointSize = 1.0;\n}\n"),
            "{r}"
        );
        // Written by the shader: GL ignores it without program point size ...
        let sized = "#version 130\nvoid main() { gl_PointSize = 4.0; }\n";
        assert!(rewrite(sized, false)
            .unwrap()
            .contains("gl_PointSize = 1.0;"));
        // ... and takes it with.
        assert_eq!(rewrite(sized, true), None);
        assert!(rewrite(vs, true).is_some());
    }
}
