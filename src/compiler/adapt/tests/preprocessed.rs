//! Code written the way students and tutorials write it, read after the
//! preprocessor: each case of the forms the token-level adapter refused or
//! read wrong, through naga.

use super::*;

const HANDOUT_VS: &str = "#version 150      // GLSL version to use\n\
in vec3 position;\n\
uniform mat4 ModelViewProjection;\n\
void main() {\n\
    gl_Position = ModelViewProjection * vec4(position, 1.0);\n\
}\n";

const HANDOUT_FS: &str = "#version 150      // GLSL version to use\n\
out vec4 frag_color;\n\
void main() {\n\
    frag_color = vec4(1.0, 0.5, 0.0, 1.0);\n\
}\n";

#[test]
fn the_handouts_first_line_is_glsl_150() {
    both_compile(&ok_pair(HANDOUT_VS, HANDOUT_FS));
}

#[test]
fn comments_around_version() {
    for first in [
        "/* Lab 3 */ #version 150",
        "#version 150 core // core profile",
        "// name\n\t\n#version 150 /* x */",
    ] {
        let vs = HANDOUT_VS.replacen("#version 150      // GLSL version to use", first, 1);
        both_compile(&ok_pair(&vs, HANDOUT_FS));
    }
}

#[test]
fn a_macro_naming_the_sampler_is_split_with_it() {
    let fs = "#version 150\n#define NMAP texNormalMap\nuniform sampler2D texNormalMap;\nin vec3 n;\nout vec4 color;\nvoid main() { color = texture(NMAP, n.xy); }\n";
    let p = ok_pair(VS, fs);
    contains(
        &p.fragment.text,
        "sampler2D(texNormalMap, texNormalMap_sampler)",
    );
    both_compile(&p);
}

#[test]
fn macros_naming_bool_and_float_uniforms_read_the_block() {
    let fs = "#version 150\nuniform bool toon = true;\nuniform float gain = 2.0;\n#define TOON toon\n#define GAIN gain\nin vec3 n;\nout vec4 color;\nvoid main() { color = vec4(TOON ? n * GAIN : n, 1.0); }\n";
    let p = ok_pair(VS, fs);
    contains(&p.fragment.text, "bool(toon_u)");
    both_compile(&p);
}

#[test]
fn a_block_comment_from_a_define_line_into_the_next() {
    let fs = "#version 150\n#define K 0.5 /* half\n   of it */\nin vec3 n;\nout vec4 color;\nvoid main() { color = vec4(n * K, 1.0); }\n";
    both_compile(&ok_pair(VS, fs));
}

#[test]
fn the_null_directive_is_nothing() {
    let fs =
        "#version 150\n#\nin vec3 n;\nout vec4 color;\n#\nvoid main() { color = vec4(n, 1.0); }\n";
    let p = ok_pair(VS, fs);
    assert!(!p.fragment.text.contains('#') || p.fragment.text.matches('#').count() == 1);
    both_compile(&p);
}

#[test]
fn if_chooses_the_declaration_and_its_default() {
    let fs = "#version 150\n#define BRIGHT 0\n#if BRIGHT\nuniform float gain = 2.0;\n#else\nuniform float gain = 0.5;\n#endif\nin vec3 n;\nout vec4 color;\nvoid main() { color = vec4(n * gain, 1.0); }\n";
    let p = ok_pair(VS, fs);
    let gain = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "gain")
        .unwrap();
    assert_eq!(gain.default, Some(vec![0.5]));
    both_compile(&p);
}

#[test]
fn a_macro_in_a_uniforms_initialiser_is_its_value() {
    let fs = "#version 150\n#define SHINY (16.0 * 2.0)\nuniform float shininess = SHINY;\nin vec3 n;\nout vec4 color;\nvoid main() { color = vec4(n * shininess, 1.0); }\n";
    let p = ok_pair(VS, fs);
    let s = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "shininess")
        .unwrap();
    assert_eq!(s.default, Some(vec![32.0]));
}

#[test]
fn an_error_from_a_macro_names_the_use_and_the_definition() {
    let fs = "#version 150\n#define GAIN gain_typo\nin vec3 n;\nout vec4 color;\nvoid main() {\n    color = vec4(n * GAIN, 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let Err(e) = naga_accepts(&p.fragment) else {
        panic!("naga accepted an undeclared name");
    };
    assert!(e.contains("gain_typo"), "{e}");
    // The map takes naga's place home: the use on line 6, and the note.
    let at = p.fragment.text.find("gain_typo").unwrap();
    let original = p.fragment.source_map.to_original(at);
    assert_eq!(
        p.fragment.source_map.original_line_column(original),
        (6, 22)
    );
    let e = p.fragment.source_map.expansion_at(at).unwrap();
    assert_eq!(e.name, "GAIN");
    assert_eq!(
        expansion_note(e, fs),
        "in the expansion of `GAIN` (defined at 2:9)"
    );
}

#[test]
fn a_preprocessor_error_is_on_the_students_line() {
    let fs = "#version 150\nin vec3 n;\nout vec4 color;\n#error Not finished yet\nvoid main() { color = vec4(n, 1.0); }\n";
    let e = errors(VS, fs);
    assert_eq!(e[0].message, "#error Not finished yet");
    assert_eq!((e[0].line, e[0].column), (Some(4), Some(1)));
    let fs = "#version 150\n#define K 1.0\n#define K 2.0\nout vec4 color;\nvoid main() { color = vec4(K); }\n";
    let e = errors(VS, fs);
    assert!(e[0].message.contains("redefined"), "{e:?}");
    assert_eq!(e[0].line, Some(3));
    assert_eq!(e[0].labels[0].span, 21..22);
}

#[test]
fn words_later_versions_reserve_are_names_in_older_files() {
    let fs = "#version 120\nuniform float smooth = 0.5;\nvarying vec3 flat;\nvoid main() { gl_FragColor = vec4(flat * smooth, 1.0); }\n";
    let vs = "#version 120\nvarying vec3 flat;\nvoid main() { flat = gl_Normal; gl_Position = ftransform(); }\n";
    let p = free_pair(vs, fs).unwrap_or_else(|e| panic!("{e:#?}"));
    contains(&p.fragment.text, "smooth_");
    assert_eq!(
        p.fragment.original_names("`smooth_` is wrong"),
        "`smooth` is wrong"
    );
    both_compile(&p);
}

#[test]
fn lines_keep_their_numbers_after_a_call_across_lines() {
    let fs = "#version 150\n#define MIX(a, b) mix(a, b, 0.5)\nin vec3 n;\nout vec4 color;\nvoid main() {\n    vec3 c = MIX(n,\n                 vec3(1.0));\n    color = vec4(c, 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let at = p.fragment.text.find("color = vec4(c").unwrap();
    let map = &p.fragment.source_map;
    assert_eq!(map.original_line_of(map.to_original(at)), 8);
    both_compile(&p);
}

#[test]
fn a_for_loops_variable_is_gone_after_the_loop() {
    for body in ["s += 1.0;", "{ s += 1.0; }"] {
        let fs = format!("#version 150\nuniform bool flip = false;\nin vec3 n;\nout vec4 color;\nvoid main() {{\n    float s = 0.0;\n    for (bool flip = true; flip; flip = false) {body}\n    color = vec4(flip ? n : n * s, 1.0);\n}}\n");
        let p = ok_pair(VS, &fs);
        contains(
            &p.fragment.text,
            "for (bool flip = true; flip; flip = false)",
        );
        contains(&p.fragment.text, "vec4(bool(flip_u) ?");
        both_compile(&p);
    }
}
