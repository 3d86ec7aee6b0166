//! Generic GLSL (the free interface): GLSL 1.10 to 1.50, the compatibility
//! built-ins, `__VERSION__`, the student's own uniform blocks and GL's
//! `gl_FragCoord` conventions; and the text checks every file gets.

use super::*;

const FREE: AdaptOptions = AdaptOptions {
    free_interface: true,
};

fn free_stage(stage: Stage, text: &str) -> Result<AdaptedStage, Vec<Diagnostic>> {
    adapt_stage(&source(stage, text), &FREE).map(|(s, _, _)| s)
}

const LEGACY_VS: &str = "uniform float scale;\nvoid main() {\n  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex * scale;\n}\n";
const LEGACY_FS: &str = "void main() {\n  gl_FragColor = vec4(0.0, 1.0, 0.0, 1.0);\n}\n";

#[test]
fn a_file_without_version_is_glsl_110_with_its_builtins_declared() {
    let p = free_pair(LEGACY_VS, LEGACY_FS).unwrap();
    assert!(
        p.vertex.text.starts_with("#version 440\n"),
        "{}",
        p.vertex.text
    );
    assert_eq!(locations(&p.declared.vertex_inputs), [("gl_Vertex", 0)]);
    let mvp = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "gl_ModelViewProjectionMatrix")
        .expect("the matrix is a uniform");
    assert_eq!(mvp.ty, GlslType::Mat4);
    assert_eq!(mvp.block_name, "shadelab_ModelViewProjectionMatrix");
    assert!(p.vertex.text.contains("in vec4 shadelab_Vertex;"));
    // No deprecation warning: in GLSL 1.10 these are the language. And no
    // "no initialiser" for the runner's matrix.
    let w = warnings_of(&p);
    assert!(!w.iter().any(|m| m.contains("deprecated")), "{w:?}");
    let p130 = free_pair(
        &format!("#version 130\n{LEGACY_VS}"),
        &format!("#version 130\n{LEGACY_FS}"),
    )
    .unwrap();
    let w = warnings_of(&p130);
    assert!(
        w.iter()
            .any(|m| m.contains("`gl_Vertex` is deprecated since GLSL 1.30")),
        "{w:?}"
    );
    assert!(
        !w.iter()
            .any(|m| m.contains("gl_ModelViewProjectionMatrix` has no")),
        "{w:?}"
    );
    assert!(
        w.iter().any(|m| m.contains("`scale` has no initialiser")),
        "{w:?}"
    );
    // Errors stay on the student's lines: line 3 holds the expression.
    let at = p
        .vertex
        .text
        .find("shadelab_ModelViewProjectionMatrix * shadelab_Vertex")
        .expect("the uses are renamed");
    let map = &p.vertex.source_map;
    assert_eq!(map.original_line_of(map.to_original(at)), 3);
    both_compile(&p);
}

#[test]
fn ftransform_is_the_matrix_times_the_vertex() {
    let vs = "#version 120\nvoid main() { gl_Position = ftransform(); }\n";
    let p = free_pair(vs, LEGACY_FS).unwrap();
    assert!(
        p.vertex
            .text
            .contains("(shadelab_ModelViewProjectionMatrix * shadelab_Vertex)"),
        "{}",
        p.vertex.text
    );
    assert!(p
        .declared
        .uniforms
        .iter()
        .any(|u| u.name == "gl_ModelViewProjectionMatrix"));
    both_compile(&p);
}

#[test]
fn the_framework_mode_knows_no_compatibility_builtins() {
    let e = errors(LEGACY_VS, LEGACY_FS);
    assert!(e[0].message.contains("missing `#version 150`"), "{e:?}");
}

#[test]
fn versions_110_to_150_are_read_and_others_refused() {
    for v in ["110", "120", "130", "140", "150", "150 compatibility"] {
        let fs = format!("#version {v}\nvoid main() {{ gl_FragColor = vec4(1.0); }}\n");
        let s = free_stage(Stage::Fragment, &fs).unwrap_or_else(|e| panic!("{v}: {e:?}"));
        assert!(s.text.starts_with("#version 440"), "{v}: {}", s.text);
    }
    let e = free_stage(Stage::Fragment, "#version 330\nvoid main() {}\n").unwrap_err();
    assert!(e[0].message.contains("1.10 to 1.50"), "{e:?}");
    assert_eq!(e[0].line, Some(1));
}

