//! One `.shader_test` file up to what the GPU has to do: parse, requirements,
//! the two shaders through the one compile path, and the plan.
//!
//! In: a path and the compile options. Out: a [`Prepared`]: a verdict
//! already known (a skip with its reason, a failure with its message, `link
//! error` met) or a compiled pair with its [`Plan`] and framebuffer size.
//! Runs on the worker pool, many files at once. A shader without `#version`
//! gets the one `[require]` names, as `shader_runner` gives it;
//! `[vertex shader passthrough]` is `gl_Position = piglit_vertex`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::compiler::{
    compile_pair, CompileOptions, CompiledPair, PairSources, ShaderSource, Stage,
};

use super::commands::Command;
use super::locations;
use super::parse::{self, ShaderTest, ShaderText, VertexShader};
use super::require;
use super::script::{self, Plan};
use super::textures;
use super::Verdict;

/// Varying locations lavapipe offers (`maxVertexOutputComponents` 128 / 4).
const MAX_VARYING_LOCATIONS: u32 = 32;

/// A file made ready for the GPU, or decided without it.
pub enum Prepared {
    Decided {
        verdict: Verdict,
        message: Option<String>,
    },
    Ready {
        pair: Box<CompiledPair>,
        plan: Plan,
        size: (u32, u32),
    },
}

/// A prepared file and the seconds its preparation took.
pub struct PreparedFile {
    pub file: PathBuf,
    pub prepared: Prepared,
    pub seconds: f64,
}

fn decided(verdict: Verdict, message: impl Into<String>) -> Prepared {
    Prepared::Decided {
        verdict,
        message: Some(message.into()),
    }
}

pub fn prepare(file: &Path, opts: &CompileOptions) -> PreparedFile {
    let t = Instant::now();
    let prepared = match parse::read(file) {
        Ok(test) => prepare_parsed(&test, opts),
        Err(e) => decided(Verdict::Fail, e.to_string()),
    };
    PreparedFile {
        file: file.to_path_buf(),
        prepared,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// Why a parsed file is skipped before anything is compiled, if it is.
fn skip_reason(test: &ShaderTest) -> Option<String> {
    if let Some(u) = test.unsupported.first() {
        return Some(format!("line {}: {} is not supported", u.line, u.item));
    }
    if let Some(c) = test
        .commands
        .iter()
        .find(|c| matches!(c.item, Command::Unsupported(_)))
    {
        if let Command::Unsupported(what) = &c.item {
            return Some(format!("line {}: `{what}` is not supported", c.line));
        }
    }
    if test.vertex.is_none() {
        return Some(
            "no [vertex shader]: fixed-function vertex processing is not supported".into(),
        );
    }
    if test.fragment.is_none() {
        return Some(
            "no [fragment shader]: fixed-function fragment processing is not supported".into(),
        );
    }
    None
}

fn prepare_parsed(test: &ShaderTest, opts: &CompileOptions) -> Prepared {
    let requirements: Vec<_> = test.requirements.iter().map(|r| r.item.clone()).collect();
    let setup = match require::check(&requirements) {
        Ok(s) => s,
        Err(reason) => return decided(Verdict::Skip, reason),
    };
    if let Some(reason) = skip_reason(test) {
        return decided(Verdict::Skip, reason);
    }
    let (Some(vertex), Some(fragment)) = (&test.vertex, &test.fragment) else {
        return decided(Verdict::Skip, "a stage is missing");
    };
    let version = setup.glsl_version;
    let source = |stage: Stage, label: &str, text: String| ShaderSource {
        path: PathBuf::from(format!("{} [{label}]", test.path.display())),
        bytes: text.into_bytes(),
        stage,
    };
    let vertex_text = match vertex {
        VertexShader::Source(t) => versioned(t, version),
        VertexShader::Passthrough => passthrough(version),
    };
    let sources = PairSources {
        name: test.path.display().to_string(),
        vertex: source(Stage::Vertex, "vertex shader", vertex_text),
        fragment: source(
            Stage::Fragment,
            "fragment shader",
            versioned(fragment, version),
        ),
    };
    let expects_link_error = test.commands.iter().any(|c| c.item == Command::LinkError);
    let compiled = match compile_pair(&sources, opts) {
        Ok(c) => c,
        Err(_) if expects_link_error => {
            return Prepared::Decided {
                verdict: Verdict::Pass,
                message: None,
            }
        }
        Err(failure) => return decided(Verdict::Fail, failure.report().trim_end().to_string()),
    };
    if expects_link_error {
        return decided(
            Verdict::Fail,
            "`link error` expected, but the program compiled and linked",
        );
    }
    let pair = compiled.pair;
    if let Some(t) = pair
        .interface
        .textures
        .iter()
        .find(|t| textures::sampler_target(&t.kind).is_none())
    {
        return decided(
            Verdict::Skip,
            format!(
                "sampler `{}`: `{}` textures are not supported by shader-test",
                t.name, t.kind
            ),
        );
    }
    if let Some(m) = pair
        .interface
        .vertex_inputs
        .iter()
        .find(|i| i.ty.columns() > 1)
    {
        return decided(
            Verdict::Skip,
            format!("matrix vertex input `{}` is not supported", m.name),
        );
    }
    // lavapipe crashes (not an error) on more varying locations than it offers.
    let used = locations::output_locations(&pair.vertex_spv);
    if used > MAX_VARYING_LOCATIONS {
        return decided(
            Verdict::Fail,
            format!(
                "the varyings take {used} locations; the device offers {MAX_VARYING_LOCATIONS} \
                 (Vulkan gives each array element a location; GL packs them into components)"
            ),
        );
    }
    let data = test.vertex_data.as_ref().map(|d| &d.item);
    match script::plan(&test.commands, &pair.interface, data, setup.size) {
        Ok(plan) => Prepared::Ready {
            pair: Box::new(pair),
            plan,
            size: setup.size,
        },
        Err(message) => decided(Verdict::Fail, message),
    }
}

/// The shader's text, with `#version` on its (blank) first line when it has none.
fn versioned(text: &ShaderText, version: u32) -> String {
    if text.has_version {
        return text.padded.clone();
    }
    // The padding is `header_line` (at least one) newlines: the directive takes
    // the first line's place, so line numbers stay those of the file.
    format!("#version {version}{}", text.padded)
}

/// `shader_runner`'s passthrough vertex shader.
fn passthrough(version: u32) -> String {
    let input = if version >= 130 { "in" } else { "attribute" };
    format!("#version {version}\n{input} vec4 piglit_vertex;\nvoid main() {{ gl_Position = piglit_vertex; }}\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_version_is_added_on_the_first_line_keeping_line_numbers() {
        let t = ShaderText {
            header_line: 3,
            padded: "\n\n\nvoid main() {}\n".into(),
            has_version: false,
        };
        let v = versioned(&t, 130);
        assert_eq!(v.lines().next(), Some("#version 130"));
        assert_eq!(v.lines().nth(3), Some("void main() {}"));
        assert!(passthrough(110).contains("attribute vec4 piglit_vertex"));
        assert!(passthrough(150).contains("in vec4 piglit_vertex"));
    }
}
