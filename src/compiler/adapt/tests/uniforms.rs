//! The adapter's rules for uniforms.

use super::*;

#[test]
fn both_stages_declare_the_same_uniform_block() {
    let p = ok_pair(VS, FS);
    assert_eq!(block_line(&p.vertex.text), block_line(&p.fragment.text));
    assert_eq!(
        block_line(&p.vertex.text),
        "layout(std140, set = 0, binding = 0) uniform ShadelabUniforms { mat4 ModelViewProjection; \
         mat3 NormalMatrix; vec3 light_direction; float shininess; };"
    );
    // The loose declarations and their initialisers are gone.
    assert!(!p.fragment.text.contains("32.0"));
    assert!(!p.fragment.text.contains("uniform float"));
}

#[test]
fn adapted_text_keeps_the_line_structure() {
    let p = ok_pair(VS, FS);
    assert_eq!(p.vertex.text.lines().count(), VS.lines().count());
    assert_eq!(p.fragment.text.lines().count(), FS.lines().count());
    for line in 1..=VS.lines().count() {
        assert_eq!(p.vertex.source_map.line_to_original(line), line);
    }
}

#[test]
fn a_uniform_with_two_types_is_a_link_error_naming_both_places() {
    let vs = VS.replace(
        "uniform mat3 NormalMatrix;",
        "uniform mat3 NormalMatrix;\nuniform vec3 tint;",
    );
    let fs = FS.replace(
        "uniform vec3 light_direction;",
        "uniform vec3 light_direction;\nuniform vec4 tint;",
    );
    let e = errors(&vs, &fs);
    let d = e
        .iter()
        .find(|d| d.message.contains("tint"))
        .expect("no link error");
    assert_eq!(d.origin, Origin::Link);
    assert!(
        d.message.contains("`vec3` in the vertex") && d.message.contains("`vec4` in the fragment"),
        "{}",
        d.message
    );
    assert_eq!(d.file, PathBuf::from("fsTest.txt"));
    assert_eq!(d.line, Some(3));
    assert_eq!(d.labels.len(), 1);
    assert_eq!(d.labels[0].file, PathBuf::from("vsTest.txt"));
    assert_eq!(&vs[d.labels[0].span.clone()], "tint");
}

#[test]
fn framework_uniform_with_the_wrong_type_lists_the_valid_ones() {
    let e = errors(
        &VS.replace("uniform mat3 NormalMatrix", "uniform mat4 NormalMatrix"),
        FS,
    );
    assert!(e[0].message.contains("`mat3`"), "{}", e[0].message);
    assert!(
        e[0].notes[0].contains("mat4 ModelView") && e[0].notes[0].contains("vec2 viewport_size")
    );
}

#[test]
fn user_uniform_defaults_are_parsed_and_missing_ones_warned() {
    let fs = fs_with(
        "uniform vec3 tint = vec3(1.0, 0.5, -0.25);\nuniform float k;\nuniform int steps = 4;\n\
         void main() { color = vec4(tint * k * float(steps) * n, 1.0); }\n",
    );
    let vs = "#version 150\nin vec3 position;\nout vec3 n;\nvoid main() { n = position; gl_Position = vec4(position, 1.0); }\n";
    let p = ok_pair(vs, &fs);
    let get = |name: &str| p.declared.uniforms.iter().find(|u| u.name == name).unwrap();
    assert_eq!(get("tint").default, Some(vec![1.0, 0.5, -0.25]));
    assert_eq!(get("k").default, None);
    assert_eq!(get("steps").default, Some(vec![4.0]));
    let w = warnings_of(&p);
    assert!(
        w.iter()
            .any(|m| m.contains("`k`") && m.contains("defaults to 0")),
        "{w:?}"
    );
    both_compile(&p);
}

#[test]
fn uniform_blocks_arrays_and_structs_are_refused() {
    let e = errors(
        VS,
        &fs_with("uniform Light { vec3 p; } light;\nvoid main() { color = vec4(light.p, 1.0); }\n"),
    );
    assert!(
        e[0].message.contains("uniform block `Light`"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].line, Some(4));
    let e = errors(
        VS,
        &fs_with("uniform vec3 lights[4];\nvoid main() { color = vec4(lights[0], 1.0); }\n"),
    );
    assert!(
        e[0].message.contains("`lights` is an array"),
        "{}",
        e[0].message
    );
    let e = errors(VS, &fs_with("struct L { vec3 p; };\nuniform L light;\nvoid main() { color = vec4(light.p, 1.0); }\n"));
    assert!(e[0].message.contains("has type `L`"), "{}", e[0].message);
}

#[test]
fn a_uniform_initialiser_that_is_not_constant_is_an_error() {
    let fs = fs_with("uniform float k = sin(1.0);\nvoid main() { color = vec4(k); }\n");
    let e = errors(VS, &fs);
    assert!(
        e[0].message.contains("initialiser of uniform `k`"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].line, Some(4));
}

#[test]
fn bool_uniforms_travel_as_uint() {
    let fs = fs_with(
        "uniform bool use_tint = true;\nuniform bvec2 flags;\n\
         void main() { color = vec4(n, 1.0); if (use_tint && flags.x) color.r = 1.0; }\n",
    );
    let p = ok_pair(VS, &fs);
    let block = block_line(&p.fragment.text);
    assert!(
        block.contains("uint use_tint_u;") && block.contains("uvec2 flags_u;"),
        "{block}"
    );
    assert!(
        p.fragment
            .text
            .contains("if (bool(use_tint_u) && bvec2(flags_u).x)"),
        "{}",
        p.fragment.text
    );
    let u = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "use_tint")
        .unwrap();
    assert_eq!(
        (u.ty, u.block_name.as_str(), u.default.clone()),
        (GlslType::Bool, "use_tint_u", Some(vec![1.0]))
    );
    assert_eq!(block_line(&p.vertex.text), block);
    both_compile(&p);
    // A parameter or local of the same name is the local's, not the uniform's.
    let fs = fs_with(
        "uniform bool flag = true;\nfloat pick(bool flag) { return flag ? 1.0 : 0.0; }\n\
         void main() { float a = pick(flag); { bool flag = false; a += float(flag); } color = vec4(a, float(flag), 0.0, 1.0); }\n",
    );
    let p = ok_pair(VS, &fs);
    let t = &p.fragment.text;
    contains(t, "float pick(bool flag) { return flag ? 1.0 : 0.0; }");
    contains(t, "float a = pick(bool(flag_u)); { bool flag = false; a += float(flag); } color = vec4(a, float(bool(flag_u))");
    both_compile(&p);
}