#[test]
fn version_macro_reads_the_declared_version() {
    let fs = "#version 130\n#if __VERSION__ != 130\n#error wrong\n#endif\nout vec4 c;\nvoid main() { c = vec4(float(__VERSION__)); }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    // The preprocessor decides `#if` and expands the macro.
    assert!(
        !s.text.contains("#if") && !s.text.contains("#error"),
        "{}",
        s.text
    );
    assert!(s.text.contains("float( 130 )"), "{}", s.text);
    assert!(!s.text.contains("__VERSION__"), "{}", s.text);
    naga_accepts(&s).unwrap();
    // It is defined, as GLSL says (glslang 12 says no; it reads the preprocessed text).
    let fs = "#version 150\n#if !defined __VERSION__\n#error a\n#endif\n#ifndef __VERSION__\n#error b\n#endif\n#if defined(__VERSION__) && __VERSION__ == 150\nout vec4 c;\n#endif\nvoid main() { c = vec4(1.0); }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    assert!(s.text.contains("out vec4 c;"), "{}", s.text);
    assert!(!s.text.contains("#error"), "{}", s.text);
    if let Some(Err(e)) = glslang_accepts(&s) {
        panic!("{e}");
    }
    // The course's files read 150 as well.
    let fs = "#version 150\nout vec4 c;\nvoid main() { c = vec4(float(__VERSION__) / 150.0); }\n";
    let (s, _, _) = adapt_stage(&source(Stage::Fragment, fs), &AdaptOptions::default()).unwrap();
    assert!(s.text.contains("float( 150 )"), "{}", s.text);
}

#[test]
fn own_uniform_blocks_compile_as_std140_in_set_1() {
    let fs = "#version 150\nlayout(packed) uniform;\nlayout(shared) uniform A { vec4 a; };\nuniform B { vec4 b; } bs[2];\nlayout(std140, row_major) uniform C { mat4 m; };\nout vec4 c;\nvoid main() { c = a + bs[1].b + m[0]; }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    assert!(
        s.text
            .contains("layout(set = 1, binding = 0, std140) uniform A"),
        "{}",
        s.text
    );
    assert!(
        s.text
            .contains("layout(std140, set = 1, binding = 1) uniform B"),
        "{}",
        s.text
    );
    assert!(
        s.text
            .contains("layout(set = 1, binding = 2, std140, row_major) uniform C"),
        "{}",
        s.text
    );
    assert!(s.text.contains("layout(std140) uniform;"), "{}", s.text);
    if let Some(Err(e)) = glslang_accepts(&s) {
        panic!("{e}");
    }
    // A block in both stages has one binding.
    let vs = "#version 150\nuniform B { vec4 b; };\nuniform A { vec4 a; };\nvoid main() { gl_Position = a + b; }\n";
    let fs = "#version 150\nuniform B { vec4 b; };\nout vec4 c;\nvoid main() { c = b; }\n";
    let p = free_pair(vs, fs).unwrap();
    assert!(
        p.vertex.text.contains("binding = 1) uniform B"),
        "{}",
        p.vertex.text
    );
    assert!(
        p.fragment.text.contains("binding = 1) uniform B"),
        "{}",
        p.fragment.text
    );
}

#[test]
fn frag_coord_conventions_are_emulated() {
    let fs = "#version 150\nlayout(pixel_center_integer) in vec4 gl_FragCoord;\nout vec4 c;\nvoid main() { c = gl_FragCoord.xyzz; }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    assert!(!s.text.contains("pixel_center_integer"), "{}", s.text);
    assert!(
        s.text
            .contains("(gl_FragCoord - vec4(0.5, 0.5, 0.0, 0.0)).xyzz"),
        "{}",
        s.text
    );
    naga_accepts(&s).unwrap();
    if let Some(Err(e)) = glslang_accepts(&s) {
        panic!("{e}");
    }
}

