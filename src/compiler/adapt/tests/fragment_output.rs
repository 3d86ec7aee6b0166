//! The adapter's rules for fragment output.

use super::*;

#[test]
fn gl_frag_color_becomes_a_declared_output_with_a_warning() {
    let fs = "#version 150\nin vec3 n;\nvoid main() {\n  gl_FragColor = vec4(n, 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    assert!(p
        .fragment
        .text
        .contains("layout(location = 0) out vec4 shadelab_FragColor;"));
    assert!(p
        .fragment
        .text
        .contains("shadelab_FragColor = vec4(n, 1.0);"));
    assert!(warned(&p, "`gl_FragColor` is deprecated"));
    assert_eq!(
        p.fragment.original_names("`shadelab_FragColor` is bad"),
        "`gl_FragColor` is bad"
    );
    both_compile(&p);
}

#[test]
fn vec3_output_and_bad_outputs() {
    let p = ok_pair(
        VS,
        &FS.replace("out vec4 color;", "out vec3 color;")
            .replace("color = vec4(", "color = vec3(")
            .replace(", 1.0);", ");"),
    );
    assert_eq!(p.declared.fragment_output.ty, GlslType::Vec3);
    assert!(p
        .fragment
        .text
        .contains("layout(location = 0) out vec3 color;"));
    let e = errors(
        VS,
        &FS.replace("out vec4 color;", "out vec4 color;\nout vec4 extra;"),
    );
    assert!(e[0].message.contains("2 outputs"));
    let e = errors(VS, &FS.replace("out vec4 color;", "out float color;"));
    assert!(e[0].message.contains("`vec3` or `vec4`"));
    let e = errors(VS, "#version 150\nin vec3 n;\nvoid main() {}\n");
    assert!(
        e[0].message.contains("no colour output"),
        "{}",
        e[0].message
    );
    // The same rules for a fragment file checked alone.
    let alone = adapt_stage(
        &source(
            Stage::Fragment,
            &FS.replace("out vec4 color;", "out vec2 color;"),
        ),
        &AdaptOptions::default(),
    )
    .unwrap_err();
    assert!(
        alone[0].message.contains("`vec3` or `vec4`"),
        "{}",
        alone[0].message
    );
}
