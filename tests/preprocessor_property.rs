//! A property of the preprocessor and the adapter after it: rewriting a
//! reference solution in ways GLSL says change nothing must change nothing.
//!
//! Each case takes one of the reference pairs (`glsl/`) and applies a list of
//! edits drawn by proptest: block and line comments at random token
//! boundaries, `#if 0` blocks of garbage between lines, object-like macros
//! standing for any name or number (keywords, types, framework matrices, the
//! sampler, uniforms, `main`), function-like macros around a uniform's read,
//! and blocks and `for` loops whose locals shadow a uniform. The variant must
//! compile with naga (no fallback to glslang's SPIR-V) and draw its scene's
//! picture exactly as the original does (within 1/255). A failure shrinks to
//! the fewest edits that still fail.
//!
//! `cargo test` runs proptest's default 256 cases (`PROPTEST_CASES` sets
//! another count); `tools/preprocessor-property N` runs N in a release build.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use shadelab::compiler::adapt::lex::{tokenize, TokenKind};
use shadelab::compiler::{
    compile_pair, discover::find_pair, CompileOptions, CompilerKind, PairSources, ShaderSource,
};
use shadelab::render::{RenderOutput, Renderer, RendererOptions};
use shadelab::scene::Scene;
use std::cell::RefCell;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// One edit of a stage's text; positions are fractions of what they choose
/// from, so any list of edits applies to any stage.
#[derive(Debug, Clone)]
enum EditKind {
    BlockComment(String),
    LineComment(String),
    DeadBlock(String),
    /// `#define M_k WORD` for one occurrence of a word.
    NameMacro,
    /// `#define C_k NUMBER` for one occurrence of a number.
    NumberMacro,
    /// `F_k(uniform)` with `#define F_k(x) (x)`.
    CallMacro,
    /// `{ TYPE U = ...; }` at the start of a function body, U a uniform.
    ShadowingBlock,
    /// `for (TYPE U = ...; ...) {}` at the start of a function body.
    ShadowingLoop,
}

#[derive(Debug, Clone)]
struct Edit {
    kind: EditKind,
    /// Where, as a fraction of the candidates.
    at: f64,
    vertex: bool,
}

/// Text a comment or a dead block may hold: no comment ends, no newline
/// ending a directive, and a little of everything else.
fn garbage() -> impl Strategy<Value = String> {
    proptest::string::string_regex("[a-zA-Z0-9 _@$%^&*()\\[\\]{};:,.<>?!~|=+\\-'\"é→漢]{0,24}")
        .expect("a valid pattern")
        .prop_map(|s| {
            s.replace("*/", "* /")
                .replace("/*", "/ *")
                .replace("//", "/ /")
        })
}

fn edit() -> impl Strategy<Value = Edit> {
    let kind = prop_oneof![
        garbage().prop_map(EditKind::BlockComment),
        garbage().prop_map(EditKind::LineComment),
        garbage().prop_map(EditKind::DeadBlock),
        Just(EditKind::NameMacro),
        Just(EditKind::NameMacro),
        Just(EditKind::NumberMacro),
        Just(EditKind::CallMacro),
        Just(EditKind::ShadowingBlock),
        Just(EditKind::ShadowingLoop),
    ];
    (kind, 0.0..1.0f64, any::<bool>()).prop_map(|(kind, at, vertex)| Edit { kind, at, vertex })
}

/// What a token of a reference file is, for choosing where an edit goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Word,
    Number,
    Other,
}

/// The tokens of a reference file (the adapter's tokenizer), without white
/// space, comments and directive lines.
fn tokens(text: &str) -> Vec<(std::ops::Range<usize>, Kind)> {
    tokenize(text)
        .into_iter()
        .filter(|t| !t.is_trivia())
        .map(|t| {
            let kind = match t.kind {
                TokenKind::Ident => Kind::Word,
                TokenKind::Number => Kind::Number,
                _ => Kind::Other,
            };
            (t.span, kind)
        })
        .collect()
}

fn pick<T: Clone>(items: &[T], at: f64) -> Option<T> {
    (!items.is_empty())
        .then(|| items[((at * items.len() as f64) as usize).min(items.len() - 1)].clone())
}

/// The uniforms a stage declares: (type, name).
fn uniforms(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|l| {
            let mut w = l.trim().strip_prefix("uniform ")?.split_whitespace();
            let ty = w.next()?;
            let name = w.next()?.trim_end_matches(';');
            let plain = ["float", "int", "bool", "vec2", "vec3", "vec4"].contains(&ty);
            (plain && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
                .then(|| (ty.to_string(), name.to_string()))
        })
        .collect()
}

