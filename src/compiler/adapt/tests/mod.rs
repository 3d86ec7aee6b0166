//! The adapter's rules, each on the adapted text and, where it matters, through
//! naga (parse + validate + SPIR-V out) and glslangValidator -V.

use super::*;
use crate::compiler::diagnostic::{Origin, Severity};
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

/// A pair adapted under the free interface (generic GLSL, no framework rules).
/// The names of the textures the adapter declared, in binding order.
fn texture_names(p: &AdaptedPair) -> Vec<&str> {
    p.declared
        .textures
        .iter()
        .map(|t| t.name.as_str())
        .collect()
}

fn free_pair(vs: &str, fs: &str) -> Result<AdaptedPair, Vec<Diagnostic>> {
    let opts = AdaptOptions {
        free_interface: true,
    };
    adapt_pair(
        &source(Stage::Vertex, vs),
        &source(Stage::Fragment, fs),
        &opts,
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
    assert!(p.vertex.text.starts_with("#version 440\n"));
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

fn block_line(text: &str) -> &str {
    let start = text.find("layout(std140").expect("no uniform block");
    let end = start + text[start..].find("};").unwrap() + 2;
    &text[start..end]
}

fn gap_pair(fs_body: &str) -> AdaptedPair {
    ok_pair(VS, &fs_with(fs_body))
}

mod flow;
mod fragment_output;
mod free_interface;
mod generic;
mod legacy_builtins;
mod naga_gaps;
mod never_panics;
mod preprocessed;
mod samplers;
mod source_map;
mod uniform_arrays;
mod uniform_structs;
mod uniforms;
mod varyings;
/// (name, location) of each binding, in order.
fn locations<'a>(bindings: &'a [impl Bound]) -> Vec<(&'a str, u32)> {
    bindings.iter().map(|b| (b.name(), b.location())).collect()
}

/// A binding with a name and a location: vertex inputs and varyings.
trait Bound {
    fn name(&self) -> &str;
    fn location(&self) -> u32;
}

impl Bound for InputBinding {
    fn name(&self) -> &str {
        &self.name
    }
    fn location(&self) -> u32 {
        self.location
    }
}

impl Bound for VaryingBinding {
    fn name(&self) -> &str {
        &self.name
    }
    fn location(&self) -> u32 {
        self.location
    }
}

/// Whether the adapter warned with a message containing `text`.
fn warned(p: &AdaptedPair, text: &str) -> bool {
    warnings_of(p).iter().any(|w| w.contains(text))
}

/// Asserts that the adapted `text` holds `piece`, showing the text if not.
#[track_caller]
fn contains(text: &str, piece: &str) {
    assert!(text.contains(piece), "{piece:?} not in:\n{text}");
}

mod version;
mod vertex_inputs;

// ---- the whole adapted text ----

/// A pair that uses most rules at once; its adapted text is committed, so any
/// change to what the compilers see shows up in review.
#[test]
fn adapted_text_of_a_pair_that_uses_most_rules() {
    let vs = "#version 150\n\
// Per-vertex lighting inputs.\n\
uniform mat4 ModelViewProjection;\n\
uniform mat3 NormalMatrix;\n\
uniform sampler2D height;\n\
attribute vec3 position;\n\
in vec3 normal, color;\n\
varying vec3 vColor;\n\
flat out int side;\n\
out vec3 n;\n\
void main() {\n\
    vColor = color;\n\
    side = normal.z > 0.0 ? 1 : 0;\n\
    n = NormalMatrix * normal;\n\
    float h = texture2D(height, position.xy).r;\n\
    gl_Position = ModelViewProjection * vec4(position + h * normal, 1.0);\n\
}\n";
    let fs = "#version 150\n\
uniform vec3 light_direction;\n\
uniform float shininess = 32.0;\n\
uniform bool toon = false;\n\
uniform sampler2D texNormalMap;\n\
varying vec3 vColor;\n\
flat in int side;\n\
in vec3 n;\n\
vec3 L = normalize(light_direction);\n\
float sample = 0.0;\n\
bool lit(vec3 m) { sample += 1.0; return dot(m, L) > 0.0; }\n\
float band(float x) { if (x < 0.5) return 0; return 1; }\n\
void bump(inout float v) { v = v * 0.5 + 0.5; }\n\
void main() {\n\
    vec3 m = normalize(n + texture2D(texNormalMap, n.xy).xyz * 2.0 - 1.0);\n\
    float whole;\n\
    float d = modf(max(dot(m, L), 0.0) * 4.0, whole) + whole;\n\
    vec3 c = vColor;\n\
    bump(c.y);\n\
    if (toon && lit(m)) d = band(d);\n\
    gl_FragColor = vec4(c * pow(d, shininess / 32.0) * float(side), 1.0);\n\
}\n";
    let p = ok_pair(vs, fs);
    both_compile(&p);
    let mut shown = format!(
        "---- vertex ----\n{}\n---- fragment ----\n{}\n---- warnings ----\n",
        p.vertex.text, p.fragment.text
    );
    for w in &p.warnings {
        shown.push_str(&format!(
            "{}:{}:{}: {}\n",
            w.file.display(),
            w.line.unwrap_or(0),
            w.column.unwrap_or(0),
            w.message
        ));
    }
    insta::assert_snapshot!(shown);
}

/// Every call of the function named `callee` in `main`, with whether it sits
/// inside a branch (`if`), as naga's IR has it.
fn calls_in_branches(text: &str, callee: &str) -> Vec<bool> {
    use naga::Statement;
    fn walk(
        module: &naga::Module,
        block: &naga::Block,
        callee: &str,
        in_branch: bool,
        out: &mut Vec<bool>,
    ) {
        for st in block.iter() {
            match st {
                Statement::Call { function, .. }
                    if module.functions[*function].name.as_deref() == Some(callee) =>
                {
                    out.push(in_branch);
                }
                Statement::If { accept, reject, .. } => {
                    walk(module, accept, callee, true, out);
                    walk(module, reject, callee, true, out);
                }
                Statement::Block(b) => walk(module, b, callee, in_branch, out),
                _ => {}
            }
        }
    }
    let module = naga::front::glsl::Frontend::default()
        .parse(
            &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
            text,
        )
        .expect("naga parses it");
    let mut out = Vec::new();
    // naga's entry point wraps the shader's `main`, which is a module function.
    for (_, f) in module.functions.iter() {
        if f.name.as_deref() == Some("main") {
            walk(&module, &f.body, callee, false, &mut out);
        }
    }
    out
}

#[test]
fn short_circuit_rewrite_puts_the_call_behind_a_branch_in_naga() {
    let body = "bool probe(float x) { return x > 0.0; }\n\
                void main() { bool a = n.x > 0.5 && probe(n.y); color = vec4(float(a)); }\n";
    // As written (in 450 form), naga calls `probe` unconditionally: the gap.
    let raw = format!(
        "#version 450\nlayout(location = 0) in vec3 n;\nlayout(location = 0) out vec4 color;\n{body}"
    );
    assert_eq!(calls_in_branches(&raw, "probe"), [false]);
    // Adapted, the call only runs when the left side is true.
    let p = gap_pair(body);
    assert_eq!(calls_in_branches(&p.fragment.text, "probe"), [true]);
}

/// (whether the global `name` kept an initialiser, whether naga's `main` stores
/// to it at its top level).
fn global_setup(text: &str, name: &str) -> (bool, bool) {
    let module = naga::front::glsl::Frontend::default()
        .parse(
            &naga::front::glsl::Options::from(naga::ShaderStage::Fragment),
            text,
        )
        .expect("naga parses it");
    let (handle, global) = module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some(name))
        .expect("the global exists");
    let main = module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some("main"))
        .map(|(_, f)| f)
        .expect("main exists");
    let stored = main.body.iter().any(|st| match st {
        naga::Statement::Store { pointer, .. } => {
            matches!(main.expressions[*pointer], naga::Expression::GlobalVariable(h) if h == handle)
        }
        _ => false,
    });
    (global.init.is_some(), stored)
}

