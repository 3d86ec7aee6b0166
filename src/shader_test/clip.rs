//! User clip planes (`clip plane N A B C D`, `enable GL_CLIP_PLANEn`) on
//! Vulkan's `ClipDistance` built-in.
//!
//! In: a vertex stage's text (its `#version` on line 1, as the runner lays
//! it out) and how many planes the `[test]` commands name. Out: the text
//! with its `main` renamed and a new `main` after it that calls it and then
//! writes `gl_ClipDistance[i]` for each plane: `dot(clip vertex, plane i)`
//! where plane i is enabled, 1.0 (nothing clipped) where it is not. The clip
//! vertex is what the shader writes to `gl_ClipVertex` (a global of the
//! rewrite takes its place), else `gl_Position`, as GL's compatibility
//! profile clips. A shader that writes `gl_ClipDistance` itself keeps its
//! values where the plane is enabled and gets 1.0 where it is not, as GL
//! ignores a disabled distance. The planes and enables are uniforms of the
//! rewrite ([`plane_uniform`], [`ENABLED_UNIFORMS`]) the runner sets per
//! draw. GL stores a plane in eye space (transformed by the inverse
//! modelview when it is set); shader-test's modelview is always the
//! identity, so the plane is the one the command gives. A text before GLSL
//! 1.30 (no `gl_ClipDistance`) is raised to 1.30, which keeps every 1.10 and
//! 1.20 construct. Refuses nothing.

use crate::compiler::adapt::lex::tokenize;

use super::commands::MAX_CLIP_PLANES;
use super::fixed_function::{mentions, rewrite_identifiers, version_of};

/// What `main` is renamed to.
const USER_MAIN: &str = "shadelab_user_main";
/// What stands for `gl_ClipVertex`.
const CLIP_VERTEX: &str = "shadelab_ClipVertex";
/// Two `vec4`s: plane i is enabled where component i % 4 of uniform i / 4 is 1.
pub const ENABLED_UNIFORMS: [&str; 2] = ["shadelab_ClipEnabled0", "shadelab_ClipEnabled1"];

/// The uniform holding plane `i`.
pub fn plane_uniform(i: usize) -> String {
    format!("shadelab_ClipPlane{i}")
}

/// The size a `gl_ClipDistance` redeclaration gives (`[8]`,
/// `[gl_MaxClipDistances]`), if the text has one.
fn declared_size(words: &[&str]) -> Option<usize> {
    let at = words
        .windows(3)
        .position(|w| w[0] == "float" && w[1] == "gl_ClipDistance" && w[2] == "[")?;
    match *words.get(at + 3)? {
        "gl_MaxClipDistances" => Some(MAX_CLIP_PLANES),
        n => n.parse().ok(),
    }
}

/// One past the highest constant index written to `gl_ClipDistance`.
fn used_size(words: &[&str]) -> usize {
    words
        .windows(3)
        .filter(|w| w[0] == "gl_ClipDistance" && w[1] == "[")
        .filter_map(|w| w[2].trim_end_matches(['u', 'U']).parse::<usize>().ok())
        .map(|i| i + 1)
        .max()
        .unwrap_or(0)
}

/// The vertex text with clipping against `planes` user planes.
pub fn rewrite(text: &str, planes: usize) -> String {
    let toks = tokenize(text);
    let words: Vec<&str> = toks
        .iter()
        .filter(|t| !t.is_trivia())
        .map(|t| &text[t.span.clone()])
        .collect();
    let writes_distances = mentions(text, "gl_ClipDistance");
    let clip_vertex = mentions(text, "gl_ClipVertex");
    let count = if writes_distances {
        declared_size(&words).unwrap_or(used_size(&words).max(planes))
    } else {
        planes
    }
    .min(MAX_CLIP_PLANES);
    let declaration = if clip_vertex {
        format!("vec4 {CLIP_VERTEX}; ")
    } else {
        String::new()
    };
    let mut out = rewrite_identifiers(text, &declaration, |w| match w {
        "main" => Some(USER_MAIN.to_string()),
        "gl_ClipVertex" => Some(CLIP_VERTEX.to_string()),
        _ => None,
    });
    if version_of(&out).is_some_and(|v| v < 130) {
        let first = out.find('\n').unwrap_or(out.len());
        out.replace_range(..first, "#version 130");
    }
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(&epilogue(count, writes_distances, clip_vertex));
    out
}

/// The uniforms and the new `main`.
fn epilogue(count: usize, writes_distances: bool, clip_vertex: bool) -> String {
    let mut s = format!(
        "uniform vec4 {};\nuniform vec4 {};\n",
        ENABLED_UNIFORMS[0], ENABLED_UNIFORMS[1]
    );
    if !writes_distances {
        for i in 0..count {
            s.push_str(&format!("uniform vec4 {};\n", plane_uniform(i)));
        }
    }
    s.push_str(&format!("void main()\n{{\n    {USER_MAIN}();\n"));
    let vertex = if clip_vertex {
        CLIP_VERTEX
    } else {
        "gl_Position"
    };
    for i in 0..count {
        let enabled = format!(
            "{}.{} != 0.0",
            ENABLED_UNIFORMS[i / 4],
            &"xyzw"[i % 4..i % 4 + 1]
        );
        let distance = if writes_distances {
            format!("gl_ClipDistance[{i}]")
        } else {
            format!("dot({vertex}, {})", plane_uniform(i))
        };
        s.push_str(&format!(
            "    gl_ClipDistance[{i}] = {enabled} ? {distance} : 1.0;\n"
        ));
    }
    s.push_str("}\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_vertex_becomes_distances_to_the_planes() {
        let vs = "#version 120\n\nvoid main()\n{\n  gl_Position = gl_Vertex;\n  gl_ClipVertex = gl_Vertex;\n}\n";
        let r = rewrite(vs, 2);
        assert!(r.starts_with("#version 130\n"), "{r}");
        assert_eq!(
            r.lines().nth(2),
            Some("vec4 shadelab_ClipVertex; void shadelab_user_main()")
        );
        assert_eq!(r.lines().nth(5), Some("  shadelab_ClipVertex = gl_Vertex;"));
        assert!(r.contains(
            "gl_ClipDistance[1] = shadelab_ClipEnabled0.y != 0.0 ? dot(shadelab_ClipVertex, shadelab_ClipPlane1) : 1.0;"
        ));
        assert!(!r.contains("ClipDistance[2]"));
    }

    #[test]
    fn written_distances_are_masked_by_the_enables() {
        let vs = "#version 130\nout float gl_ClipDistance[3];\nvoid main() { gl_ClipDistance[0] = 1.0; }\n";
        let r = rewrite(vs, 1);
        assert!(r.contains(
            "gl_ClipDistance[2] = shadelab_ClipEnabled0.z != 0.0 ? gl_ClipDistance[2] : 1.0;"
        ));
        assert!(!r.contains("ClipPlane"));
        let implicit = rewrite(
            "#version 130\nvoid main() { gl_ClipDistance[5] = 1.0; }\n",
            2,
        );
        assert!(implicit.contains("shadelab_ClipEnabled1.y"));
        let position = rewrite("#version 130\nvoid main() { gl_Position = vec4(0); }\n", 1);
        assert!(position.contains("dot(gl_Position, shadelab_ClipPlane0)"));
    }
}
