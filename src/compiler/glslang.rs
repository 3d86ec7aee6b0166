//! The second opinion: glslang on the student's original text and on the
//! adapted text.
//!
//! In: (1) the original GLSL 1.50 stages, checked as desktop GLSL the way the
//! course's OpenGL viewer would, linked (`glslangValidator -l`) when both are
//! there; (2) the adapted Vulkan GLSL 450 stages, compiled (`-V`) to SPIR-V.
//! Out: glslang's messages parsed into [`GlslangMessage`]s (stage, 1-based line,
//! text; lines are in whatever text glslang was given, the driver maps adapted
//! lines back), and the SPIR-V words per stage. Refuses nothing itself: a
//! missing binary, a crash (it has segfaulted on legal input) or a hang is a
//! [`ToolError`], which the driver reports as "no second opinion".
//!
//! Where glslang runs ([`Backend`]): in a persistent glslang worker process
//! (`glslang_worker`: glslang linked in, its built-in tables built once per
//! worker) when there is one; else one glslangValidator process per job, with
//! the files written to a scratch folder under fixed names (`vertex.vert`,
//! `fragment.frag`) so glslang infers each stage from the ending. The worker
//! prints exactly what glslangValidator prints for the same command line, under
//! the same file names, so both go through the same parser and give the same
//! verdicts. `SHADELAB_GLSLANG` (a glslangValidator to run; tests use it to
//! simulate a missing or crashing one) always selects the process per job.

use std::time::Duration;

use super::diagnostic::Severity;
use super::glslang_worker::{self, JobKind, WorkerPool};
use super::subprocess::{run_tool, ScratchDir, ToolError};
use super::Stage;

/// The program run; `SHADELAB_GLSLANG` overrides it (tests use it to simulate a
/// missing or crashing glslang).
pub fn program() -> String {
    std::env::var("SHADELAB_GLSLANG").unwrap_or_else(|_| "glslangValidator".to_string())
}

/// A generous limit: glslang takes about 0.1 s per run; anything near this is a hang.
pub const TIME_LIMIT: Duration = Duration::from_secs(20);

/// One message glslang printed.
#[derive(Debug, Clone, PartialEq)]
pub struct GlslangMessage {
    pub severity: Severity,
    /// `None` for link errors, which name no file.
    pub stage: Option<Stage>,
    /// 1-based line in the text glslang was given.
    pub line: Option<usize>,
    /// The quoted token glslang blames (`'foo' : undeclared identifier`), if any.
    pub token: Option<String>,
    pub message: String,
}

/// glslang's verdict on the original pair.
#[derive(Debug, Clone)]
pub struct OriginalVerdict {
    pub accepted: bool,
    pub messages: Vec<GlslangMessage>,
}

/// glslang's SPIR-V for the adapted stages; `None` for a stage it rejected.
#[derive(Debug, Clone)]
pub struct AdaptedOutput {
    pub vertex: Option<Vec<u32>>,
    pub fragment: Option<Vec<u32>>,
    pub messages: Vec<GlslangMessage>,
}

/// Where glslang runs.
#[derive(Clone, Copy)]
pub enum Backend<'a> {
    /// One process per job: glslangValidator ([`program`]), or spirv-val for
    /// a validation (`spirv_val::program`).
    Validator,
    /// A job for a worker of this pool.
    Worker(&'a WorkerPool),
}

impl Backend<'_> {
    /// The worker pool when there is a worker program and `SHADELAB_GLSLANG`
    /// is not set; else glslangValidator.
    pub fn current() -> Backend<'static> {
        if std::env::var_os("SHADELAB_GLSLANG").is_some() {
            return Backend::Validator;
        }
        glslang_worker::shared().map_or(Backend::Validator, Backend::Worker)
    }
}

/// The name glslang sees for a stage's file: the ending tells it the stage,
/// and messages name it.
pub fn file_name(stage: Stage) -> &'static str {
    match stage {
        Stage::Vertex => "vertex.vert",
        Stage::Fragment => "fragment.frag",
    }
}

