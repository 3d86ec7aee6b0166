//! The preprocessor on the forms students write, each against what GLSL
//! (and Mesa's GL compiler, where GLSL leaves room) says.

use super::*;

fn pp(text: &str) -> Preprocessed {
    match preprocess(text) {
        Ok(p) => p,
        Err(e) => panic!("refused {text:?}: {e:?}"),
    }
}

/// The preprocessed text with runs of white space squeezed to one space, per line.
fn squeezed(text: &str) -> Vec<String> {
    pp(text)
        .text
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect()
}

fn refused(text: &str) -> String {
    match preprocess(text) {
        Ok(p) => panic!("accepted {text:?} as {:?}", p.text),
        Err(e) => e
            .iter()
            .filter(|p| !p.warning)
            .map(|p| p.message.clone())
            .collect::<Vec<_>>()
            .join("; "),
    }
}

#[test]
fn the_handouts_version_line_keeps_its_version_and_loses_its_comment() {
    let p = pp("#version 150      // GLSL version to use\nin vec3 position;\n");
    assert_eq!(
        squeezed("#version 150      // GLSL version to use\n"),
        ["#version 150"]
    );
    assert_eq!(p.version, 150);
    assert_eq!(
        p.text.len(),
        "#version 150      // GLSL version to use\nin vec3 position;\n".len()
    );
}

#[test]
fn a_comment_may_stand_before_version() {
    assert_eq!(squeezed("/* Lab 3 */ #version 150\n")[0], "#version 150");
    assert_eq!(
        pp("// a\n\n/* b\n c */\n#version 150 core // core\n").version,
        150
    );
}

#[test]
fn version_after_code_or_a_directive_is_refused() {
    assert!(refused("float x;\n#version 150\n").contains("must come first"));
    assert!(refused("#define A\n#version 150\n").contains("must come first"));
}

#[test]
fn lines_and_byte_places_are_kept() {
    let src = "#version 150\n#define A 1\n/* x\n y */ float a = A;\n#if 0\nnonsense here\n#endif\nfloat b;\n";
    let p = pp(src);
    assert_eq!(p.text.lines().count(), src.lines().count());
    let b = p.text.find("float b").unwrap();
    assert_eq!(p.map.to_source(b), src.find("float b").unwrap());
}

#[test]
fn object_like_macros_expand_where_used() {
    let lines = squeezed("#define NMAP texNormalMap\nvec4 c = texture(NMAP, uv);\n");
    assert_eq!(lines[1], "vec4 c = texture( texNormalMap , uv);");
}

#[test]
fn an_expansion_maps_to_its_use_and_names_its_definition() {
    let src = "#define KD kd\nfloat x = KD;\n";
    let p = pp(src);
    let at = p.text.find("kd").unwrap();
    let used = src.rfind("KD").unwrap();
    assert_eq!(p.map.to_source(at), used);
    let e = p.map.expansion_at(at).unwrap();
    assert_eq!(e.name, "KD");
    assert_eq!(&src[e.defined.clone()], "KD");
    assert_eq!(e.defined.start, 8);
    assert!(p.map.expansion_at(p.text.find("float").unwrap()).is_none());
}

#[test]
fn function_like_macros_take_arguments_across_lines() {
    let src = "#define SAT(x) clamp(x, 0.0, 1.0)\nfloat a = SAT(b +\n  c);\nfloat d;\n";
    let lines = squeezed(src);
    assert_eq!(lines[1], "float a = clamp ( b + c , 0.0 , 1.0 )");
    assert_eq!(
        lines[2], ";",
        "the argument's line stays a line, with what follows the call"
    );
    assert_eq!(lines[3], "float d;");
}

#[test]
fn a_function_like_name_without_arguments_is_a_name() {
    assert_eq!(squeezed("#define f(x) x\nfloat f;\n")[1], "float f;");
}

#[test]
fn rescanning_takes_arguments_from_the_source() {
    assert_eq!(
        squeezed("#define f(x) (x)\n#define g f\nfloat a = g(1.0);\n")[2],
        "float a = ( 1.0 ) ;"
    );
}

