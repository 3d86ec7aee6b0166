//! The adapter's rules for source map.

use super::*;

#[test]
fn a_misplaced_token_is_found_at_its_original_line_and_column() {
    // Line 7, column 20: the stray `*`; the adapted text moves it (new header,
    // layout qualifiers), the map brings naga's position home.
    let fs = "#version 150\nuniform vec3 light_direction;\nuniform float shininess = 32.0;\nin vec3 n;\nout vec4 color;\n\
              void main() {\n    color = vec4(n, * 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let err = naga::front::glsl::Frontend::default()
        .parse(
            &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
            &p.fragment.text,
        )
        .expect_err("naga accepted a syntax error");
    let span = err.errors[0].meta.to_range().expect("naga gave no span");
    assert_eq!(&p.fragment.text[span.clone()], "*");
    let original = p.fragment.source_map.to_original(span.start);
    assert_eq!(&fs[original..original + 1], "*");
    assert_eq!(
        p.fragment.source_map.original_line_column(original),
        (7, 21)
    );
    let adapted_line = p.fragment.text[..span.start].matches('\n').count() + 1;
    assert_eq!(p.fragment.source_map.line_to_original(adapted_line), 7);
}

#[test]
fn every_adapted_byte_maps_inside_the_original() {
    let p = ok_pair(VS, FS);
    for s in [(&p.vertex, VS), (&p.fragment, FS)] {
        for i in 0..=s.0.text.len() {
            assert!(s.0.source_map.to_original(i) <= s.1.len());
        }
    }
    // Copied bytes map to the same bytes.
    let at = p.vertex.text.find("gl_Position").unwrap();
    assert_eq!(
        p.vertex.source_map.to_original(at),
        VS.find("gl_Position").unwrap()
    );
}
