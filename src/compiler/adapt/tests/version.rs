//! The adapter's rules for version.

use super::*;

#[test]
fn other_versions_are_refused_saying_150_is_expected() {
    let e = errors(&VS.replace("150", "330"), FS);
    assert_eq!(e.len(), 1);
    assert!(
        e[0].message.contains("GLSL 1.50 is expected"),
        "{}",
        e[0].message
    );
    assert_eq!((e[0].line, e[0].column), (Some(1), Some(10)));
    assert_eq!(e[0].file, PathBuf::from("vsTest.txt"));
}

#[test]
fn missing_version_is_an_error() {
    let e = errors(&VS.replace("#version 150\n", ""), FS);
    assert!(e[0].message.contains("#version 150"), "{}", e[0].message);
}

#[test]
fn version_150_core_is_accepted() {
    let p = ok_pair(&VS.replace("150", "150 core"), FS);
    assert!(p.vertex.text.starts_with("#version 440\n"));
    both_compile(&p);
}

#[test]
fn vulkan_450_source_passes_through_unchanged() {
    let vs =
        "#version 450\nlayout(location = 0) in vec3 position;\nlayout(location = 3) out vec3 v;\n\
              void main() { v = position; gl_Position = vec4(position, 1.0); }\n";
    let fs =
        "#version 450\nlayout(location = 3) in vec3 v;\nlayout(location = 0) out vec4 color;\n\
              void main() { color = vec4(v, 1.0); }\n";
    let p = ok_pair(vs, fs);
    assert_eq!(p.vertex.text, vs);
    assert_eq!(p.fragment.text, fs);
    // The declared interface is what the layouts say.
    assert_eq!(p.declared.varyings[0].location, 3);
    assert_eq!(p.declared.vertex_inputs[0].location, 0);
    both_compile(&p);
}