#[test]
fn a_self_referential_macro_stops() {
    assert_eq!(
        squeezed("#define x x + 1\nfloat y = x;\n")[1],
        "float y = x + 1 ;"
    );
    // `a` -> `b` -> `a`, which may not expand again: the text says `a`.
    assert_eq!(
        squeezed("#define a b\n#define b a\nfloat y = a;\n")[2],
        "float y = a;"
    );
}

#[test]
fn arguments_are_expanded_before_substitution_and_pasted_as_written() {
    let src = "#define N 3\n#define CAT(a, b) a ## b\n#define ID(a) a\nfloat CAT(x, N) = ID(N);\n";
    assert_eq!(squeezed(src)[3], "float xN = 3 ;");
}

#[test]
fn if_chooses_a_declaration_and_blanks_the_other() {
    let src = "#define BRIGHT 0\n#if BRIGHT\nuniform float gain = 2.0;\n#else\nuniform float gain = 0.5;\n#endif\n";
    let lines = squeezed(src);
    assert_eq!(lines, ["", "", "", "", "uniform float gain = 0.5;", ""]);
}

#[test]
fn conditions_read_defined_arithmetic_and_nesting() {
    let src = "#define A 2\n#if defined(A) && A * 2 == 4\n#ifdef B\nno;\n#elif !defined B || 0\nyes;\n#else\nno;\n#endif\n#endif\n";
    assert_eq!(
        squeezed(src)
            .into_iter()
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>(),
        ["yes;"]
    );
}

#[test]
fn inactive_branches_may_hold_anything() {
    let src = "#if 0\n#foo\n#error no\n#define GL_X 1\n§ garbage ' \" \n#endif\nfloat a;\n";
    assert_eq!(squeezed(src)[6], "float a;");
}

#[test]
fn elif_after_a_taken_branch_is_not_read() {
    assert_eq!(squeezed("#if 1\na;\n#elif 1/0\nb;\n#endif\n")[1], "a;");
}

#[test]
fn version_and_profile_macros() {
    let lines = squeezed(
        "#version 150\n#if __VERSION__ >= 150 && GL_core_profile\nfloat v = __VERSION__;\n#endif\n",
    );
    assert_eq!(lines[2], "float v = 150 ;");
    assert!(squeezed("#ifdef GL_ES\nprecision mediump float;\n#endif\nx;\n")[1].is_empty());
    let high = "#if GL_FRAGMENT_PRECISION_HIGH == 1\nyes;\n#endif\n";
    assert_eq!(squeezed(&format!("#version 130\n{high}"))[2], "yes;");
    assert_eq!(squeezed(&format!("#version 120\n{high}"))[2], "");
}

#[test]
fn line_and_line_directive() {
    let lines = squeezed("a = __LINE__;\n#line 20\nb = __LINE__;\n");
    assert_eq!(lines[0], "a = 1 ;");
    assert_eq!(lines[2], "b = 20 ;");
}

#[test]
fn extension_pragma_and_the_null_directive() {
    let lines = squeezed("#version 150\n#extension GL_ARB_explicit_attrib_location : enable // x\n#\n#pragma optimize(on)\n");
    assert_eq!(
        lines[1],
        "#extension GL_ARB_explicit_attrib_location : enable"
    );
    assert_eq!(lines[2], "");
    assert_eq!(lines[3], "#pragma optimize(on)");
}

#[test]
fn a_block_comment_on_a_define_line_continues_it() {
    assert_eq!(
        squeezed("#define A 1 /* open\n close */ + 2\nfloat a = A;\n")[2],
        "float a = 1 + 2 ;"
    );
}

#[test]
fn identical_redefinition_is_allowed_and_a_different_one_refused() {
    pp("#define A 1\n#define A  1\n");
    let e = preprocess("#define A 1\n#define A 2\n").unwrap_err();
    assert!(e[0].message.contains("redefined"));
    assert_eq!(e[0].related.as_ref().map(|r| r.0.clone()), Some(8..9));
    pp("#define A 1\n#undef A\n#define A 2\n");
}

