//! The adapter's rules, each on the adapted text and, where it matters, through
//! naga (parse + validate + SPIR-V out) and glslangValidator -V.

use super::*;
use crate::compiler::diagnostic::Severity;
use std::path::PathBuf;

fn source(stage: Stage, text: &str) -> ShaderSource {
    let name = match stage {
        Stage::Vertex => "vsTest.txt",
        Stage::Fragment => "fsTest.txt",
    };
    ShaderSource {
        path: PathBuf::from(name),
        bytes: text.as_bytes().to_vec(),
        stage,
    }
}

fn pair(vs: &str, fs: &str) -> Result<AdaptedPair, Vec<Diagnostic>> {
    adapt_pair(
        &source(Stage::Vertex, vs),
        &source(Stage::Fragment, fs),
        &AdaptOptions::default(),
    )
}

fn ok_pair(vs: &str, fs: &str) -> AdaptedPair {
    match pair(vs, fs) {
        Ok(p) => p,
        Err(e) => panic!("adapter refused the pair: {e:#?}"),
    }
}

fn errors(vs: &str, fs: &str) -> Vec<Diagnostic> {
    match pair(vs, fs) {
        Ok(p) => panic!(
            "adapter accepted the pair:\n{}\n---\n{}",
            p.vertex.text, p.fragment.text
        ),
        Err(e) => e,
    }
}

/// naga parses, validates and writes SPIR-V for the adapted text.
fn naga_accepts(stage: &AdaptedStage) -> Result<(), String> {
    let shader_stage = match stage.stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
    };
    let module = naga::front::glsl::Frontend::default()
        .parse(&naga::front::glsl::Options::from(shader_stage), &stage.text)
        .map_err(|e| format!("naga parse: {e:?}\n{}", stage.text))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| format!("naga validate: {e:?}\n{}", stage.text))?;
    let options = naga::back::spv::Options {
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage,
        entry_point: "main".into(),
    };
    // naga's SPIR-V writer panics on some inputs it validated; that is a failure here.
    std::panic::catch_unwind(|| {
        naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline))
    })
    .map_err(|_| format!("naga spv-out panicked\n{}", stage.text))?
    .map_err(|e| format!("naga spv-out: {e:?}\n{}", stage.text))?;
    Ok(())
}

/// glslangValidator -V accepts the adapted text; `None` where it is not installed.
fn glslang_accepts(stage: &AdaptedStage) -> Option<Result<(), String>> {
    use std::io::Write;
    let flag = match stage.stage {
        Stage::Vertex => "vert",
        Stage::Fragment => "frag",
    };
    let dir = tempfile::tempdir().ok()?;
    let out = dir.path().join("out.spv");
    let child = std::process::Command::new("glslangValidator")
        .args(["-V", "--stdin", "-S", flag, "-o"])
        .arg(&out)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(_) => {
            eprintln!("note: glslangValidator not found; skipping the glslang check");
            return None;
        }
    };
    child.stdin.take()?.write_all(stage.text.as_bytes()).ok()?;
    let output = child.wait_with_output().ok()?;
    Some(if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "glslang: {}\n{}",
            String::from_utf8_lossy(&output.stdout),
            stage.text
        ))
    })
}

fn both_compile(p: &AdaptedPair) {
    for s in [&p.vertex, &p.fragment] {
        if let Err(e) = naga_accepts(s) {
            panic!("{e}");
        }
        if let Some(Err(e)) = glslang_accepts(s) {
            panic!("{e}");
        }
    }
}

const VS: &str = "#version 150\n\
uniform mat4 ModelViewProjection;\n\
uniform mat3 NormalMatrix;\n\
in vec3 position;\n\
in vec3 normal;\n\
out vec3 n;\n\
void main() {\n\
    n = NormalMatrix * normal;\n\
    gl_Position = ModelViewProjection * vec4(position, 1.0);\n\
}\n";