fn scratch_io(err: std::io::Error) -> ToolError {
    ToolError::Spawn {
        program: program(),
        source: err,
    }
}

/// Checks the original stages as desktop GLSL, linking them when both are
/// given, wherever glslang runs now ([`Backend::current`]).
pub fn check_original(stages: &[(Stage, &[u8])]) -> Result<OriginalVerdict, ToolError> {
    check_original_with(Backend::current(), stages)
}

/// [`check_original`] on the given backend.
pub fn check_original_with(
    backend: Backend,
    stages: &[(Stage, &[u8])],
) -> Result<OriginalVerdict, ToolError> {
    let (code, text) = match backend {
        Backend::Worker(pool) => {
            let out = pool.run(&glslang_worker::job(JobKind::Desktop, stages))?;
            (out.code, out.log)
        }
        Backend::Validator => {
            let out = validator_check(stages)?;
            (out.code, out.text())
        }
    };
    let messages = parse_messages(&text);
    let accepted = code == 0 && !messages.iter().any(|m| m.severity == Severity::Error);
    Ok(OriginalVerdict { accepted, messages })
}

/// `glslangValidator -d [-l] vertex.vert fragment.frag` in a scratch folder.
fn validator_check(stages: &[(Stage, &[u8])]) -> Result<super::subprocess::ToolOutput, ToolError> {
    let dir = ScratchDir::new("glslang").map_err(scratch_io)?;
    // `-d`: a file without `#version` is desktop GLSL 1.10, as GL reads it
    // (glslang's own default is GLSL ES 1.00).
    let mut args: Vec<&str> = vec!["-d"];
    if stages.len() > 1 {
        args.push("-l");
    }
    for (stage, bytes) in stages {
        std::fs::write(dir.path().join(file_name(*stage)), bytes).map_err(scratch_io)?;
        args.push(file_name(*stage));
    }
    run_tool(&program(), &args, Some(dir.path()), None, TIME_LIMIT)
}

/// Compiles the adapted stages to SPIR-V (`-V`, Vulkan 1.0), both in one job,
/// wherever glslang runs now ([`Backend::current`]).
pub fn compile_adapted(stages: &[(Stage, &str)]) -> Result<AdaptedOutput, ToolError> {
    compile_adapted_with(Backend::current(), stages)
}

/// [`compile_adapted`] on the given backend.
pub fn compile_adapted_with(
    backend: Backend,
    stages: &[(Stage, &str)],
) -> Result<AdaptedOutput, ToolError> {
    let pool = match backend {
        Backend::Worker(pool) => pool,
        Backend::Validator => return validator_compile(stages),
    };
    let bytes: Vec<(Stage, &[u8])> = stages.iter().map(|(s, t)| (*s, t.as_bytes())).collect();
    let out = pool.run(&glslang_worker::job(JobKind::Vulkan, &bytes))?;
    let has = |s: Stage| stages.iter().any(|(st, _)| *st == s);
    Ok(AdaptedOutput {
        vertex: has(Stage::Vertex)
            .then(|| out.spirv_of(Stage::Vertex))
            .flatten(),
        fragment: has(Stage::Fragment)
            .then(|| out.spirv_of(Stage::Fragment))
            .flatten(),
        messages: parse_messages(&out.log),
    })
}

/// `glslangValidator -V vertex.vert fragment.frag` in a scratch folder.
fn validator_compile(stages: &[(Stage, &str)]) -> Result<AdaptedOutput, ToolError> {
    let dir = ScratchDir::new("glslang-v").map_err(scratch_io)?;
    let mut args = vec!["-V"];
    for (stage, text) in stages {
        std::fs::write(dir.path().join(file_name(*stage)), text).map_err(scratch_io)?;
        args.push(file_name(*stage));
    }
    let out = run_tool(&program(), &args, Some(dir.path()), None, TIME_LIMIT)?;
    let read = |name: &str| -> Option<Vec<u32>> {
        let bytes = std::fs::read(dir.path().join(name)).ok()?;
        words_from_bytes(&bytes)
    };
    let has = |s: Stage| stages.iter().any(|(st, _)| *st == s);
    Ok(AdaptedOutput {
        vertex: has(Stage::Vertex).then(|| read("vert.spv")).flatten(),
        fragment: has(Stage::Fragment).then(|| read("frag.spv")).flatten(),
        messages: parse_messages(&out.text()),
    })
}

