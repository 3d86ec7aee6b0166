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
