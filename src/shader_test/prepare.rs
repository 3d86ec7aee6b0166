//! One `.shader_test` file up to what the GPU has to do: parse, requirements,
//! the two shaders through the one compile path, and the plan.
//!
//! In: a path and the compile options. Out: a [`Prepared`]: a verdict
//! already known (a skip with its reason, a failure with its message, `link
//! error` met) or a compiled pair with its [`Plan`] and framebuffer size.
//! Runs on the worker pool, many files at once. A shader without `#version`
//! gets the one `[require]` names, as `shader_runner` gives it;
//! `[vertex shader passthrough]` is `gl_Position = piglit_vertex`; several
//! sections of one stage are linked into one text (`link`); a missing stage
//! is GL's fixed-function one (`fixed_function`); a vertex stage that clips
//! gets its clip distances from the clip rewrite (`clip`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::compiler::{
    compile_pair, compile_single, CompileOptions, CompiledPair, PairSources, ShaderSource, Stage,
};

use super::clip;
use super::commands::{Command, DrawMode};
use super::fixed_function::{self, mentions};
use super::link::{link_stage, LinkError};
use super::locations;
use super::parse::{self, ShaderTest, VertexShader};
use super::point_size;
use super::primitive_id;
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
    if test.vertex.is_none() && test.fragment.is_empty() {
        return Some("no shaders: a program of fixed-function stages only".into());
    }
    None
}

/// Why a file's stages give no program to compile.
enum StageError {
    /// GL's linker refuses the program.
    Link(String),
    Skip(String),
}

/// The two stages' texts with their labels: the file's sections linked, a
/// missing stage synthesised, the vertex stage's clipping added.
fn stage_texts(test: &ShaderTest, version: u32) -> Result<[(String, String); 2], StageError> {
    let link = |units| {
        link_stage(units, version).map_err(|e| match e {
            LinkError::Gl(_) => StageError::Link(e.to_string()),
            LinkError::Unsupported(m) => StageError::Skip(m),
        })
    };
    let planes = clip_planes(&test.commands);
    let fragment = match test.fragment.as_slice() {
        [] => None,
        units => Some(link(units)?),
    };
    let vertex = match (&test.vertex, &fragment) {
        (Some(VertexShader::Source(units)), _) => ("vertex shader".into(), link(units)?),
        (Some(VertexShader::Passthrough), _) => ("vertex shader".into(), passthrough(version)),
        (None, Some(f)) => (
            "fixed-function vertex stage".into(),
            fixed_function::vertex_stage(f, planes > 0).map_err(StageError::Skip)?,
        ),
        (None, None) => return Err(StageError::Skip("no shaders".into())),
    };
    let fragment = match fragment {
        Some(f) if mentions(&f, "gl_PrimitiveID") => {
            ("fragment shader".into(), primitive_id::rewrite(&f))
        }
        Some(f) => ("fragment shader".into(), f),
        None => (
            "fixed-function fragment stage".into(),
            fixed_function::fragment_stage(&vertex.1).map_err(StageError::Skip)?,
        ),
    };
    let (label, mut text) = vertex;
    if draws_points(&test.commands) {
        let program_size = test
            .commands
            .iter()
            .any(|c| c.item == Command::ProgramPointSize);
        if let Some(sized) = point_size::rewrite(&text, program_size) {
            text = sized;
        }
    }
    if planes > 0 || mentions(&text, "gl_ClipDistance") || mentions(&text, "gl_ClipVertex") {
        text = clip::rewrite(&text, planes);
    }
    Ok([(label, text), fragment])
}

/// Whether a `draw arrays GL_POINTS` is among the commands.
fn draws_points(commands: &[parse::Located<Command>]) -> bool {
    commands.iter().any(|c| {
        matches!(
            c.item,
            Command::DrawArrays {
                mode: DrawMode::Points,
                ..
            }
        )
    })
}

/// How many user clip planes the commands name (one past the highest).
fn clip_planes(commands: &[parse::Located<Command>]) -> usize {
    commands
        .iter()
        .filter_map(|c| match c.item {
            Command::ClipPlane(n, _) | Command::ClipEnable(n, _) => Some(n + 1),
            _ => None,
        })
        .max()
        .unwrap_or(0)
}

/// A pair that did not compile where the file expects `link error`: as
/// piglit's `shader_runner`, which compiles each shader before `[test]`
/// runs and checks only the link, the file passes when each stage compiles
/// on its own (the link failed), and fails with the stage's diagnostics when
/// one does not.
fn link_failure(sources: &PairSources, opts: &CompileOptions) -> Prepared {
    for stage in [&sources.vertex, &sources.fragment] {
        if let Err(failure) = compile_single(stage, opts) {
            return decided(
                Verdict::Fail,
                format!(
                    "`link error` expected, but a shader does not compile:\n{}",
                    failure.report().trim_end()
                ),
            );
        }
    }
    Prepared::Decided {
        verdict: Verdict::Pass,
        message: None,
    }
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
    let expects_link_error = test.commands.iter().any(|c| c.item == Command::LinkError);
    let [(vertex_label, vertex), (fragment_label, fragment)] =
        match stage_texts(test, setup.glsl_version) {
            Ok(texts) => texts,
            Err(StageError::Skip(reason)) => return decided(Verdict::Skip, reason),
            Err(StageError::Link(_)) if expects_link_error => {
                return Prepared::Decided {
                    verdict: Verdict::Pass,
                    message: None,
                }
            }
            Err(StageError::Link(message)) => return decided(Verdict::Fail, message),
        };
    let source = |stage: Stage, label: &str, text: String| ShaderSource {
        path: PathBuf::from(format!("{} [{label}]", test.path.display())),
        bytes: text.into_bytes(),
        stage,
    };
    let sources = PairSources {
        name: test.path.display().to_string(),
        vertex: source(Stage::Vertex, &vertex_label, vertex),
        fragment: source(Stage::Fragment, &fragment_label, fragment),
    };
    let compiled = match compile_pair(&sources, opts) {
        Ok(c) => c,
        Err(_) if expects_link_error => return link_failure(&sources, opts),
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

/// `shader_runner`'s passthrough vertex shader.
fn passthrough(version: u32) -> String {
    let input = if version >= 130 { "in" } else { "attribute" };
    format!("#version {version}\n{input} vec4 piglit_vertex;\nvoid main() {{ gl_Position = piglit_vertex; }}\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_passthrough_shader_follows_the_version() {
        assert!(passthrough(110).contains("attribute vec4 piglit_vertex"));
        assert!(passthrough(150).contains("in vec4 piglit_vertex"));
    }

    #[test]
    fn missing_stages_are_synthesised_and_clipping_added() {
        let test = parse::parse(
            std::path::Path::new("t.shader_test"),
            b"[require]\nGLSL >= 1.10\n[fragment shader]\nvoid main() { gl_FragColor = gl_Color; }\n[test]\nclip plane 1 1 0 0 0\nenable GL_CLIP_PLANE1\n",
        )
        .unwrap();
        let Ok([(vl, vs), (fl, fs)]) = stage_texts(&test, 110) else {
            panic!("stages")
        };
        assert_eq!(
            (vl.as_str(), fl.as_str()),
            ("fixed-function vertex stage", "fragment shader")
        );
        assert!(vs.contains("gl_FrontColor = gl_Color;") && vs.contains("shadelab_user_main"));
        assert!(vs.contains("shadelab_ClipPlane1") && vs.starts_with("#version 130"));
        assert_eq!(
            fs.lines().nth(3),
            Some("void main() { gl_FragColor = gl_Color; }")
        );
        assert_eq!(clip_planes(&test.commands), 2);
    }
}