/// A value of `ty` for a shadowing local.
fn value_of(ty: &str) -> &'static str {
    match ty {
        "float" => "1.5",
        "int" => "3",
        "bool" => "true",
        "vec2" => "vec2(2.0)",
        "vec3" => "vec3(2.0)",
        _ => "vec4(2.0)",
    }
}

/// Applies `edits` (those for this stage) to `text`.
fn apply(text: &str, edits: &[&Edit], stage_tag: &str) -> String {
    let version_end = text.find('\n').map_or(text.len(), |i| i + 1);
    // (insert at, text); defines go after the `#version` line.
    let mut inserts: Vec<(usize, String)> = Vec::new();
    let mut replaces: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    let toks = tokens(text);
    let code: Vec<_> = toks
        .iter()
        .filter(|(r, _)| r.start >= version_end)
        .cloned()
        .collect();
    let line_ends: Vec<usize> = text
        .match_indices('\n')
        .map(|(i, _)| i)
        .filter(|&i| i >= version_end)
        .collect();
    let bodies: Vec<usize> = text
        .match_indices(") {\n")
        .map(|(i, _)| i + 4)
        .filter(|&i| i > version_end)
        .collect();
    let uniforms = uniforms(text);
    let mut defines = String::new();
    let mut taken: Vec<std::ops::Range<usize>> = Vec::new();
    for (k, e) in edits.iter().enumerate() {
        let name = format!("{stage_tag}{k}");
        match &e.kind {
            EditKind::BlockComment(g) => {
                if let Some((r, _)) = pick(&code, e.at) {
                    inserts.push((r.start, format!("/*{g}*/")));
                }
            }
            EditKind::LineComment(g) => {
                if let Some(at) = pick(&line_ends, e.at) {
                    inserts.push((at, format!(" //{g}")));
                }
            }
            EditKind::DeadBlock(g) => {
                // At a line's end, so that a line comment there cannot take
                // the `#if` in.
                if let Some(at) = pick(&line_ends, e.at) {
                    inserts.push((at, format!("\n#if 0\n{g}\n  # x{g}\n#endif")));
                }
            }
            EditKind::NameMacro | EditKind::NumberMacro => {
                let want = if matches!(e.kind, EditKind::NameMacro) {
                    Kind::Word
                } else {
                    Kind::Number
                };
                let choices: Vec<_> = code
                    .iter()
                    .filter(|(r, k)| *k == want && !taken.contains(r))
                    .cloned()
                    .collect();
                if let Some((r, _)) = pick(&choices, e.at) {
                    defines.push_str(&format!("#define M_{name} {}\n", &text[r.clone()]));
                    replaces.push((r.clone(), format!("M_{name}")));
                    taken.push(r);
                }
            }
            EditKind::CallMacro => {
                let reads: Vec<_> = code
                    .iter()
                    .filter(|(r, k)| {
                        *k == Kind::Word
                            && !taken.contains(r)
                            && uniforms.iter().any(|(_, u)| *u == text[r.clone()])
                            && !text[..r.start]
                                .trim_end()
                                .ends_with(|c: char| c.is_ascii_alphanumeric())
                    })
                    .cloned()
                    .collect();
                if let Some((r, _)) = pick(&reads, e.at) {
                    defines.push_str(&format!("#define F_{name}(x) (x)\n"));
                    replaces.push((r.clone(), format!("F_{name}({})", &text[r.clone()])));
                    taken.push(r);
                }
            }
            EditKind::ShadowingBlock | EditKind::ShadowingLoop => {
                if let (Some(at), Some((ty, u))) =
                    (pick(&bodies, e.at), pick(&uniforms, 1.0 - e.at))
                {
                    let v = value_of(&ty);
                    let piece = match e.kind {
                        EditKind::ShadowingBlock => {
                            format!("    {{ {ty} {u} = {v}; {u} = {u}; }}\n")
                        }
                        _ => format!("    for ({ty} {u} = {v}; false; ) {{ {u} = {u}; }}\n"),
                    };
                    inserts.push((at, piece));
                }
            }
        }
    }
    inserts.push((version_end, defines));
    let mut out = String::with_capacity(text.len() * 2);
    let mut edits: Vec<(usize, usize, String)> = replaces
        .into_iter()
        .map(|(r, t)| (r.start, r.end, t))
        .chain(inserts.into_iter().map(|(at, t)| (at, at, t)))
        .collect();
    edits.sort_by_key(|e| (e.0, e.1));
    let mut at = 0;
    for (start, end, piece) in edits {
        if start < at {
            continue;
        }
        out.push_str(&text[at..start]);
        out.push_str(&piece);
        at = end;
    }
    out.push_str(&text[at..]);
    out
}

