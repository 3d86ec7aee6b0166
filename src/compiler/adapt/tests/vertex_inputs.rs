//! The adapter's rules for vertex inputs.

use super::*;

#[test]
fn vertex_inputs_get_the_fixed_locations() {
    let vs = "#version 150\nattribute vec2 texcoord;\nin vec3 position, color;\nout vec3 n;\n\
              void main() { n = color + vec3(texcoord, 0.0); gl_Position = vec4(position, 1.0); }\n";
    let p = ok_pair(vs, FS);
    let t = &p.vertex.text;
    contains(t, "layout(location = 4) in vec2 texcoord;");
    contains(
        t,
        "layout(location = 0) in vec3 position; layout(location = 2) in vec3 color;",
    );
    let locs = locations(&p.declared.vertex_inputs);
    assert_eq!(locs, [("position", 0), ("color", 2), ("texcoord", 4)]);
    assert!(warned(&p, "`attribute` is deprecated"));
    both_compile(&p);
}

#[test]
fn unknown_or_mistyped_vertex_inputs_list_the_valid_ones() {
    let e = errors(&VS.replace("in vec3 normal;", "in vec3 tangent;"), FS);
    assert!(e[0].message.contains("unknown vertex input `tangent`"));
    assert!(
        e[0].notes[0].contains("in vec3 position")
            && e[0].notes[0].contains("in vec2 in_parameter")
    );
    assert_eq!(e[0].line, Some(5));
    let e = errors(&VS.replace("in vec3 normal;", "in vec4 normal;"), FS);
    assert!(
        e[0].message.contains("must have type `vec3`, not `vec4`"),
        "{}",
        e[0].message
    );
}
