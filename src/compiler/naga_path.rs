//! Adapted Vulkan GLSL 450 text -> naga module -> validation -> SPIR-V.
//!
//! In: one stage's adapted text. Out: SPIR-V words, or a [`NagaError`] whose spans
//! are byte ranges into the adapted text (the driver maps them to the student's
//! file). Refuses what naga's front end or validator rejects; a panic anywhere in
//! naga (its SPIR-V writer panics on some valid input, e.g. a struct member passed
//! as an `out` argument) is caught and returned as [`NagaError::Panicked`], with the
//! default panic message kept off the terminal.
//!
//! The SPIR-V is written without `ADJUST_COORDINATE_SPACE` (no negated
//! `gl_Position.y`) and without frag-depth clamping, so it renders like glslang's.
//! `DEBUG` stays on: it emits the `OpName`s that reflection reads member names from.
//!
//! One form is refused before naga sees it, because naga gets it wrong without
//! an error: `gl_ClipDistance`. Redeclared (`out float gl_ClipDistance[8];`),
//! naga makes it an ordinary output at location 0, so nothing is clipped; used
//! as the built-in, its validator refuses it. Refusing it sends the stage to
//! glslang, whose SPIR-V clips.

use std::cell::Cell;
use std::ops::Range;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use super::Stage;

#[derive(Debug, Clone, thiserror::Error)]
pub enum NagaError {
    /// The GLSL front end rejected the text.
    #[error("{}", .0.first().map(|e| e.message.as_str()).unwrap_or("naga rejected the shader"))]
    Parse(Vec<SpannedMessage>),
    /// The module parsed but failed naga's validator.
    #[error("{}", .0.message)]
    Invalid(SpannedMessage),
    /// The SPIR-V writer returned an error.
    #[error("naga's SPIR-V writer failed: {0}")]
    Write(String),
    /// naga panicked; the message is the panic payload.
    #[error("naga panicked: {0}")]
    Panicked(String),
}

/// A message with an optional byte range in the adapted text.
#[derive(Debug, Clone, PartialEq)]
pub struct SpannedMessage {
    pub message: String,
    pub span: Option<Range<usize>>,
    /// Further explanation (naga's error chain).
    pub notes: Vec<String>,
}

/// The options every compile uses, see the module doc.
fn writer_options() -> naga::back::spv::Options<'static> {
    use naga::back::spv::WriterFlags;
    naga::back::spv::Options {
        lang_version: (1, 0),
        flags: WriterFlags::DEBUG | WriterFlags::LABEL_VARYINGS,
        ..naga::back::spv::Options::default()
    }
}

/// Compiles one stage of adapted text to SPIR-V.
pub fn compile_stage(text: &str, stage: Stage) -> Result<Vec<u32>, NagaError> {
    guarded(|| compile_unguarded(text, stage))
        .unwrap_or_else(|message| Err(NagaError::Panicked(message)))
}

/// The first use of a built-in naga miscompiles or refuses (see the module
/// documentation), as the error naga would give.
fn unsupported_builtin(text: &str) -> Option<NagaError> {
    const NAME: &str = "gl_ClipDistance";
    if !text.contains(NAME) {
        return None;
    }
    let token = crate::compiler::adapt::lex::tokenize(text)
        .into_iter()
        .find(|t| !t.is_trivia() && &text[t.span.clone()] == NAME)?;
    Some(NagaError::Parse(vec![SpannedMessage {
        message: format!(
            "naga does not compile `{NAME}`: a redeclared one becomes an ordinary \
             output (nothing would be clipped), the built-in fails its validator"
        ),
        span: Some(token.span),
        notes: Vec::new(),
    }]))
}

fn compile_unguarded(text: &str, stage: Stage) -> Result<Vec<u32>, NagaError> {
    if let Some(e) = unsupported_builtin(text) {
        return Err(e);
    }
    let shader_stage = match stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
    };
    let module = naga::front::glsl::Frontend::default()
        .parse(&naga::front::glsl::Options::from(shader_stage), text)
        .map_err(|errors| {
            NagaError::Parse(
                errors
                    .errors
                    .iter()
                    .map(|e| SpannedMessage {
                        message: e.kind.to_string(),
                        span: e.meta.to_range(),
                        notes: Vec::new(),
                    })
                    .collect(),
            )
        })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| NagaError::Invalid(validation_message(&e)))?;
    naga::back::spv::write_vec(&module, &info, &writer_options(), None)
        .map_err(|e| NagaError::Write(e.to_string()))
}

