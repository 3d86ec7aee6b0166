//! The compile pipeline on real files: every shader in `glsl/` compiles with
//! both compilers and passes spirv-val, naga's and glslang's reflection agree,
//! and the naga writer panic falls back to glslang.

mod skip;

use std::path::Path;

use shadelab::compiler::discover::{discover, CheckUnit};
use shadelab::compiler::{
    compile_pair, glslang, spirv_val, CompileOptions, CompilerKind, PairSources, ShaderSource,
    Stage,
};

fn glslang_present() -> bool {
    let ok = std::process::Command::new(glslang::program())
        .arg("--version")
        .output()
        .is_ok();
    ok || skip::missing("glslangValidator", "tools/setup installs glslang-tools")
}

fn repo_pairs() -> Vec<PairSources> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    discover(&[dir])
        .unwrap()
        .into_iter()
        .filter_map(|u| match u {
            CheckUnit::Pair(p) => Some(p),
            CheckUnit::Single { .. } => None,
        })
        .collect()
}

fn opts(force: Option<CompilerKind>) -> CompileOptions {
    CompileOptions {
        glslang: true,
        require_glslang: true,
        force,
        free_interface: false,
        cache: None,
    }
}

#[test]
fn every_shader_in_glsl_compiles_with_both_compilers_and_passes_spirv_val() {
    if !glslang_present() {
        return;
    }
    let pairs = repo_pairs();
    assert!(
        pairs.iter().any(|p| p.name == "Simple"),
        "glsl/ has the Simple pair"
    );
    for pair in &pairs {
        for force in [CompilerKind::Naga, CompilerKind::Glslang] {
            let compiled = compile_pair(pair, &opts(Some(force)))
                .unwrap_or_else(|f| panic!("{} with {force:?}: {:#?}", pair.name, f.diagnostics));
            assert_eq!(compiled.pair.interface.compiler, force, "{}", pair.name);
            assert!(
                compiled
                    .warnings
                    .iter()
                    .all(|w| !w.message.contains("disagree")),
                "{}: {:#?}",
                pair.name,
                compiled.warnings
            );
            for words in [&compiled.pair.vertex_spv, &compiled.pair.fragment_spv] {
                assert_eq!(spirv_val::validate(words).unwrap(), Ok(()), "{}", pair.name);
            }
        }
    }
}

#[test]
fn naga_is_kept_for_the_simple_shader_and_the_interface_is_complete() {
    if !glslang_present() {
        return;
    }
    let pair = repo_pairs()
        .into_iter()
        .find(|p| p.name == "Simple")
        .unwrap();
    let compiled = compile_pair(&pair, &opts(None)).unwrap();
    let iface = &compiled.pair.interface;
    assert_eq!(iface.compiler, CompilerKind::Naga);
    assert_eq!(iface.fallback_reason, None);
    let inputs: Vec<(&str, u32)> = iface
        .vertex_inputs
        .iter()
        .map(|i| (i.name.as_str(), i.location))
        .collect();
    assert_eq!(inputs, vec![("position", 0), ("color", 2)]);
    let block = iface.uniform_block.as_ref().unwrap();
    assert_eq!(block.members[0].name, "ModelViewProjection");
    assert_eq!(block.members[0].offset, 0);
    assert_eq!(block.size, 64);
    assert_eq!(iface.fragment_output.name, "frag_color");
    assert!(compiled.warnings.is_empty(), "{:#?}", compiled.warnings);
}

fn pair_from(dir: &Path, name: &str, vs: &str, fs: &str) -> PairSources {
    let write = |file: String, text: &str, stage| {
        let path = dir.join(&file);
        std::fs::write(&path, text).unwrap();
        ShaderSource {
            path,
            bytes: text.as_bytes().to_vec(),
            stage,
        }
    };
    PairSources {
        name: name.to_string(),
        vertex: write(format!("vs{name}.txt"), vs, Stage::Vertex),
        fragment: write(format!("fs{name}.txt"), fs, Stage::Fragment),
    }
}

const VS_PLAIN: &str = "#version 150
uniform mat4 ModelViewProjection;
in vec3 position;
out vec3 p;
void main() { gl_Position = ModelViewProjection * vec4(position, 1.0); p = position; }
";