/// SPIR-V bytes -> words; `None` when the length is not a whole number of words.
pub fn words_from_bytes(bytes: &[u8]) -> Option<Vec<u32>> {
    if bytes.is_empty() || !bytes.len().is_multiple_of(4) {
        return None;
    }
    Some(
        bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect(),
    )
}

/// Parses glslang's output: `ERROR: FILE:LINE: 'token' : message`, the same with
/// `WARNING:`, and multi-line `ERROR: Linking ...` blocks. Summary lines
/// ("N compilation errors", "compilation terminated") carry no information and
/// are dropped.
pub fn parse_messages(output: &str) -> Vec<GlslangMessage> {
    let mut messages: Vec<GlslangMessage> = Vec::new();
    let mut in_link_block = false;
    for raw in output.lines() {
        let line = raw.trim_end();
        if in_link_block {
            if line.starts_with(char::is_whitespace) && !line.trim().is_empty() {
                if let Some(last) = messages.last_mut() {
                    last.message.push(' ');
                    last.message.push_str(line.trim());
                }
                continue;
            }
            in_link_block = false;
        }
        let (severity, rest) = if let Some(rest) = line.strip_prefix("ERROR: ") {
            (Severity::Error, rest)
        } else if let Some(rest) = line.strip_prefix("WARNING: ") {
            (Severity::Warning, rest)
        } else {
            continue;
        };
        if rest.starts_with("Linking") {
            in_link_block = true;
            messages.push(GlslangMessage {
                severity,
                stage: None,
                line: None,
                token: None,
                message: rest.to_string(),
            });
            continue;
        }
        let Some((file, line_no, text)) = split_location(rest) else {
            if !is_summary(rest) {
                messages.push(GlslangMessage {
                    severity,
                    stage: None,
                    line: None,
                    token: None,
                    message: rest.trim().to_string(),
                });
            }
            continue;
        };
        let (token, message) = split_token(text);
        if message == "compilation terminated" {
            continue;
        }
        messages.push(GlslangMessage {
            severity,
            stage: stage_of_file(file),
            line: Some(line_no),
            token,
            message,
        });
    }
    messages
}

fn is_summary(rest: &str) -> bool {
    rest.contains("compilation errors.") || rest.contains("No code generated")
}

fn stage_of_file(file: &str) -> Option<Stage> {
    if file.ends_with(".vert") {
        Some(Stage::Vertex)
    } else if file.ends_with(".frag") {
        Some(Stage::Fragment)
    } else {
        None
    }
}

/// `vertex.vert:6: rest` or `0:6: rest` -> (file, 6, rest).
fn split_location(rest: &str) -> Option<(&str, usize, &str)> {
    let (file, after) = rest.split_once(':')?;
    let (line, text) = after.split_once(':')?;
    let line: usize = line.trim().parse().ok()?;
    Some((file, line, text.trim()))
}

