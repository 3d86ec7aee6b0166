//! Struct uniforms under the free interface: block members whose definitions
//! come before the block in both stages, initialisers as the leaves'
//! defaults; structs holding samplers or bools, and any struct under the
//! framework interface, stay refused.

use super::*;

const VS: &str = "#version 120\nvoid main() { gl_Position = gl_Vertex; }\n";

#[test]
fn struct_uniforms_are_block_members_after_their_definitions() {
    let fs = "#version 120\nstruct In { float f; vec2 g[2]; };\n\
              struct S { vec4 v; // note\n In inner; };\nuniform S s;\nuniform S t[2];\n\
              void main() { gl_FragColor = s.v * t[1].inner.g[0].x; }\n";
    let p = free_pair(VS, fs).unwrap();
    let s = p.declared.uniforms.iter().find(|u| u.name == "t").unwrap();
    assert_eq!(s.array, Some(2));
    assert_eq!(s.structure.as_ref().map(|t| t.name.as_str()), Some("S"));
    for text in [&p.vertex.text, &p.fragment.text] {
        contains(block_line(text), "S s; S t[2];");
        let header = text
            .lines()
            .find(|l| l.contains("ShadelabUniforms"))
            .unwrap();
        let (inner, outer) = (
            header.find("struct In").unwrap(),
            header.find("struct S").unwrap(),
        );
        assert!(inner < outer && outer < header.find("ShadelabUniforms").unwrap());
        // The stage's own definition went; the header's is the only one.
        assert_eq!(text.matches("struct S").count(), 1, "{text}");
    }
    both_compile(&p);
}

#[test]
fn struct_initialisers_are_defaults_leaf_after_leaf() {
    let fs = "#version 120\nstruct In { int i; vec2 g[2]; };\nstruct S { float f; In inner; };\n\
              uniform S s = S(1, In(3, vec2[2](vec2(0.5), vec2(1.0, 2.0))));\n\
              uniform In t[2] = In[](In(-1, vec2[](vec2(0.0), vec2(1.0))), In(2, vec2[2](vec2(3.0), vec2(4.0))));\n\
              void main() { gl_FragColor = vec4(s.f, s.inner.g[1], t[1].g[0].x); }\n";
    let p = free_pair(VS, fs).unwrap();
    let u = |name: &str| p.declared.uniforms.iter().find(|u| u.name == name).unwrap();
    assert_eq!(u("s").default, Some(vec![1.0, 3.0, 0.5, 0.5, 1.0, 2.0]));
    let t = vec![-1.0, 0.0, 0.0, 1.0, 1.0, 2.0, 3.0, 3.0, 4.0, 4.0];
    assert_eq!((u("t").array, u("t").default.clone()), (Some(2), Some(t)));
    contains(block_line(&p.fragment.text), "S s; In t[2];");
    both_compile(&p);
}

#[test]
fn struct_initialisers_of_the_wrong_shape_are_refused() {
    for init in [
        "S(1.0)",
        "S(1.0, 2)",
        "S(1.0, 2.5, vec4(0.0))",
        "S(1.0, 2, vec4(0.0), 3.0)",
        "T(1.0, 2, vec4(0.0))",
        "S(1.0, f(2), vec4(0.0))",
    ] {
        let fs = format!(
            "#version 120\nstruct S {{ float f; int i; vec4 v; }};\nuniform S s = {init};\n\
             void main() {{ gl_FragColor = s.v; }}\n"
        );
        let errors = free_pair(VS, &fs).unwrap_err();
        assert!(
            errors.iter().any(|e| e
                .message
                .contains("initialiser of uniform `s` is not a constant `S`")),
            "{init}: {errors:?}"
        );
    }
}

