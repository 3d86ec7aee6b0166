//! Struct uniforms under the free interface: block members whose definitions
//! come before the block in both stages; structs holding samplers, bools or
//! initialisers, and any struct under the framework interface, stay refused.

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
fn structs_it_cannot_carry_stay_refused() {
    for decl in [
        "struct S { sampler2D t; }; uniform S s;",
        "struct S { bool b; }; uniform S s;",
        "struct S { float f; }; uniform S s = S(1.0);",
    ] {
        let fs = format!("#version 120\n{decl}\nvoid main() {{ gl_FragColor = vec4(0.0); }}\n");
        let errors = free_pair(VS, &fs).unwrap_err();
        assert!(
            errors.iter().any(|e| e.message.contains("has type `S`")),
            "{decl}: {errors:?}"
        );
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
