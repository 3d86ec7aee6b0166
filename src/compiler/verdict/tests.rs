use super::*;
use crate::compiler::{glslang, naga_path};
use std::path::PathBuf;

/// The adapted text in these tests is written line for line like the
/// original, so positions map 1:1.
struct Identity;
impl PositionMap for Identity {
    fn to_original(&self, o: usize) -> usize {
        o
    }
    fn line_to_original(&self, l: usize) -> usize {
        l
    }
}

fn source(path: &str, stage: Stage, text: &str) -> ShaderSource {
    ShaderSource {
        path: PathBuf::from(path),
        bytes: text.as_bytes().to_vec(),
        stage,
    }
}

const VS_150: &str = "#version 150
uniform mat4 ModelViewProjection;
in vec3 position;
out vec3 c;
void main() { gl_Position = ModelViewProjection * vec4(position, 1.0); c = position; }
";
const VS_450: &str = "#version 450
layout(std140, set = 0, binding = 0) uniform ShadelabUniforms { mat4 ModelViewProjection; };
layout(location = 0) in vec3 position;
layout(location = 0) out vec3 c;
void main() { gl_Position = ModelViewProjection * vec4(position, 1.0); c = position; }
";
const FS_150: &str = "#version 150
struct S { float v; };
in vec3 c;
out vec4 o;
void one(out float x) { x = 1.0; }
void main() { S s; one(s.v); o = vec4(c * s.v, 1.0); }
";
const FS_450: &str = "#version 450
struct S { float v; };
layout(location = 0) in vec3 c;
layout(location = 0) out vec4 o;
void one(out float x) { x = 1.0; }
void main() { S s; one(s.v); o = vec4(c * s.v, 1.0); }
";

fn run(
    fs_150: &str,
    fs_450: &str,
    opts: &CompileOptions,
) -> Option<Result<Verdict, Vec<Diagnostic>>> {
    let vs = source("glsl/vsT.txt", Stage::Vertex, VS_150);
    let fs = source("glsl/fsT.txt", Stage::Fragment, fs_150);
    let original =
        glslang::check_original(&[(Stage::Vertex, &vs.bytes), (Stage::Fragment, &fs.bytes)]);
    if let Err(e) = &original {
        eprintln!("note: glslang unavailable ({e}), test skipped");
        return None;
    }
    let jobs = [
        StageJob {
            original: &vs,
            adapted: VS_450,
            map: &Identity,
            declared: DeclaredStage::default(),
        },
        StageJob {
            original: &fs,
            adapted: fs_450,
            map: &Identity,
            declared: DeclaredStage::default(),
        },
    ];
    let stages = [(Stage::Vertex, VS_450), (Stage::Fragment, fs_450)];
    let want = opts.glslang || opts.force == Some(CompilerKind::Glslang);
    let outputs = Outputs {
        naga: stages
            .iter()
            .map(|(stage, text)| naga_path::compile_stage(text, *stage))
            .collect(),
        glslang: want.then(|| glslang::compile_adapted(&stages)),
        original: Some(original),
    };
    Some(decide(
        &jobs,
        &outputs,
        opts,
        &mut CompileTimings::default(),
    ))
}

fn with_glslang() -> CompileOptions {
    CompileOptions {
        glslang: true,
        ..CompileOptions::default()
    }
}

#[test]
fn both_accept_keeps_naga() {
    let fs_150 = FS_150.replace("one(s.v);", "s.v = 1.0;");
    let fs_450 = FS_450.replace("one(s.v);", "s.v = 1.0;");
    let Some(v) = run(&fs_150, &fs_450, &with_glslang()) else {
        return;
    };
    let v = v.unwrap();
    assert_eq!(v.compiler, CompilerKind::Naga);
    assert_eq!(v.fallback_reason, None);
    assert_eq!(v.stages.len(), 2);
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
    assert_eq!(v.stages[0].reflection.inputs[0].location, 0);
}

#[test]
fn a_naga_panic_falls_back_to_glslang_with_a_warning() {
    let Some(v) = run(FS_150, FS_450, &with_glslang()) else {
        return;
    };
    let v = v.unwrap();
    assert_eq!(v.compiler, CompilerKind::Glslang);
    let reason = v.fallback_reason.unwrap();
    assert!(reason.contains("naga panicked"), "{reason}");
    let w = &v.warnings[0];
    assert_eq!(w.severity, Severity::Warning);
    assert_eq!(w.file, PathBuf::from("glsl/fsT.txt"));
    assert!(w.message.contains("naga limitation"), "{}", w.message);
}

