//! The adapter's rules for varyings.

use super::*;

#[test]
fn varyings_get_locations_by_name_in_both_stages() {
    let vs = "#version 150\nin vec3 position;\nout vec2 uv;\nflat out int id;\nout mat3 frame;\nout vec3 a_first;\n\
              void main() { uv = position.xy; id = 1; frame = mat3(1.0); a_first = position; gl_Position = vec4(position, 1.0); }\n";
    let fs = "#version 150\nin vec3 a_first;\nin mat3 frame;\nflat in int id;\nin vec2 uv;\nout vec4 color;\n\
              void main() { color = vec4(frame * a_first + vec3(uv, float(id)), 1.0); }\n";
    let p = ok_pair(vs, fs);
    let locs = varying_locations(&p);
    assert_eq!(
        locs,
        [
            ("a_first", 0),
            ("frame[0]", 1),
            ("frame[1]", 2),
            ("frame[2]", 3),
            ("id", 4),
            ("uv", 5)
        ]
    );
    assert!(
        p.vertex
            .text
            .contains("layout(location = 4) flat out int id;"),
        "{}",
        p.vertex.text
    );
    assert!(
        p.fragment
            .text
            .contains("layout(location = 4) flat in int id;"),
        "{}",
        p.fragment.text
    );
    // naga cannot pass matrices between stages (not IO-shareable), so the
    // matrix travels as its three columns, at the locations it takes.
    assert!(p.fragment.text.contains("mat3 frame; layout(location = 1) in vec3 frame_c0; layout(location = 2) in vec3 frame_c1; layout(location = 3) in vec3 frame_c2;"), "{}", p.fragment.text);
    assert!(p
        .fragment
        .text
        .contains("void main() { frame = mat3(frame_c0, frame_c1, frame_c2);"));
    assert!(
        p.vertex
            .text
            .contains(" frame_c0 = frame[0]; frame_c1 = frame[1]; frame_c2 = frame[2]; }"),
        "{}",
        p.vertex.text
    );
    assert_eq!(p.declared.varyings[4].interpolation, "flat");
    both_compile(&p);
}

#[test]
fn legacy_varyings_work_with_a_warning() {
    let vs = VS.replace("out vec3 n;", "varying vec3 n;");
    let fs = FS.replace("in vec3 n;", "varying vec3 n;");
    let p = ok_pair(&vs, &fs);
    assert!(p.vertex.text.contains("layout(location = 0) out vec3 n;"));
    assert!(p.fragment.text.contains("layout(location = 0) in vec3 n;"));
    assert!(
        warnings_of(&p)
            .iter()
            .filter(|w| w.contains("`varying` is deprecated"))
            .count()
            == 2
    );
    both_compile(&p);
}

#[test]
fn interface_blocks_match_by_block_name() {
    let vs = "#version 150\nin vec3 position;\nout Data { vec3 normal; vec2 uv; } vo;\nout vec3 z;\n\
              void main() { vo.normal = position; vo.uv = position.xy; z = position; gl_Position = vec4(position, 1.0); }\n";
    let fs = "#version 150\nin Data { vec3 normal; vec2 uv; } fi;\nin vec3 z;\nout vec4 color;\n\
              void main() { color = vec4(fi.normal + z + vec3(fi.uv, 0.0), 1.0); }\n";
    let p = ok_pair(vs, fs);
    let locs = varying_locations(&p);
    assert_eq!(locs, [("Data.normal", 0), ("Data.uv", 1), ("z", 2)]);
    assert!(p.vertex.text.contains("layout(location = 0) out Data {"));
    assert!(p.fragment.text.contains("layout(location = 0) in Data {"));
    both_compile(&p);
}

#[test]
fn a_fragment_input_the_vertex_shader_never_writes_is_a_link_error() {
    let fs = FS
        .replace("in vec3 n;", "in vec3 n;\nin vec2 uv;")
        .replace("1.0);\n}", "uv.x);\n}");
    let e = errors(VS, &fs);
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].origin, Origin::Link);
    assert!(
        e[0].message.contains("`uv` is never written"),
        "{}",
        e[0].message
    );
    assert_eq!((e[0].line, e[0].column), (Some(5), Some(9)));
    assert_eq!(e[0].labels[0].file, PathBuf::from("vsTest.txt"));
}

#[test]
fn a_fragment_input_nothing_writes_or_reads_links_as_in_gl() {
    // GL links the pair: only a read of an unfed input is an error.
    let fs = FS.replace("in vec3 n;", "in vec3 n;\nflat in vec2 uv;");
    let p = ok_pair(VS, &fs);
    assert!(p.fragment.text.contains(" vec2 uv;"), "{}", p.fragment.text);
    assert!(
        !p.fragment.text.contains("in vec2 uv"),
        "{}",
        p.fragment.text
    );
    assert!(!varying_locations(&p).iter().any(|(n, _)| *n == "uv"));
    both_compile(&p);
}

#[test]
fn a_varying_type_mismatch_is_a_link_error_with_both_places() {
    let e = errors(VS, &FS.replace("in vec3 n;", "in vec4 n;"));
    assert!(
        e[0].message.contains("`vec3`") && e[0].message.contains("`vec4`"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].labels[0].file, PathBuf::from("vsTest.txt"));
    assert_eq!(&VS[e[0].labels[0].span.clone()], "n");
}

/// Each varying's name and the location the adapter gave it.
fn varying_locations(p: &AdaptedPair) -> Vec<(&str, u32)> {
    p.declared
        .varyings
        .iter()
        .map(|v| (v.name.as_str(), v.location))
        .collect()
}