const FS: &str = "#version 150\n\
uniform vec3 light_direction;\n\
uniform float shininess = 32.0;\n\
in vec3 n;\n\
out vec4 color;\n\
void main() {\n\
    color = vec4(vec3(max(dot(normalize(n), light_direction), 0.0)), 1.0);\n\
}\n";

#[test]
fn simple_pair_compiles_with_both_compilers() {
    let p = ok_pair(VS, FS);
    assert!(p.vertex.text.starts_with("#version 450\n"));
    both_compile(&p);
    let names: Vec<&str> = p
        .declared
        .uniforms
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "ModelViewProjection",
            "NormalMatrix",
            "light_direction",
            "shininess"
        ]
    );
    assert_eq!(p.declared.uniforms[3].default, Some(vec![32.0]));
    assert_eq!(p.declared.uniforms[3].source, UniformSource::User);
    assert_eq!(p.declared.uniforms[0].source, UniformSource::Framework);
    assert_eq!(p.declared.vertex_inputs[1].name, "normal");
    assert_eq!(p.declared.vertex_inputs[1].location, 1);
    assert_eq!(p.declared.fragment_output.name, "color");
    assert_eq!(p.declared.fragment_output.ty, GlslType::Vec4);
}

fn fs_with(body: &str) -> String {
    format!("#version 150\nin vec3 n;\nout vec4 color;\n{body}")
}

fn warnings_of(p: &AdaptedPair) -> Vec<String> {
    p.warnings
        .iter()
        .filter(|w| w.severity == Severity::Warning)
        .map(|w| w.message.clone())
        .collect()
}

// ---- version ----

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
    assert!(p.vertex.text.starts_with("#version 450\n"));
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

// ---- uniforms ----

fn block_line(text: &str) -> &str {
    let start = text.find("layout(std140").expect("no uniform block");
    let end = start + text[start..].find("};").unwrap() + 2;
    &text[start..end]
}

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
    assert!(
        t.contains("float pick(bool flag) { return flag ? 1.0 : 0.0; }"),
        "{t}"
    );
    assert!(t.contains("float a = pick(bool(flag_u)); { bool flag = false; a += float(flag); } color = vec4(a, float(bool(flag_u))"), "{t}");
    both_compile(&p);
}

// ---- samplers ----

#[test]
fn samplers_become_texture_and_sampler_pairs_with_every_use_rewritten() {
    let fs = "#version 150\nuniform sampler2D texNormalMap;\nuniform sampler2D albedo;\nin vec3 n;\nout vec4 color;\n\
              vec3 fetch(sampler2D s, vec2 uv) { return texture(s, uv).rgb; }\n\
              void main() {\n  vec3 a = texture2D(albedo, n.xy).rgb;\n  vec3 b = fetch(texNormalMap, n.xy);\n\
              ivec2 size = textureSize(albedo, 0);\n  color = vec4(a + b + vec3(size, 0), 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let t = &p.fragment.text;
    assert!(t.contains("layout(set = 0, binding = 1) uniform texture2D texNormalMap; layout(set = 0, binding = 2) uniform sampler texNormalMap_sampler;"), "{t}");
    assert!(
        t.contains("layout(set = 0, binding = 3) uniform texture2D albedo;"),
        "{t}"
    );
    assert!(
        t.contains("texture(sampler2D(albedo, albedo_sampler), n.xy)"),
        "{t}"
    );
    assert!(
        t.contains("fetch(texNormalMap, texNormalMap_sampler, n.xy)"),
        "{t}"
    );
    assert!(t.contains("vec3 fetch(texture2D s, sampler s_sampler, vec2 uv) { return texture(sampler2D(s, s_sampler), uv).rgb; }"), "{t}");
    assert!(
        t.contains("textureSize(sampler2D(albedo, albedo_sampler), 0)"),
        "{t}"
    );
    assert_eq!(p.declared.textures.len(), 2);
    assert_eq!(
        (
            p.declared.textures[1].texture_binding,
            p.declared.textures[1].sampler_binding
        ),
        (3, 4)
    );
    assert!(warnings_of(&p)
        .iter()
        .any(|w| w.contains("`texture2D` is deprecated")));
    both_compile(&p);
}