#[test]
fn origin_upper_left_reads_y_from_the_top_row() {
    let fs = "#version 150\nlayout(origin_upper_left) in vec4 gl_FragCoord;\nout vec4 c;\nvoid main() { c = gl_FragCoord; }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    assert!(
        s.text.contains(
            "vec4(gl_FragCoord.x, shadelab_viewport_size.y - gl_FragCoord.y, gl_FragCoord.zw)"
        ),
        "{}",
        s.text
    );
    naga_accepts(&s).unwrap();
    // Both conventions: whole-number centres, counted from the top.
    let both = fs.replace(
        "origin_upper_left",
        "origin_upper_left, pixel_center_integer",
    );
    let s = free_stage(Stage::Fragment, &both).unwrap();
    assert!(
        s.text.contains("vec4(gl_FragCoord.x - 0.5, shadelab_viewport_size.y - gl_FragCoord.y - 0.5, gl_FragCoord.zw)"),
        "{}",
        s.text
    );
    naga_accepts(&s).unwrap();
}

#[test]
fn deep_expressions_are_refused_at_their_line() {
    let sum = format!("float x = 1.0{};", " + 0.0".repeat(10_000));
    let parens = format!("float x = {}1.0{};", "(".repeat(10_000), ")".repeat(10_000));
    for body in [sum, parens] {
        let fs = format!("#version 150\nout vec4 c;\nvoid main() {{\n{body}\nc = vec4(x); }}\n");
        let e = adapt_stage(&source(Stage::Fragment, &fs), &AdaptOptions::default()).unwrap_err();
        assert!(e[0].message.contains("too deep"), "{e:?}");
        assert_eq!(e[0].line, Some(4));
    }
}

#[test]
fn a_non_ascii_letter_is_named() {
    let fs = "#version 150\nout vec4 c;\nvoid main() { float grün = 1.0; c = vec4(grün); }\n";
    let e = adapt_stage(&source(Stage::Fragment, fs), &AdaptOptions::default()).unwrap_err();
    assert!(
        e[0].message.contains("`ü` is not a character GLSL allows"),
        "{e:?}"
    );
    // Columns count bytes, as the compilers' do.
    assert_eq!((e[0].line, e[0].column), (Some(3), Some(23)));
}

#[test]
fn a_misspelt_framework_matrix_is_an_error_and_a_near_name_a_warning() {
    let vs = VS
        .replace(
            "uniform mat4 ModelViewProjection;",
            "uniform mat4 ModelViewProjektion;",
        )
        .replace("ModelViewProjection *", "ModelViewProjektion *");
    let e = errors(&vs, FS);
    assert!(
        e[0].message.contains("`mat4 ModelViewProjektion` is not a framework matrix (did you mean `ModelViewProjection`?)"),
        "{e:?}"
    );
    let fs = FS.replace(
        "uniform float shininess = 32.0;",
        "uniform vec3 light_directon;",
    );
    let p = ok_pair(VS, &fs);
    let w = warnings_of(&p);
    assert!(
        w.iter().any(|m| m.contains(
            "`light_directon` is one or two letters from the framework uniform `light_direction`"
        )),
        "{w:?}"
    );
}

#[test]
fn a_sampler_the_framework_does_not_bind_is_a_warning() {
    let fs = fs_with("uniform sampler2D tex;\nvoid main() { color = texture(tex, n.xy); }\n");
    let p = ok_pair(VS, &fs);
    let w = warnings_of(&p);
    assert!(
        w.iter()
            .any(|m| m.contains("sampler `tex` is not the framework's `texNormalMap`")),
        "{w:?}"
    );
}

#[test]
fn an_explicit_location_must_be_the_framework_one() {
    let ext = "#version 150\n#extension GL_ARB_explicit_attrib_location : require\n";
    let vs = VS
        .replace("#version 150\n", ext)
        .replace("in vec3 normal;", "layout(location = 1) in vec3 normal;");
    ok_pair(&vs, FS);
    let vs = VS.replace("#version 150\n", ext).replace(
        "in vec3 position;",
        "layout(location = 1) in vec3 position;",
    );
    let e = errors(&vs, FS);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].message
            .contains("`position` is at location 0 in the framework, not 1"),
        "{e:?}"
    );
}