#[test]
fn moved_global_initialiser_is_stored_by_main_in_naga() {
    let decls = "layout(location = 0) in vec3 n;\nlayout(location = 0) out vec4 color;\n";
    let body = "vec3 L = normalize(n);\nvoid main() { color = vec4(L, 1.0); }\n";
    // As written, naga keeps neither an initialiser nor a store: `L` reads 0.
    let raw = format!("#version 450\n{decls}{body}");
    assert_eq!(global_setup(&raw, "L"), (false, false));
    let p = gap_pair(body);
    assert_eq!(global_setup(&p.fragment.text, "L"), (false, true));
}

#[test]
fn each_closed_gap_is_one_naga_has_unadapted() {
    // The same forms in hand-written 450 (explicit layouts), without the
    // adapter's rewrites: naga refuses each one (or panics writing SPIR-V).
    let head =
        "#version 450\nlayout(location = 0) in vec3 n;\nlayout(location = 0) out vec4 color;\n";
    let cases = [
        "void main() { float w; color = vec4(modf(n.x, w)); }",
        "void main() { mat2 m = matrixCompMult(mat2(1.0), mat2(2.0)); color = vec4(m[0], 0.0, 1.0); }",
        "float f(float x) { return 0; }\nvoid main() { color = vec4(f(n.x)); }",
        "void main() { float sample = n.x; color = vec4(sample); }",
        "float f(const in float x) { return x; }\nvoid main() { color = vec4(f(n.x)); }",
    ];
    for body in cases {
        let raw = AdaptedStage {
            stage: Stage::Fragment,
            text: format!("{head}{body}\n"),
            source_map: SourceMap::default(),
            renames: Vec::new(),
        };
        assert!(naga_accepts(&raw).is_err(), "naga accepted: {body}");
        // The 1.50 form through the adapter compiles.
        let p = gap_pair(&format!("{body}\n"));
        naga_accepts(&p.fragment).unwrap();
    }
}

#[test]
fn a_matrix_varying_is_copied_out_on_every_exit_of_main() {
    let vs = "#version 150\nin vec3 position;\nflat out mat2 m;\n\
              void main() { m = mat2(position.x); gl_Position = vec4(position, 1.0); if (position.z > 1.0) return; m[1] = vec2(0.0); }\n";
    let fs = "#version 150\nflat in mat2 m;\nout vec4 color;\nvoid main() { color = vec4(m[0], m[1]); }\n";
    let p = ok_pair(vs, fs);
    let t = &p.vertex.text;
    contains(
        t,
        "mat2 m; layout(location = 0) flat out vec2 m_c0; layout(location = 1) flat out vec2 m_c1;",
    );
    contains(
        t,
        "if (position.z > 1.0) { m_c0 = m[0]; m_c1 = m[1]; return; }",
    );
    contains(t, "m[1] = vec2(0.0);  m_c0 = m[0]; m_c1 = m[1]; }");
    both_compile(&p);
}
