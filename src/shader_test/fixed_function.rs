//! The stages a file leaves to GL's fixed-function pipeline, as shaders.
//!
//! In: the other stage's text (what it reads or writes decides what the
//! synthesised stage passes on) and its `#version`. Out: the text of GL's
//! compatibility-profile vertex stage (`gl_Position =
//! gl_ModelViewProjectionMatrix * gl_Vertex`, `gl_FrontColor = gl_Color`
//! where the fragment shader reads `gl_Color`; `gl_Color` is the current
//! colour the `color` command sets, (1, 1, 1, 1) until then) or fragment
//! stage (`gl_FragColor = gl_Color`, the interpolated colour). With clip
//! planes the vertex stage also writes `gl_ClipVertex`, the eye-space vertex
//! (`gl_ModelViewMatrix * gl_Vertex`), as fixed-function clipping uses it.
//! Refuses (a reason for a skip): a fragment shader that reads texture
//! coordinates (`gl_TexCoord`, which this stage does not write), a vertex
//! shader that writes no `gl_FrontColor` for the fixed-function fragment
//! stage to read.

use crate::compiler::adapt::lex::{tokenize, TokenKind};

/// Whether `text` names the identifier `name` outside comments.
pub fn mentions(text: &str, name: &str) -> bool {
    tokenize(text)
        .iter()
        .any(|t| t.kind == TokenKind::Ident && &text[t.span.clone()] == name)
}

/// `text` with `prefix` written before its first token that is not a
/// comment, blank or preprocessor line (on that token's line, so every line
/// keeps its number), and each identifier that is not a member (`.name`)
/// written as `replace` gives it, where that gives `Some`. What the runner's
/// rewrites of a stage (clip planes, point size, primitive numbers) share.
pub fn rewrite_identifiers(
    text: &str,
    prefix: &str,
    replace: impl Fn(&str) -> Option<String>,
) -> String {
    let toks = tokenize(text);
    let mut out = String::with_capacity(text.len() + prefix.len() + 64);
    let mut prefixed = prefix.is_empty();
    for (i, t) in toks.iter().enumerate() {
        let w = &text[t.span.clone()];
        if !prefixed && !t.is_trivia() {
            out.push_str(prefix);
            prefixed = true;
        }
        let after_dot = i > 0 && &text[toks[i - 1].span.clone()] == ".";
        match (t.kind == TokenKind::Ident && !after_dot)
            .then(|| replace(w))
            .flatten()
        {
            Some(new) => out.push_str(&new),
            None => out.push_str(w),
        }
    }
    out
}

/// The `#version` number on a text's first line (the runner puts it there).
pub fn version_of(text: &str) -> Option<u32> {
    super::link::version_directive(text.lines().next()?).map(|(number, _)| number)
}

/// Compatibility built-ins are in GLSL 1.10 to 1.30; a later fragment shader
/// is paired with a 1.30 vertex stage.
fn compatible_version(version: u32) -> u32 {
    version.clamp(110, 130)
}

/// The fixed-function vertex stage for `fragment`.
pub fn vertex_stage(fragment: &str, clip_planes: bool) -> Result<String, String> {
    if mentions(fragment, "gl_TexCoord") {
        return Err(
            "no [vertex shader]: the fragment shader reads gl_TexCoord, which the fixed-function \
             vertex stage of shader-test does not provide"
                .into(),
        );
    }
    let version = compatible_version(version_of(fragment).unwrap_or(110));
    let mut body = String::from("    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;\n");
    if mentions(fragment, "gl_Color") {
        body.push_str("    gl_FrontColor = gl_Color;\n");
    }
    if clip_planes {
        body.push_str("    gl_ClipVertex = gl_ModelViewMatrix * gl_Vertex;\n");
    }
    Ok(format!("#version {version}\nvoid main()\n{{\n{body}}}\n"))
}

/// The fixed-function fragment stage for `vertex`.
pub fn fragment_stage(vertex: &str) -> Result<String, String> {
    if !mentions(vertex, "gl_FrontColor") {
        return Err(
            "no [fragment shader], and the vertex shader writes no gl_FrontColor for the \
             fixed-function fragment stage to read"
                .into(),
        );
    }
    let version = compatible_version(version_of(vertex).unwrap_or(110));
    Ok(format!(
        "#version {version}\nvoid main()\n{{\n    gl_FragColor = gl_Color;\n}}\n"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vertex_stage_passes_on_what_the_fragment_shader_reads() {
        let plain = vertex_stage(
            "#version 120\nvoid main() { gl_FragColor = vec4(1); }",
            false,
        );
        let plain = plain.unwrap();
        assert!(plain.starts_with("#version 120\n"));
        assert!(plain.contains("gl_ModelViewProjectionMatrix * gl_Vertex"));
        assert!(!plain.contains("gl_FrontColor"));
        let coloured = vertex_stage(
            "#version 150\n// gl_TexCoord\nvoid main() { x = gl_Color; }",
            true,
        );
        let coloured = coloured.unwrap();
        assert!(coloured.starts_with("#version 130\n"));
        assert!(coloured.contains("gl_FrontColor = gl_Color;"));
        assert!(coloured.contains("gl_ClipVertex"));
        assert!(vertex_stage("void main() { x = gl_TexCoord[0]; }", false).is_err());
    }

    #[test]
    fn the_fragment_stage_reads_the_front_colour() {
        let f = fragment_stage("#version 110\nvoid main() { gl_FrontColor = vec4(1); }").unwrap();
        assert!(f.contains("gl_FragColor = gl_Color;"));
        assert!(fragment_stage("#version 110\nvoid main() {}").is_err());
    }
}