#[test]
fn non_square_and_two_row_matrices_are_uniforms() {
    let fs = "#version 150\nuniform mat2 m;\nuniform mat2x3 n;\nuniform mat3x2 k = mat3x2(2.0);\nout vec4 c;\nvoid main() { c = vec4(m[1], n[0].xy) + vec4(k[2], 0.0, 0.0); }\n";
    let (s, iface, _) = adapt_stage(&source(Stage::Fragment, fs), &FREE).unwrap();
    let ty = |name: &str| {
        iface
            .uniforms
            .iter()
            .find(|u| u.name == name)
            .map(|u| (u.ty, u.block_name.clone()))
    };
    // std140 puts a two-row matrix's columns 16 bytes apart: it travels as
    // four rows, which naga can write, and is read back as declared.
    assert_eq!(ty("m"), Some((GlslType::Mat2, "m_u".to_string())));
    assert_eq!(ty("n"), Some((GlslType::Mat2x3, "n".to_string())));
    assert!(s.text.contains("mat2x4 m_u;"), "{}", s.text);
    assert!(s.text.contains("mat3x4 k_u;"), "{}", s.text);
    assert!(s.text.contains("vec4(mat2(m_u)[1]"), "{}", s.text);
    let k = iface.uniforms.iter().find(|u| u.name == "k").unwrap();
    assert_eq!(
        k.default,
        Some(vec![2.0, 0.0, 0.0, 2.0, 0.0, 0.0]),
        "column-major diagonal"
    );
    naga_accepts(&s).unwrap();
    if let Some(Err(e)) = glslang_accepts(&s) {
        panic!("{e}");
    }
    assert_eq!(GlslType::Mat2.std140_size_align(), (32, 16));
    assert_eq!(GlslType::Mat4x3.std140_size_align(), (64, 16));
    assert_eq!(GlslType::from_name("mat3x3"), Some(GlslType::Mat3));
    assert_eq!(GlslType::matrix(3, 2), Some(GlslType::Mat3x2));
}

#[test]
fn front_color_links_the_stages_as_a_varying() {
    let vs = "void main() { gl_Position = gl_Vertex; gl_FrontColor = gl_Color; }\n";
    let fs = "void main() { gl_FragColor = gl_Color; }\n";
    let p = free_pair(vs, fs).unwrap();
    // The vertex stage reads the attribute gl_Color and writes the varying;
    // the fragment stage's gl_Color is that varying.
    assert_eq!(
        locations(&p.declared.vertex_inputs),
        [("gl_Vertex", 0), ("gl_Color", 1)]
    );
    assert_eq!(locations(&p.declared.varyings), [("gl_FrontColor", 0)]);
    assert!(
        p.vertex
            .text
            .contains("layout(location = 0) out vec4 shadelab_FrontColor;"),
        "{}",
        p.vertex.text
    );
    assert!(
        p.vertex
            .text
            .contains("shadelab_FrontColor = shadelab_Color;"),
        "{}",
        p.vertex.text
    );
    assert!(
        p.fragment
            .text
            .contains("layout(location = 0) in vec4 shadelab_FrontColor;"),
        "{}",
        p.fragment.text
    );
    assert!(
        p.fragment.text.contains("= shadelab_FrontColor;"),
        "{}",
        p.fragment.text
    );
    both_compile(&p);
}

#[test]
fn matrix_comp_mult_takes_non_square_matrices() {
    let fs = "#version 120\nuniform mat2x3 a;\nuniform mat2x3 b;\nvoid main() { mat2x3 m = matrixCompMult(a, b); gl_FragColor = vec4(m[0], 1.0); }\n";
    let s = free_stage(Stage::Fragment, fs).unwrap();
    assert!(
        s.text
            .contains("mat2x3 shadelab_matrixCompMult(mat2x3 a, mat2x3 b)"),
        "{}",
        s.text
    );
    naga_accepts(&s).unwrap();
    if let Some(Err(e)) = glslang_accepts(&s) {
        panic!("{e}");
    }
}

#[test]
fn a_sampler_is_no_out_parameter_and_no_return_value() {
    let s = "struct foo { float x; sampler2D tex; };\n";
    for f in [
        "void f(out foo p) {}",
        "void f(inout sampler2D t) {}",
        "foo f() { foo r; return r; }",
    ] {
        let fs = format!("{s}{f}\nvoid main() {{ gl_FragColor = vec4(1.0); }}\n");
        let e = free_stage(Stage::Fragment, &fs).unwrap_err();
        assert!(e[0].message.contains("sampler"), "{f}: {e:?}");
        assert_eq!(e[0].line, Some(2), "{f}");
    }
    let fs = format!("{s}uniform foo u;\nvec4 f(in foo p) {{ return texture2D(p.tex, vec2(p.x)); }}\nvoid main() {{ gl_FragColor = f(u); }}\n");
    free_stage(Stage::Fragment, &fs).unwrap_or_else(|e| panic!("{e:?}"));
}