struct Reference {
    scene: Scene,
    sources: PairSources,
    picture: RenderOutput,
}

/// Draws `sources` in `scene` from naga's SPIR-V, small.
fn draw(
    renderer: &mut Renderer,
    scene: &Scene,
    sources: &PairSources,
) -> Result<RenderOutput, String> {
    let options = CompileOptions {
        glslang: false,
        force: Some(CompilerKind::Naga),
        cache: None,
        ..CompileOptions::default()
    };
    let compiled = compile_pair(sources, &options).map_err(|f| format!("{:#?}", f.diagnostics))?;
    let mesh = scene.load_mesh().map_err(|e| e.to_string())?;
    let map = scene.load_normal_map().map_err(|e| e.to_string())?;
    let mut settings = scene.render_settings();
    settings.size = (40, 40);
    let out = renderer
        .render(&compiled.pair, &mesh, map.as_ref(), &settings)
        .map_err(|e| e.to_string())?;
    let messages = renderer.validation_messages();
    if !messages.is_empty() {
        return Err(messages.join("\n"));
    }
    Ok(out)
}

#[test]
fn meaning_preserving_rewrites_of_the_reference_pairs_draw_the_same_picture() {
    let renderer = RefCell::new(
        Renderer::new(RendererOptions {
            validation: true,
            cache_dir: None,
            ..RendererOptions::default()
        })
        .expect("lavapipe and the validation layers are installed (tools/setup)"),
    );
    let names = [
        "simple",
        "halflife",
        "phong_a",
        "phong_b",
        "blinnphong",
        "toon",
        "uv",
        "aniso",
        "cooktorrance",
    ];
    let references: Vec<Reference> = names
        .iter()
        .map(|n| {
            let scene = Scene::find(n, &root().join("scenes")).unwrap_or_else(|e| panic!("{e}"));
            let sources =
                find_pair(&root().join("glsl"), &scene.shader).unwrap_or_else(|e| panic!("{e}"));
            let picture = draw(&mut renderer.borrow_mut(), &scene, &sources)
                .unwrap_or_else(|e| panic!("{n}: {e}"));
            Reference {
                scene,
                sources,
                picture,
            }
        })
        .collect();
    let config = Config {
        failure_persistence: None,
        ..Config::default()
    };
    let strategy = (
        0..references.len(),
        proptest::collection::vec(edit(), 1..12),
    );
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |(which, edits)| {
        let r = &references[which];
        let text = |s: &ShaderSource| String::from_utf8(s.bytes.clone()).expect("UTF-8");
        let (vs, fs) = (text(&r.sources.vertex), text(&r.sources.fragment));
        let mine = |vertex: bool| {
            edits
                .iter()
                .filter(|e| e.vertex == vertex)
                .collect::<Vec<_>>()
        };
        let variant = PairSources {
            name: r.sources.name.clone(),
            vertex: ShaderSource::new(
                &r.sources.vertex.path,
                apply(&vs, &mine(true), "v").into_bytes(),
                r.sources.vertex.stage,
            ),
            fragment: ShaderSource::new(
                &r.sources.fragment.path,
                apply(&fs, &mine(false), "f").into_bytes(),
                r.sources.fragment.stage,
            ),
        };
        let shown = || {
            format!(
                "---- vertex ----\n{}\n---- fragment ----\n{}",
                String::from_utf8_lossy(&variant.vertex.bytes),
                String::from_utf8_lossy(&variant.fragment.bytes)
            )
        };
        let out = draw(&mut renderer.borrow_mut(), &r.scene, &variant)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{}", shown())))?;
        let a = &r.picture;
        let mut worst = 0.0f32;
        for y in 0..a.height {
            for x in 0..a.width {
                let (p, q) = (a.pixel(x, y), out.pixel(x, y));
                for c in 0..4 {
                    worst = worst.max((p[c] - q[c]).abs());
                }
            }
        }
        prop_assert!(worst <= 1.0 / 255.0, "differs by {worst}:\n{}", shown());
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