#[test]
fn what_glsl_refuses() {
    assert!(refused("#error Not finished yet\n").contains("#error Not finished yet"));
    assert!(refused("#define GL_FOO 1\n").contains("reserved"));
    assert!(refused("#if 1/0\n#endif\n").contains("division by zero"));
    assert!(refused("#if 1\n").contains("no `#endif`"));
    assert!(refused("#if 1\n#else\n#else\n#endif\n").contains("after `#else`"));
    assert!(refused("#endif\n").contains("without `#if`"));
    assert!(refused("#foo\n").contains("unknown preprocessor directive"));
    assert!(refused("#if (1\n#endif\n").contains("`)`"));
    assert!(refused("#define F(a, b) a\nfloat x = F(1);\n")
        .contains("takes 2 arguments but is given 1"));
    assert!(refused("#define F(a) a\nfloat x = F(1;\n").contains("no closing"));
    assert!(refused("a /* open\n").contains("unterminated block comment"));
    assert!(refused("#define F(a, a) a\n").contains("named twice"));
    assert!(refused("#if 1 ? 1 : 0\n#endif\n").contains("unexpected"));
    assert!(refused("#define S(a) #a\n").contains("stringification"));
    assert!(refused("#line 40 + 2\n").contains("line number"));
    assert!(refused("#if 1\n#else X\n#endif\n").contains("nothing after"));
    assert!(refused("#if 1\n#endif X\n").contains("nothing after"));
    assert!(refused("#undef GL_core_profile\n").contains("reserved"));
    pp("#if 1\n#else // why\n#endif /* done */\n");
}

#[test]
fn an_exponential_macro_is_refused_not_expanded() {
    let mut src = String::from("#define A0 x\n");
    for k in 1..40 {
        src.push_str(&format!("#define A{k} A{} A{}\n", k - 1, k - 1));
    }
    src.push_str("float y = A39;\n");
    assert!(refused(&src).contains("grows past"));
}

#[test]
fn deeply_nested_calls_are_refused() {
    let src = format!(
        "#define F(x) x\nfloat y = {}1{};\n",
        "F(".repeat(1000),
        ")".repeat(1000)
    );
    assert!(refused(&src).contains("nested"));
}

#[test]
fn never_panics_on_fragments() {
    let pieces = [
        "#", "define", " ", "\n", "(", ")", ",", "A", "##", "if", "defined", "/*", "*/", "//",
        "\\\n", "1", "é", "\r\n", "elif", "else", "endif", "line", "x",
    ];
    let mut seed = 12345u64;
    for _ in 0..3000 {
        let mut s = String::new();
        for _ in 0..(seed % 40) {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            s.push_str(pieces[(seed >> 33) as usize % pieces.len()]);
        }
        if let Ok(p) = preprocess(&s) {
            for i in 0..=p.text.len() {
                assert!(p.map.to_source(i) <= s.len());
            }
            assert_eq!(
                p.text.matches('\n').count(),
                s.matches('\n').count(),
                "{s:?}"
            );
        }
    }
}

#[test]
fn a_backslash_newline_joins_even_a_name_and_later_lines_keep_their_place() {
    let src = "float Nor\\\nmal = 1.0;\n#define A(x) \\\r\n  (x + \\\n 1)\nfloat f = A(2);\n";
    let joined = join_line_continuations(src);
    assert_eq!(joined.len(), src.len());
    assert_eq!(joined.find("float f"), src.find("float f"));
    let lines = squeezed(src);
    assert_eq!(lines[0], "float Normal = 1.0;");
    assert_eq!(lines[lines.len() - 1], "float f = ( 2 + 1 ) ;");
    assert_eq!(lines.len(), src.lines().count());
}

#[test]
fn layout_is_a_qualifier_where_an_extension_brings_it() {
    let src = "#version 120\n#extension GL_ARB_explicit_attrib_location : enable\nlayout(location = 0) out vec4 c;\nfloat layout;\n";
    let lines = squeezed(src);
    assert_eq!(lines[2], "layout(location = 0) out vec4 c;");
    assert_eq!(lines[3], "float layout_;");
    let v130 = "#version 130\nlayout(location = 0) out vec4 c;\n";
    assert_eq!(squeezed(v130)[1], "layout(location = 0) out vec4 c;");
}