/// `'foo' : undeclared identifier` -> (Some("foo"), "undeclared identifier").
fn split_token(text: &str) -> (Option<String>, String) {
    if let Some(after_quote) = text.strip_prefix('\'') {
        if let Some((token, message)) = after_quote.split_once("' :") {
            let token = (!token.is_empty()).then(|| token.to_string());
            let message = message.trim();
            let message = match &token {
                Some(t) => format!("'{t}': {message}"),
                None => message.to_string(),
            };
            return (token, message);
        }
    }
    (None, text.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_lines_are_parsed_with_stage_line_and_token() {
        let out = "vertex.vert\nERROR: vertex.vert:6: 'undefined' : undeclared identifier \n\
                   ERROR: vertex.vert:6: '' : compilation terminated \n\
                   ERROR: 2 compilation errors.  No code generated.\n\n\nfragment.frag\n\
                   ERROR: fragment.frag:5: '' :  syntax error, unexpected RIGHT_BRACE, expecting COMMA or SEMICOLON\n\
                   WARNING: 0:3: 'attribute' : deprecated\n";
        let m = parse_messages(out);
        assert_eq!(m.len(), 3, "{m:?}");
        assert_eq!(m[0].stage, Some(Stage::Vertex));
        assert_eq!(m[0].line, Some(6));
        assert_eq!(m[0].token.as_deref(), Some("undefined"));
        assert_eq!(m[0].message, "'undefined': undeclared identifier");
        assert_eq!(m[1].stage, Some(Stage::Fragment));
        assert_eq!(m[1].token, None);
        assert!(m[1].message.starts_with("syntax error"), "{}", m[1].message);
        assert_eq!(m[2].severity, Severity::Warning);
        assert_eq!(m[2].stage, None);
    }

    #[test]
    fn link_blocks_are_joined_into_one_message() {
        let out = "ERROR: Linking unknown stage and fragment stages: Types must match:\n    \
                   unknown stage stage: \" float k\"\n    fragment stage: \" int k\"\n\n";
        let m = parse_messages(out);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].stage, None);
        assert!(m[0].message.contains("\" float k\""), "{}", m[0].message);
        assert!(m[0].message.contains("\" int k\""), "{}", m[0].message);
    }

    fn glslang_present() -> bool {
        let present = run_tool(&program(), &["--version"], None, None, TIME_LIMIT).is_ok();
        if !present {
            eprintln!("note: glslangValidator not found, glslang tests skipped");
        }
        present
    }

    #[test]
    fn the_original_pair_is_linked_and_a_type_mismatch_found() {
        if !glslang_present() {
            return;
        }
        let vs = b"#version 150\nuniform float k;\nin vec3 position;\nvoid main() { gl_Position = vec4(position * k, 1.0); }\n";
        let fs =
            b"#version 150\nuniform int k;\nout vec4 o;\nvoid main() { o = vec4(float(k)); }\n";
        let v = check_original(&[(Stage::Vertex, vs), (Stage::Fragment, fs)]).unwrap();
        assert!(!v.accepted);
        assert!(
            v.messages.iter().any(|m| m.message.contains("Linking")),
            "{:?}",
            v.messages
        );
        let fs_ok = b"#version 150\nuniform float k;\nout vec4 o;\nvoid main() { o = vec4(k); }\n";
        let v = check_original(&[(Stage::Vertex, vs), (Stage::Fragment, fs_ok)]).unwrap();
        assert!(v.accepted, "{:?}", v.messages);
    }

    #[test]
    fn adapted_text_compiles_to_spirv_per_stage() {
        if !glslang_present() {
            return;
        }
        let vs = "#version 450\nlayout(location = 0) in vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n";
        let fs = "#version 450\nlayout(location = 0) out vec4 o;\nvoid main() { o = vec4(1.0) }\n";
        let out = compile_adapted(&[(Stage::Vertex, vs), (Stage::Fragment, fs)]).unwrap();
        assert!(out.fragment.is_none());
        let err = out
            .messages
            .iter()
            .find(|m| m.stage == Some(Stage::Fragment))
            .expect("a fragment error");
        assert_eq!(err.line, Some(3));
        let fs_ok = fs.replace("(1.0) }", "(1.0); }");
        let out = compile_adapted(&[(Stage::Vertex, vs), (Stage::Fragment, &fs_ok)]).unwrap();
        assert_eq!(out.vertex.as_ref().map(|w| w[0]), Some(0x0723_0203));
        assert_eq!(out.fragment.as_ref().map(|w| w[0]), Some(0x0723_0203));
    }
}