#[test]
fn forcing_naga_on_a_naga_panic_is_an_error() {
    let opts = CompileOptions {
        force: Some(CompilerKind::Naga),
        ..with_glslang()
    };
    let Some(v) = run(FS_150, FS_450, &opts) else {
        return;
    };
    let errors = v.unwrap_err();
    assert!(
        errors
            .iter()
            .any(|d| d.is_error() && d.origin == Origin::Naga),
        "{errors:?}"
    );
}

#[test]
fn a_glslang_rejection_of_the_original_is_an_error_on_the_students_line() {
    let fs_150 = FS_150.replace(
        "o = vec4(c * s.v, 1.0);",
        "o = vec4(c * s.v, 1.0) + missing;",
    );
    let Some(v) = run(&fs_150, FS_450, &with_glslang()) else {
        return;
    };
    let errors = v.unwrap_err();
    let e = &errors[0];
    assert_eq!(e.file, PathBuf::from("glsl/fsT.txt"));
    assert_eq!(e.line, Some(6));
    let span = e.span.clone().unwrap();
    assert_eq!(&fs_150[span], "missing");
}

#[test]
fn a_uniform_type_mismatch_names_both_files() {
    let vs = source("glsl/vsT.txt", Stage::Vertex, "#version 150\nuniform float k;\nin vec3 position;\nvoid main() { gl_Position = vec4(position * k, 1.0); }\n");
    let fs_text =
        "#version 150\nout vec4 o;\nuniform int k;\nvoid main() { o = vec4(float(k)); }\n";
    let fs = source("glsl/fsT.txt", Stage::Fragment, fs_text);
    let Ok(verdict) =
        glslang::check_original(&[(Stage::Vertex, &vs.bytes), (Stage::Fragment, &fs.bytes)])
    else {
        return;
    };
    let d = original_messages(&verdict.messages, &[&vs, &fs]);
    let link = d
        .iter()
        .find(|d| d.origin == Origin::Link)
        .expect("a link error");
    assert_eq!(link.file, PathBuf::from("glsl/fsT.txt"));
    assert_eq!(link.line, Some(3));
    assert_eq!(link.labels.len(), 1);
    assert_eq!(link.labels[0].file, PathBuf::from("glsl/vsT.txt"));
}

/// The one rule of whose SPIR-V is kept.
#[test]
fn keep_is_naga_when_it_passes_and_glslang_only_when_naga_cannot_or_is_told_not_to() {
    use super::{keep, NagaState};
    use CompilerKind::{Glslang, Naga};
    let refused = NagaError::Parse(Vec::new());
    let kind = |n: &NagaState, g: bool, f: Option<CompilerKind>| keep(n, g, f).map(|k| k.0);
    for g in [true, false] {
        assert_eq!(kind(&NagaState::Passes, g, None), Some(Naga));
        assert_eq!(kind(&NagaState::Passes, g, Some(Naga)), Some(Naga));
        assert_eq!(
            kind(&NagaState::FailsChecks("x"), g, Some(Naga)),
            Some(Naga)
        );
        assert_eq!(kind(&NagaState::Refused(&refused), g, Some(Naga)), None);
    }
    assert_eq!(
        kind(&NagaState::Refused(&refused), true, None),
        Some(Glslang)
    );
    assert_eq!(kind(&NagaState::Refused(&refused), false, None), None);
    assert_eq!(
        kind(&NagaState::FailsChecks("x"), true, None),
        Some(Glslang)
    );
    // Nothing else to keep: naga's, whose findings are then the errors.
    assert_eq!(kind(&NagaState::FailsChecks("x"), false, None), Some(Naga));
    assert_eq!(kind(&NagaState::Passes, true, Some(Glslang)), Some(Glslang));
    assert_eq!(kind(&NagaState::Passes, false, Some(Glslang)), None);
    // Every glslang choice says why.
    let why = keep(&NagaState::FailsChecks("spirv-val: bad"), true, None)
        .unwrap()
        .1;
    assert_eq!(
        why.as_deref(),
        Some("naga's SPIR-V fails a check that glslang's passes: spirv-val: bad")
    );
}