#[test]
fn reflection_of_both_compilers_agrees_on_a_rich_interface() {
    if !glslang_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let vs = "#version 150
uniform mat4 ModelViewProjection;
uniform mat3 NormalMatrix;
uniform float time;
uniform vec3 tint = vec3(1.0, 0.5, 0.25);
uniform bool wobble = true;
in vec3 position;
in vec3 normal;
in vec2 texcoord;
out vec3 n;
out vec2 uv;
flat out float t;
void main() {
    vec3 p = position;
    if (wobble) { p += normal * 0.1 * sin(time); }
    gl_Position = ModelViewProjection * vec4(p, 1.0);
    n = NormalMatrix * normal;
    uv = texcoord;
    t = time;
}
";
    let fs = "#version 150
uniform vec3 tint = vec3(1.0, 0.5, 0.25);
uniform float shininess = 32.0;
uniform sampler2D texNormalMap;
in vec3 n;
in vec2 uv;
flat in float t;
out vec4 color_out;
void main() {
    vec3 m = texture(texNormalMap, uv).rgb;
    color_out = vec4(tint * max(dot(normalize(n), m), 0.0) + vec3(shininess * 0.0 + t * 0.0), 1.0);
}
";
    let pair = pair_from(dir.path(), "Rich", vs, fs);
    let naga = compile_pair(&pair, &opts(Some(CompilerKind::Naga)))
        .unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let glslang = compile_pair(&pair, &opts(Some(CompilerKind::Glslang)))
        .unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let (a, b) = (&naga.pair.interface, &glslang.pair.interface);
    assert_eq!(a.uniform_block, b.uniform_block);
    assert_eq!(a.textures, b.textures);
    assert_eq!(a.varyings, b.varyings);
    let block = a.uniform_block.as_ref().unwrap();
    let offsets: Vec<(&str, u32)> = block
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.offset))
        .collect();
    // std140: mat4 64 bytes, mat3 3 x vec4 = 48, then float, vec3 aligned to 16,
    // and the bool carried as a uint.
    for (name, offset) in &offsets {
        let m = block.members.iter().find(|m| m.name == *name).unwrap();
        assert_eq!(
            m.offset % m.ty.std140_size_align().1,
            0,
            "{name} at {offset}"
        );
    }
    let tint = block.members.iter().find(|m| m.name == "tint").unwrap();
    assert_eq!(tint.default, Some(vec![1.0, 0.5, 0.25]));
    assert_eq!(a.textures.len(), 1);
    assert_eq!(a.textures[0].name, "texNormalMap");
    // No disagreement was reported on the way.
    assert!(
        naga.warnings
            .iter()
            .all(|w| !w.message.contains("disagree")),
        "{:#?}",
        naga.warnings
    );
}

#[test]
fn a_member_passed_as_out_argument_compiles_with_naga_after_adaptation() {
    if !glslang_present() {
        return;
    }
    // naga's SPIR-V writer panics on this as written; the adapter copies the
    // member through a temporary, so naga's SPIR-V is kept.
    let dir = tempfile::tempdir().unwrap();
    let fs = "#version 150
struct S { float v; };
in vec3 p;
out vec4 o;
void one(out float x) { x = 1.0; }
void main() { S s; one(s.v); o = vec4(p * s.v, 1.0); }
";
    let pair = pair_from(dir.path(), "Member", VS_PLAIN, fs);
    let compiled =
        compile_pair(&pair, &opts(None)).unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    assert_eq!(compiled.pair.interface.compiler, CompilerKind::Naga);
    assert_eq!(
        spirv_val::validate(&compiled.pair.fragment_spv).unwrap(),
        Ok(())
    );
}