#[test]
fn samplers_of_both_stages_share_bindings() {
    let vs = VS.replace("uniform mat3 NormalMatrix;", "uniform mat3 NormalMatrix;\nuniform sampler2D height;")
        .replace("gl_Position = ModelViewProjection * vec4(position, 1.0);", "gl_Position = ModelViewProjection * vec4(position + texture(height, position.xy).r, 1.0);");
    let fs = FS
        .replace(
            "uniform vec3 light_direction;",
            "uniform sampler2D albedo;\nuniform sampler2D height;\nuniform vec3 light_direction;",
        )
        .replace(
            "1.0);\n}",
            "1.0) * texture(albedo, n.xy) * texture(height, n.xy);\n}",
        );
    let p = ok_pair(&vs, &fs);
    let names: Vec<(&str, u32)> = p
        .declared
        .textures
        .iter()
        .map(|t| (t.name.as_str(), t.texture_binding))
        .collect();
    assert_eq!(names, [("height", 1), ("albedo", 3)]);
    assert!(p
        .vertex
        .text
        .contains("binding = 3) uniform texture2D albedo;"));
    assert!(p
        .fragment
        .text
        .contains("binding = 1) uniform texture2D height;"));
    both_compile(&p);
}

#[test]
fn a_uniform_of_the_other_stage_does_not_clash_with_a_global_here() {
    // The fragment uniform `tint` shares its name with a vertex global: the
    // vertex stage's copy of the block gives that member a private name.
    let vs = VS
        .replace("out vec3 n;", "out vec3 n;\nvec3 tint = vec3(1.0);")
        .replace(
            "n = NormalMatrix * normal;",
            "n = NormalMatrix * normal * tint;",
        );
    let fs = FS
        .replace(
            "uniform float shininess = 32.0;",
            "uniform vec3 tint = vec3(0.5);",
        )
        .replace("light_direction), 0.0)", "light_direction), 0.0) * tint");
    let p = ok_pair(&vs, &fs);
    assert!(
        block_line(&p.vertex.text).contains("vec3 shadelab_unused_tint;"),
        "{}",
        p.vertex.text
    );
    assert!(block_line(&p.fragment.text).contains("vec3 tint;"));
    both_compile(&p);
}

#[test]
fn cube_and_shadow_samplers_are_split_too() {
    let fs = fs_with(
        "uniform samplerCube sky;\nuniform sampler2DShadow shadow;\n\
         void main() { color = texture(sky, n) * texture(shadow, vec3(n.xy, 0.5)); }\n",
    );
    let p = ok_pair(VS, &fs);
    assert!(p.fragment.text.contains("uniform textureCube sky;"));
    assert!(p
        .fragment
        .text
        .contains("uniform samplerShadow shadow_sampler;"));
    assert!(p
        .fragment
        .text
        .contains("texture(sampler2DShadow(shadow, shadow_sampler), vec3(n.xy, 0.5))"));
    both_compile(&p);
}

// ---- vertex inputs ----