/// The validator's whole chain of causes in one message (`Entry point main at
/// Vertex is invalid` alone says nothing), at the innermost span it gives.
fn validation_message(err: &naga::WithSpan<naga::valid::ValidationError>) -> SpannedMessage {
    let mut chain = vec![err.as_inner().to_string()];
    let mut source: Option<&dyn std::error::Error> = std::error::Error::source(err.as_inner());
    while let Some(next) = source {
        let text = next.to_string();
        if chain.last() != Some(&text) {
            chain.push(text);
        }
        source = next.source();
    }
    let labels: Vec<String> = err
        .spans()
        .filter(|(_, label)| !label.is_empty())
        .map(|(_, label)| label.clone())
        .collect();
    SpannedMessage {
        message: chain.join(": "),
        span: err.spans().filter_map(|(span, _)| span.to_range()).last(),
        notes: labels,
    }
}

thread_local! {
    /// Set while this thread runs naga under [`guarded`]: the shared panic hook
    /// then stays quiet for this thread only, so a panic elsewhere still prints.
    static QUIET_PANICS: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f`, turning a panic into `Err(message)` without printing the default
/// panic report. The hook is installed once and only silences threads inside
/// `guarded`, so parallel compiles and unrelated panics are unaffected.
pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !QUIET_PANICS.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was_quiet = QUIET_PANICS.with(|q| q.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    QUIET_PANICS.with(|q| q.set(was_quiet));
    result.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const VERT: &str = "#version 450
layout(std140, set = 0, binding = 0) uniform ShadelabUniforms { mat4 ModelViewProjection; float k; };
layout(location = 0) in vec3 position;
layout(location = 0) out vec3 c;
void main() { gl_Position = ModelViewProjection * vec4(position, 1.0); c = vec3(k); }
";

    #[test]
    fn valid_text_becomes_spirv_without_y_flip() {
        let words = compile_stage(VERT, Stage::Vertex).unwrap();
        assert_eq!(words[0], 0x0723_0203, "SPIR-V magic");
        // ADJUST_COORDINATE_SPACE would negate gl_Position.y with an OpFNegate;
        // this shader negates nothing.
        const OP_FNEGATE: u32 = 127;
        assert!(!words[5..]
            .iter()
            .any(|w| w & 0xffff == OP_FNEGATE && w >> 16 == 4));
    }

    #[test]
    fn parse_errors_carry_spans_into_the_text() {
        let text = "#version 450\nlayout(location = 0) out vec4 o;\nvoid main() { o = undefined_thing; }\n";
        let err = compile_stage(text, Stage::Fragment).unwrap_err();
        let NagaError::Parse(errors) = err else {
            panic!("expected a parse error, got {err:?}")
        };
        let span = errors[0].span.clone().expect("a span");
        assert_eq!(&text[span], "undefined_thing");
    }

    #[test]
    fn the_writer_panic_on_member_out_arguments_is_caught() {
        // naga 31 validates this, then its SPIR-V writer panics ("not cached").
        let text = "#version 450
struct S { float v; };
layout(location = 0) out vec4 o;
void set_one(out float x) { x = 1.0; }
void main() { S s; set_one(s.v); o = vec4(s.v); }
";
        match compile_stage(text, Stage::Fragment) {
            Err(NagaError::Panicked(message)) => assert!(!message.is_empty()),
            other => panic!("expected a caught panic, got {other:?}"),
        }
    }

    #[test]
    fn guarded_passes_values_through_and_catches_string_panics() {
        assert_eq!(guarded(|| 7), Ok(7));
        let n = 3;
        assert_eq!(
            guarded(|| -> i32 { panic!("boom {n}") }),
            Err("boom 3".to_string())
        );
    }
}