#[test]
fn what_naga_rejects_and_glslang_accepts_falls_back_to_glslang_with_a_warning() {
    if !glslang_present() {
        return;
    }
    // Comparing structs with == is legal GLSL 1.50 that naga's front end
    // rejects and the adapter leaves alone.
    let dir = tempfile::tempdir().unwrap();
    let fs = "#version 150
struct S { float v; };
in vec3 p;
out vec4 o;
void main() { S a = S(1.0); S b = S(p.x); o = vec4(p, a == b ? 1.0 : 0.0); }
";
    let pair = pair_from(dir.path(), "StructEq", VS_PLAIN, fs);
    let compiled =
        compile_pair(&pair, &opts(None)).unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let iface = &compiled.pair.interface;
    assert_eq!(iface.compiler, CompilerKind::Glslang);
    let reason = iface.fallback_reason.clone().unwrap();
    assert!(reason.contains("naga"), "{reason}");
    let warning = compiled
        .warnings
        .iter()
        .find(|w| w.message.contains("naga limitation"))
        .expect("a warning naming the naga limitation");
    assert!(warning.file.ends_with("fsStructEq.txt"));
    assert_eq!(warning.line, Some(5), "{warning:#?}");
    assert_eq!(
        spirv_val::validate(&compiled.pair.fragment_spv).unwrap(),
        Ok(())
    );
    // Forcing naga on it is an error, not a panic.
    let forced = compile_pair(&pair, &opts(Some(CompilerKind::Naga))).unwrap_err();
    assert!(forced.diagnostics.iter().any(|d| d.is_error()));
}

#[test]
fn a_cached_compile_returns_the_same_pair_without_compiling() {
    let dir = tempfile::tempdir().unwrap();
    let fs = "#version 150\nin vec3 p;\nout vec4 o;\nvoid main() { o = vec4(p, 1.0); }\n";
    let pair = pair_from(dir.path(), "Cached", VS_PLAIN, fs);
    let o = CompileOptions {
        cache: Some(dir.path().join("cache")),
        ..CompileOptions::default()
    };
    let first = compile_pair(&pair, &o).unwrap();
    assert!(!first.from_cache);
    let second = compile_pair(&pair, &o).unwrap();
    assert!(second.from_cache);
    assert_eq!(first.pair.vertex_spv, second.pair.vertex_spv);
    assert_eq!(first.pair.interface, second.pair.interface);
    // A changed file is a different key.
    let mut changed = pair.clone();
    changed.fragment.bytes.extend_from_slice(b"// edited\n");
    assert!(!compile_pair(&changed, &o).unwrap().from_cache);
}

#[test]
fn a_pair_drawn_early_is_the_pair_the_finished_compile_keeps() {
    if !glslang_present() {
        return;
    }
    let broken = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken");
    let mut pairs = repo_pairs();
    pairs.extend(
        discover(&[broken])
            .unwrap()
            .into_iter()
            .filter_map(|u| match u {
                CheckUnit::Pair(p) => Some(p),
                CheckUnit::Single { .. } => None,
            }),
    );
    let options = CompileOptions {
        require_glslang: false,
        ..opts(None)
    };
    let mut drawn_early = 0;
    for pair in &pairs {
        let whole = shadelab::compiler::compile_pair(pair, &options);
        let early = shadelab::compiler::compile_pair_early(pair, &options);
        match (whole, early) {
            (Ok(whole), Ok(early)) => {
                let early_pair = early.pair.clone();
                let finished = early.finish().expect("a drawable pair finishes");
                assert_eq!(
                    early_pair.vertex_spv, whole.pair.vertex_spv,
                    "{}",
                    pair.name
                );
                assert_eq!(
                    early_pair.fragment_spv, whole.pair.fragment_spv,
                    "{}",
                    pair.name
                );
                assert_eq!(early_pair.interface, whole.pair.interface, "{}", pair.name);
                assert_eq!(
                    finished.pair.interface, whole.pair.interface,
                    "{}",
                    pair.name
                );
                assert_eq!(finished.warnings, whole.warnings, "{}", pair.name);
                drawn_early += 1;
            }
            (Err(whole), Err(early)) => {
                assert_eq!(early.diagnostics, whole.diagnostics, "{}", pair.name);
            }
            (w, e) => panic!(
                "{}: compile_pair {} but compile_pair_early {}",
                pair.name,
                if w.is_ok() { "succeeded" } else { "failed" },
                if e.is_ok() { "succeeded" } else { "failed" }
            ),
        }
    }
    assert!(
        drawn_early >= 9,
        "every pair in glsl/ compiles: {drawn_early}"
    );
}