#[test]
fn sampler_members_are_texture_bindings_of_their_own() {
    let fs = "#version 110\nstruct In { vec4 c; sampler2D tex; };\n\
              struct S { vec4 v; In inner; sampler2D sampler[2]; };\nuniform S s;\nvarying vec2 uv;\n\
              vec4 f(in S p, vec2 at) { return texture2D(p.inner.tex, at) * p.inner.c + p.v; }\n\
              vec4 g(sampler2D t) { return texture2D(t, uv); }\n\
              void main() { gl_FragColor = f(s, uv) + g(s.sampler[1]) + texture2D(s.sampler[0], uv); }\n";
    let vs = "#version 110\nvarying vec2 uv;\nvoid main() { uv = gl_Vertex.xy; gl_Position = gl_Vertex; }\n";
    let p = free_pair(vs, fs).unwrap();
    assert_eq!(
        texture_names(&p),
        ["s.inner.tex", "s.sampler[0]", "s.sampler[1]"]
    );
    let text = &p.fragment.text;
    // The block's structs keep the data members only.
    contains(text, "struct In { vec4 c; };");
    contains(text, "struct S { vec4 v; In inner; };");
    contains(text, "uniform texture2D s_inner_tex;");
    contains(text, "uniform sampler s_sampler_1_sampler;");
    // A struct parameter takes its samplers after it; the call passes them.
    contains(
        text,
        "in S p, texture2D p_inner_tex, sampler p_inner_tex_sampler, texture2D p_sampler_0, \
         sampler p_sampler_0_sampler, texture2D p_sampler_1, sampler p_sampler_1_sampler, vec2 at",
    );
    contains(
        text,
        "texture(sampler2D(p_inner_tex, p_inner_tex_sampler), at)",
    );
    contains(
        text,
        "f(s, s_inner_tex, s_inner_tex_sampler, s_sampler_0, s_sampler_0_sampler, s_sampler_1, \
         s_sampler_1_sampler, uv)",
    );
    contains(text, "g(s_sampler_1, s_sampler_1_sampler)");
    contains(
        text,
        "texture(sampler2D(s_sampler_0, s_sampler_0_sampler), uv)",
    );
    both_compile(&p);
}

#[test]
fn structs_it_cannot_carry_stay_refused() {
    for decl in [
        "struct S { sampler2D t; }; uniform S s;",
        "struct S { bool b; }; uniform S s;",
    ] {
        let fs = format!("#version 120\n{decl}\nvoid main() {{ gl_FragColor = vec4(0.0); }}\n");
        let errors = free_pair(VS, &fs).unwrap_err();
        assert!(
            errors.iter().any(|e| e.message.contains("has type `S`")),
            "{decl}: {errors:?}"
        );
    }
    // Samplers take no initialiser, and arrays of such structs no binding.
    for (decl, message) in [
        ("uniform S s = S(1.0);", "initialiser of uniform `s`"),
        ("uniform S s[2];", "array of structs holding samplers"),
    ] {
        let fs = format!(
            "#version 120\nstruct S {{ float f; sampler2D t; }};\n{decl}\n\
             void main() {{ gl_FragColor = vec4(0.0); }}\n"
        );
        let errors = free_pair(VS, &fs).unwrap_err();
        assert!(errors[0].message.contains(message), "{decl}: {errors:?}");
    }
}

#[test]
fn the_framework_interface_refuses_struct_uniforms() {
    let fs = "#version 150\nstruct S { float f; };\nuniform S s;\nout vec4 c;\n\
              void main() { c = vec4(s.f); }\n";
    let vs =
        "#version 150\nin vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n";
    let opts = AdaptOptions::default();
    let errors = adapt_pair(
        &source(Stage::Vertex, vs),
        &source(Stage::Fragment, fs),
        &opts,
    )
    .unwrap_err();
    assert!(errors.iter().any(|e| e.message.contains("has type `S`")));
}

#[test]
fn a_struct_member_array_of_samplers_is_one_pair_per_element() {
    let vs = "#version 110\nvarying vec4 texcoords;\nvoid main() { gl_Position = gl_Vertex; texcoords = gl_Vertex; }\n";
    let fs = "#version 110\nvarying vec4 texcoords;\nstruct S {\n\tfloat f;\n\tsampler2D tex[1];\n};\nuniform S s;\nvec4 foo(in S foo_s, vec4 foo_texcoords)\n{\n\treturn texture2D(foo_s.tex[0], foo_texcoords.xy) * foo_s.f;\n}\nvoid main()\n{\n\tgl_FragColor = foo(s, texcoords);\n}\n";
    let p = free_pair(vs, fs).unwrap();
    contains(&p.fragment.text, "uniform texture2D s_tex_0;");
    contains(
        &p.fragment.text,
        "foo(s, s_tex_0, s_tex_0_sampler, texcoords)",
    );
    both_compile(&p);
}