#[test]
fn vertex_inputs_get_the_fixed_locations() {
    let vs = "#version 150\nattribute vec2 texcoord;\nin vec3 position, color;\nout vec3 n;\n\
              void main() { n = color + vec3(texcoord, 0.0); gl_Position = vec4(position, 1.0); }\n";
    let p = ok_pair(vs, FS);
    let t = &p.vertex.text;
    assert!(t.contains("layout(location = 4) in vec2 texcoord;"), "{t}");
    assert!(
        t.contains("layout(location = 0) in vec3 position; layout(location = 2) in vec3 color;"),
        "{t}"
    );
    let locs: Vec<(&str, u32)> = p
        .declared
        .vertex_inputs
        .iter()
        .map(|b| (b.name.as_str(), b.location))
        .collect();
    assert_eq!(locs, [("position", 0), ("color", 2), ("texcoord", 4)]);
    assert!(warnings_of(&p)
        .iter()
        .any(|w| w.contains("`attribute` is deprecated")));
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

// ---- varyings ----

#[test]
fn varyings_get_locations_by_name_in_both_stages() {
    let vs = "#version 150\nin vec3 position;\nout vec2 uv;\nflat out int id;\nout mat3 frame;\nout vec3 a_first;\n\
              void main() { uv = position.xy; id = 1; frame = mat3(1.0); a_first = position; gl_Position = vec4(position, 1.0); }\n";
    let fs = "#version 150\nin vec3 a_first;\nin mat3 frame;\nflat in int id;\nin vec2 uv;\nout vec4 color;\n\
              void main() { color = vec4(frame * a_first + vec3(uv, float(id)), 1.0); }\n";
    let p = ok_pair(vs, fs);
    let locs: Vec<(&str, u32)> = p
        .declared
        .varyings
        .iter()
        .map(|v| (v.name.as_str(), v.location))
        .collect();
    assert_eq!(locs, [("a_first", 0), ("frame", 1), ("id", 4), ("uv", 5)]);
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
    assert!(p
        .fragment
        .text
        .contains("layout(location = 1) in mat3 frame;"));
    assert_eq!(p.declared.varyings[2].interpolation, "flat");
    // naga cannot pass matrices between stages (not IO-shareable); glslang can,
    // and the driver falls back to it.
    for s in [&p.vertex, &p.fragment] {
        if let Some(Err(e)) = glslang_accepts(s) {
            panic!("{e}");
        }
    }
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
    let locs: Vec<(&str, u32)> = p
        .declared
        .varyings
        .iter()
        .map(|v| (v.name.as_str(), v.location))
        .collect();
    assert_eq!(locs, [("Data.normal", 0), ("Data.uv", 1), ("z", 2)]);
    assert!(p.vertex.text.contains("layout(location = 0) out Data {"));
    assert!(p.fragment.text.contains("layout(location = 0) in Data {"));
    both_compile(&p);
}

#[test]
fn a_fragment_input_the_vertex_shader_never_writes_is_a_link_error() {
    let fs = FS.replace("in vec3 n;", "in vec3 n;\nin vec2 uv;");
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

// ---- fragment output ----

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
    assert!(warnings_of(&p)
        .iter()
        .any(|w| w.contains("`gl_FragColor` is deprecated")));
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

// ---- naga's gaps ----

fn gap_pair(fs_body: &str) -> AdaptedPair {
    ok_pair(VS, &fs_with(fs_body))
}

#[test]
fn modf_becomes_a_helper_that_assigns_the_whole_part() {
    let p = gap_pair(
        "void main() { float whole; float f = modf(n.x * 3.0, whole); vec3 w3; vec3 f3 = modf(n, w3); \
         color = vec4(f, whole, f3.x + w3.y, 1.0); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains(
            "float shadelab_modf(float x, out float i) { i = trunc(x); return x - trunc(x); }"
        ),
        "{t}"
    );
    assert!(t.contains("shadelab_modf(n.x * 3.0, whole)") && t.contains("shadelab_modf(n, w3)"));
    assert!(p
        .fragment
        .renames
        .contains(&("shadelab_modf".into(), "modf".into())));
    both_compile(&p);
}

#[test]
fn matrix_comp_mult_becomes_a_helper() {
    let p = gap_pair("void main() { mat3 m = matrixCompMult(mat3(2.0), mat3(n, n, n)); color = vec4(m[0], 1.0); }\n");
    let t = &p.fragment.text;
    assert!(t.contains("mat3 shadelab_matrixCompMult(mat3 a, mat3 b) { return mat3(a[0] * b[0], a[1] * b[1], a[2] * b[2]); }"), "{t}");
    assert!(t.contains("mat3 m = shadelab_matrixCompMult(mat3(2.0), mat3(n, n, n));"));
    both_compile(&p);
}

#[test]
fn non_constant_global_initialisers_move_to_the_start_of_main() {
    let fs = "#version 150\nuniform vec3 light_direction;\nin vec3 n;\nout vec4 color;\n\
              vec3 L = normalize(light_direction);\nconst float k = 0.5;\nfloat a = 2.0, b = L.x * k;\n\
              void main() {\n  color = vec4(L * a * b, 1.0);\n}\n";
    let p = ok_pair(VS, fs);
    let t = &p.fragment.text;
    assert!(
        t.contains("vec3 L;\nconst float k = 0.5;\nfloat a = 2.0, b;\n"),
        "{t}"
    );
    assert!(
        t.contains("void main() { L = normalize(light_direction); b = L.x * k;\n"),
        "{t}"
    );
    // The moved text maps back to where the student wrote it.
    let moved = t.find("normalize").unwrap();
    assert_eq!(
        p.fragment.source_map.to_original(moved),
        fs.find("normalize").unwrap()
    );
    both_compile(&p);
}

#[test]
fn and_and_or_with_a_user_function_on_the_right_short_circuit() {
    let p = gap_pair(
        "float hits = 0.0;\nbool probe(float x) { hits += 1.0; return x > 0.0; }\n\
         void main() { bool a = n.x > 0.5 && probe(n.y); bool b = n.y < 0.0 || !a && probe(n.z);\n\
         bool c = n.x > 0.0 && n.y > 0.0; color = vec4(float(a), float(b), float(c), hits); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains("bool a = ((n.x > 0.5) ? (probe(n.y)) : false);"),
        "{t}"
    );
    assert!(
        t.contains("bool b = ((n.y < 0.0) ? true : (((!a) ? (probe(n.z)) : false)));"),
        "{t}"
    );
    // Built-ins and plain comparisons keep their operators.
    assert!(t.contains("bool c = n.x > 0.0 && n.y > 0.0;"), "{t}");
    both_compile(&p);
}

#[test]
fn members_elements_and_components_passed_as_out_arguments_go_through_temporaries() {
    let p = gap_pair(
        "struct S { float v; vec3 w; };\nvoid twice(inout float x) { x *= 2.0; }\n\
         void set(out vec3 y) { y = vec3(1.0); }\nfloat get(out float z) { z = 3.0; return 1.0; }\n\
         float ret(inout float q) { return get(q); }\n\
         void main() { S s; s.v = 1.0; float arr[2]; arr[0] = 0.0; vec3 c = n;\n\
         twice(s.v); set(s.w); twice(c.x); float r = get(arr[1]);\n\
         if (r > 0.0) twice(arr[0]);\n\
         color = vec4(s.v + arr[0] + arr[1] + r, s.w.x, c.x, ret(c.y)); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains("{ float shadelab_tmp0 = s.v; twice(shadelab_tmp0); s.v = shadelab_tmp0; }"),
        "{t}"
    );
    assert!(
        t.contains("{ vec3 shadelab_tmp1 = s.w; set(shadelab_tmp1); s.w = shadelab_tmp1; }"),
        "{t}"
    );
    assert!(
        t.contains(
            "float shadelab_tmp3 = arr[1]; float r = get(shadelab_tmp3); arr[1] = shadelab_tmp3;"
        ),
        "{t}"
    );
    assert!(t.contains("if (r > 0.0) { float shadelab_tmp4 = arr[0]; twice(shadelab_tmp4); arr[0] = shadelab_tmp4; }"), "{t}");
    // naga's SPIR-V writer panics on the original form; here it writes SPIR-V.
    both_compile(&p);
}

#[test]
fn const_and_precision_qualified_parameters_are_simplified() {
    let p = gap_pair(
        "float f(const in float x, highp float y, in mediump float z) { return x + y + z; }\n\
         void main() { color = vec4(f(n.x, n.y, n.z)); }\n",
    );
    assert!(
        p.fragment
            .text
            .contains("float f(in float x, float y, in float z)"),
        "{}",
        p.fragment.text
    );
    both_compile(&p);
}

#[test]
fn return_int_literal_in_a_float_function_becomes_a_float() {
    let p = gap_pair(
        "float f(float x) { if (x < 0.0) return 0; return -1; }\nint g() { return 2; }\n\
         void main() { color = vec4(f(n.x), float(g()), 0.0, 1.0); }\n",
    );
    let t = &p.fragment.text;
    assert!(
        t.contains("return 0.0;") && t.contains("return -1.0;") && t.contains("return 2;"),
        "{t}"
    );
    both_compile(&p);
}

#[test]
fn identifiers_that_are_keywords_under_450_are_renamed_and_mapped_back() {
    let fs = fs_with(
        "uniform float sample = 1.0;\nfloat filter(float buffer) { return buffer * 2.0; }\n\
         void main() { float texture = filter(sample); vec3 input = n * texture; color = vec4(input, 1.0); }\n",
    );
    let p = ok_pair(VS, &fs);
    let t = &p.fragment.text;
    assert!(t.contains("float sample_;"), "{t}");
    assert!(
        t.contains("float filter_(float buffer_) { return buffer_ * 2.0; }"),
        "{t}"
    );
    assert!(
        t.contains("float texture_ = filter_(sample_); vec3 input_ = n * texture_;"),
        "{t}"
    );
    let u = p
        .declared
        .uniforms
        .iter()
        .find(|u| u.name == "sample")
        .unwrap();
    assert_eq!(u.block_name, "sample_");
    assert_eq!(
        p.fragment
            .original_names("no overload of `filter_` for `sample_`"),
        "no overload of `filter` for `sample`"
    );
    both_compile(&p);
}

// ---- source map ----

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

// ---- free interface ----

#[test]
fn free_interface_takes_any_names_in_declaration_order() {
    let opts = AdaptOptions {
        free_interface: true,
    };
    let vs = "#version 150\nuniform mat4 mvp;\nuniform float NormalMatrix = 2.0;\nin vec4 pos;\nin vec3 nrm;\nout vec3 b;\nout vec3 a;\n\
              void main() { a = nrm; b = nrm * NormalMatrix; gl_Position = mvp * pos; }\n";
    let fs = "#version 150\nin vec3 a;\nin vec3 b;\nout vec4 frag;\nvoid main() { frag = vec4(a + b, 1.0); }\n";
    let p = adapt_pair(
        &source(Stage::Vertex, vs),
        &source(Stage::Fragment, fs),
        &opts,
    )
    .unwrap();
    let locs: Vec<(&str, u32)> = p
        .declared
        .vertex_inputs
        .iter()
        .map(|b| (b.name.as_str(), b.location))
        .collect();
    assert_eq!(locs, [("pos", 0), ("nrm", 1)]);
    let vlocs: Vec<(&str, u32)> = p
        .declared
        .varyings
        .iter()
        .map(|b| (b.name.as_str(), b.location))
        .collect();
    assert_eq!(vlocs, [("b", 0), ("a", 1)]);
    assert!(p.fragment.text.contains("layout(location = 1) in vec3 a;"));
    assert!(p
        .declared
        .uniforms
        .iter()
        .all(|u| u.source == UniformSource::User));
    both_compile(&p);
    // A single stage alone.
    let (stage, iface, _) = adapt_stage(&source(Stage::Vertex, vs), &opts).unwrap();
    assert_eq!(iface.outputs[0].name, "b");
    assert!(naga_accepts(&stage).is_ok());
}

#[test]
fn a_single_framework_stage_adapts_alone() {
    let (stage, iface, warnings) =
        adapt_stage(&source(Stage::Fragment, FS), &AdaptOptions::default()).unwrap();
    assert_eq!(iface.fragment_output.unwrap().name, "color");
    assert_eq!(iface.inputs[0].name, "n");
    assert!(warnings.is_empty());
    naga_accepts(&stage).unwrap();
    let e = adapt_stage(
        &source(Stage::Vertex, &VS.replace("normal;", "nrm;")),
        &AdaptOptions::default(),
    )
    .unwrap_err();
    assert!(e[0].message.contains("unknown vertex input `nrm`"));
}

// ---- never panics ----

/// A small deterministic generator, so failures reproduce.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

fn survive(vs: &[u8], fs: &[u8]) {
    let v = ShaderSource {
        path: "vs.txt".into(),
        bytes: vs.to_vec(),
        stage: Stage::Vertex,
    };
    let f = ShaderSource {
        path: "fs.txt".into(),
        bytes: fs.to_vec(),
        stage: Stage::Fragment,
    };
    for opts in [
        AdaptOptions::default(),
        AdaptOptions {
            free_interface: true,
        },
    ] {
        match adapt_pair(&v, &f, &opts) {
            Ok(p) => {
                for s in [&p.vertex, &p.fragment] {
                    for i in (0..=s.text.len()).step_by(97) {
                        s.source_map.to_original(i);
                    }
                    s.source_map.line_to_original(usize::MAX);
                    s.source_map.line_to_original(0);
                }
            }
            Err(e) => assert!(!e.is_empty()),
        }
        let _ = adapt_stage(&v, &opts);
        let _ = adapt_stage(&f, &opts);
    }
}

#[test]
fn never_panics_on_hostile_input() {
    let v150 = "#version 150\n";
    survive(b"", b"");
    survive(b"#version 150", b"#version 150 core");
    survive(&[0xff, 0xfe, 0x00, 0x80], FS.as_bytes());
    survive(
        format!("{v150}uniform float a = 1.0; /* never closed").as_bytes(),
        FS.as_bytes(),
    );
    survive(
        format!("{v150}void main() {{ {{ {{ ((( [[ ").as_bytes(),
        format!("{v150}}}}} ))) ]] ;;").as_bytes(),
    );
    survive(format!("{v150}uniform float a = ((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((1.0;").as_bytes(), FS.as_bytes());
    survive(format!("{v150}in vec3 position, ;\nout vec3 , n;\nuniform ;\nuniform sampler2D;\nvoid f(sampler2D) ; void main() {{ f(x.y, ) && f(; return 0; }}").as_bytes(), FS.as_bytes());
    // Random bytes, and random soups of GLSL tokens (which reach deeper).
    let pieces = [
        "uniform",
        "in",
        "out",
        "varying",
        "attribute",
        "vec3",
        "float",
        "sampler2D",
        "bool",
        "mat3",
        "struct",
        "{",
        "}",
        "(",
        ")",
        "[",
        "]",
        ";",
        ",",
        "=",
        "&&",
        "||",
        "?",
        ":",
        "return",
        "main",
        "void",
        "f",
        "x",
        ".",
        "1",
        "0.5",
        "modf",
        "matrixCompMult",
        "texture2D",
        "sample",
        "gl_FragColor",
        "position",
        "n",
        "#define X\n",
        "/*",
        "*/",
        "//",
        "\n",
        "-",
        "flat",
        "out vec4 c;",
        "layout",
        "if",
        "else",
        "inout",
        "\u{e9}",
    ];
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    for round in 0..400 {
        let len = (rng.next() % 200) as usize;
        let mut text = String::from(v150);
        let mut bytes = Vec::new();
        for _ in 0..len {
            text.push_str(pieces[(rng.next() % pieces.len() as u64) as usize]);
            text.push(' ');
            bytes.push(rng.next() as u8);
        }
        if round % 2 == 0 {
            survive(text.as_bytes(), FS.as_bytes());
            survive(VS.as_bytes(), text.as_bytes());
        } else {
            survive(&bytes, text.as_bytes());
        }
    }
}

#[test]
fn adapts_a_four_megabyte_file() {
    let mut fs =
        String::from("#version 150\nin vec3 n;\nout vec4 color;\nuniform float sample = 1.0;\n");
    let mut i = 0;
    while fs.len() < 4 << 20 {
        fs.push_str(&format!(
            "float f{i}(float x) {{ return x * sample + 0; }} // filler\n"
        ));
        i += 1;
    }
    fs.push_str("void main() { color = vec4(f0(n.x)); }\n");
    let p = ok_pair(VS, &fs);
    assert_eq!(p.fragment.text.lines().count(), fs.lines().count());
    let last = p.fragment.text.rfind("void main").unwrap();
    assert_eq!(
        p.fragment.source_map.to_original(last),
        fs.rfind("void main").unwrap()
    );
}

#[test]
fn non_utf8_input_is_a_diagnostic_with_the_offset() {
    let mut bytes = FS.as_bytes().to_vec();
    bytes[20] = 0xff;
    let f = ShaderSource {
        path: "fsBad.txt".into(),
        bytes,
        stage: Stage::Fragment,
    };
    let e = adapt_pair(&source(Stage::Vertex, VS), &f, &AdaptOptions::default()).unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(
        e[0].message.contains("not UTF-8") && e[0].message.contains("offset 20"),
        "{}",
        e[0].message
    );
    assert_eq!(e[0].file, PathBuf::from("fsBad.txt"));
    assert_eq!(e[0].line, Some(2));
}

#[test]
fn unterminated_comment_is_reported_where_it_opens() {
    let e = errors(VS, &format!("{FS}/* open"));
    assert!(e[0].message.contains("unterminated block comment"));
    assert_eq!(e[0].line, Some(FS.lines().count() + 1));
}

#[test]
fn deep_nesting_and_huge_declaration_lists_stay_bounded() {
    // A long `&&` chain of user calls, a deep unary chain, deep braces.
    let calls = vec!["probe(n.x)"; 5000].join(" && ");
    let fs = fs_with(&format!(
        "bool probe(float x) {{ return x > 0.0; }}\nuniform float k = {}1.0;\n\
         void main() {{ bool b = n.y > 0.0 && {calls}; {}{} color = vec4(float(b)); }}\n",
        "-".repeat(100_000),
        "{".repeat(20_000),
        "}".repeat(20_000),
    ));
    survive(VS.as_bytes(), fs.as_bytes());
    // Calls nested 5 000 deep with a component as the `out` argument, and a
    // 5 000-long chain: bounded scans, no recursion without limit.
    let nested = format!("{}s.x{}", "g(".repeat(5_000), ")".repeat(5_000));
    let chain = vec!["probe(n.x)"; 5_000].join(" || ");
    let fs = fs_with(&format!(
        "bool probe(float x) {{ return x > 0.0; }}\nfloat g(inout float x) {{ return x; }}\n\
         void main() {{ vec3 s = n; float r = {nested}; bool b = {chain}; color = vec4(r, float(b), 0.0, 1.0); }}\n"
    ));
    survive(VS.as_bytes(), fs.as_bytes());
    // Many uniforms, samplers and varyings: each is looked up, not searched for.
    let mut vs = String::from("#version 150\nin vec3 position;\n");
    let mut fs = String::from("#version 150\nout vec4 color;\n");
    for i in 0..5_000 {
        vs.push_str(&format!(
            "uniform bool b{i}; uniform sampler2D s{i}; out vec3 v{i};\n"
        ));
        fs.push_str(&format!(
            "uniform bool b{i}; uniform sampler2D s{i}; in vec3 v{i};\n"
        ));
    }
    vs.push_str("void main() { gl_Position = vec4(position, 1.0); }\n");
    fs.push_str("void main() { color = vec4(v0, float(b0)) * texture(s0, v0.xy); }\n");
    let p = ok_pair(&vs, &fs);
    assert_eq!(p.declared.uniforms.len(), 5_000);
    assert_eq!(p.declared.textures.len(), 5_000);
    assert_eq!(p.declared.varyings.len(), 5_000);
    assert_eq!(
        p.warnings.len(),
        5_000,
        "one no-initialiser warning per uniform"
    );
}
