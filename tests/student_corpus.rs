//! The student-style corpus (`tests/student_corpus/`): pairs written the way
//! students and tutorials write GLSL 1.50 (comments anywhere, macros naming
//! uniforms and samplers, `#if` choosing declarations, shadowing, several
//! declarators, BOMs, CRLF, tabs), each file with the verdict of Mesa's GL
//! compiler recorded in `mesa-verdicts.tsv` by `tools/mesa-verdicts`.
//!
//! shadelab must give every pair Mesa's verdict; every pair Mesa accepts must
//! be drawn from naga's own SPIR-V (no fallback to glslang's), and draw the
//! picture of the same program written plainly (`plain/`), within 1/255.

mod common;

use common::pair_names;
use shadelab::compiler::{compile_pair, discover::find_pair, CompileOptions, CompilerKind};
use shadelab::model::{self, ModelOptions};
use shadelab::render::{RenderSettings, Renderer, RendererOptions};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/student_corpus")
}

/// Mesa's verdict on each file: file name -> accepted.
fn mesa_verdicts() -> BTreeMap<String, bool> {
    let text = std::fs::read_to_string(corpus().join("mesa-verdicts.tsv"))
        .expect("tests/student_corpus/mesa-verdicts.tsv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (file, verdict) = l.split_once('\t').expect("FILE<TAB>VERDICT");
            assert!(matches!(verdict, "pass" | "fail"), "{l}");
            (file.to_string(), verdict == "pass")
        })
        .collect()
}

/// Where shadelab's verdict is not Mesa's, on purpose: (pair, why). Each is
/// asserted to differ, so the list cannot outlive its reason.
const NOT_MESAS_VERDICT: [(&str, &str); 2] = [
    // Mesa's compiler takes the text it is given, and a byte-order mark is
    // text before `#version`; shadelab reads a file from a Windows editor as
    // the student meant it (`ShaderSource::new` drops the mark).
    (
        "BomAtStart",
        "a UTF-8 byte-order mark is read as the editor meant it",
    ),
    (
        "BomCrlfWindows",
        "a UTF-8 byte-order mark is read as the editor meant it",
    ),
];

/// The options every command compiles with, without the user's cache.
fn options() -> CompileOptions {
    CompileOptions {
        cache: None,
        ..CompileOptions::standard()
    }
}

#[test]
fn every_pair_gets_mesas_verdict_and_errors_name_the_file_mesa_refuses() {
    let verdicts = mesa_verdicts();
    let pairs = corpus().join("pairs");
    let names = pair_names(&pairs);
    assert!(names.len() >= 100, "the corpus has {} pairs", names.len());
    let mut wrong = Vec::new();
    for name in &names {
        let (vs, fs) = (format!("vs{name}.txt"), format!("fs{name}.txt"));
        let mesa = |f: &str| {
            *verdicts
                .get(f)
                .unwrap_or_else(|| panic!("no verdict for {f}"))
        };
        let exception = NOT_MESAS_VERDICT.iter().find(|(n, _)| n == name);
        let expected = (mesa(&vs) && mesa(&fs)) != exception.is_some();
        let sources = find_pair(&pairs, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        match (compile_pair(&sources, &options()), expected) {
            (Ok(_), true) => {}
            (Ok(_), false) => wrong.push(format!("{name}: accepted; Mesa refuses it")),
            (Err(_), false) if exception.is_some() => {}
            (Err(f), true) => wrong.push(format!(
                "{name}: refused; Mesa accepts it:\n{}",
                f.diagnostics
                    .iter()
                    .map(|d| format!("  {}:{:?}: {}", d.file.display(), d.line, d.message))
                    .collect::<Vec<_>>()
                    .join("\n")
            )),
            (Err(f), false) => {
                // The first error is on a file Mesa refuses.
                let first = f.diagnostics.iter().find(|d| d.is_error());
                let file = first
                    .and_then(|d| d.file.file_name())
                    .and_then(|n| n.to_str());
                if file.is_some_and(|f| mesa(f)) {
                    wrong.push(format!(
                        "{name}: the first error is on {file:?}, which Mesa accepts: {:?}",
                        first.map(|d| &d.message)
                    ));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} pairs:\n{}",
        wrong.len(),
        names.len(),
        wrong.join("\n")
    );
}

#[test]
fn every_accepted_pair_is_nagas_and_draws_the_plain_programs_picture() {
    let verdicts = mesa_verdicts();
    let plain = corpus().join("plain");
    let pairs = corpus().join("pairs");
    let mut renderer = Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        ..RendererOptions::default()
    })
    .expect("lavapipe and the validation layers are installed (tools/setup)");
    let mesh = model::load("sphere", &ModelOptions::default()).unwrap();
    let settings = RenderSettings {
        size: (48, 48),
        ..RenderSettings::default()
    };
    let mut draw = |dir: &Path, name: &str| {
        let sources = find_pair(dir, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let compiled = compile_pair(&sources, &options())
            .unwrap_or_else(|f| panic!("{}/{name}: {:#?}", dir.display(), f.diagnostics));
        let kept = &compiled.pair.interface;
        assert_eq!(
            kept.compiler,
            CompilerKind::Naga,
            "{}/{name}: glslang's SPIR-V was kept: {:?}",
            dir.display(),
            kept.fallback_reason
        );
        let out = renderer
            .render(&compiled.pair, &mesh, None, &settings)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let messages = renderer.validation_messages();
        assert!(messages.is_empty(), "{name}: {}", messages.join("\n"));
        out
    };
    let mut drawn = 0;
    for name in pair_names(&pairs) {
        let accepted = [format!("vs{name}.txt"), format!("fs{name}.txt")]
            .iter()
            .all(|f| verdicts.get(f) == Some(&true));
        if !accepted {
            continue;
        }
        let a = draw(&pairs, &name);
        let b = draw(&plain, &name);
        let mut worst = 0.0f32;
        for y in 0..a.height {
            for x in 0..a.width {
                let (p, q) = (a.pixel(x, y), b.pixel(x, y));
                for c in 0..4 {
                    worst = worst.max((p[c] - q[c]).abs());
                }
            }
        }
        assert!(
            worst <= 1.0 / 255.0,
            "{name}: differs from its plain twin by {worst}"
        );
        drawn += 1;
    }
    assert!(drawn >= 60, "only {drawn} accepted pairs were drawn");
}

/// The adapter's syntax tree reads every function body of every file Mesa
/// accepts, and of the course's own pairs: a body it could not parse would
/// lose scope resolution there (its uses read as global).
#[test]
fn the_syntax_tree_reads_every_body_mesa_accepts() {
    use shadelab::compiler::adapt::read_syntax;
    use shadelab::compiler::{ShaderSource, Stage};
    let verdicts = mesa_verdicts();
    let course = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    let mut files: Vec<PathBuf> = verdicts
        .iter()
        .filter(|(_, &pass)| pass)
        .map(|(f, _)| corpus().join("pairs").join(f))
        .collect();
    files.extend(
        std::fs::read_dir(&course)
            .expect("glsl/")
            .map(|e| e.expect("glsl/ entry").path()),
    );
    let mut parsed = 0;
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_lowercase();
        let stage = if name.starts_with("vs") {
            Stage::Vertex
        } else {
            Stage::Fragment
        };
        let bytes = std::fs::read(path).expect("a corpus file");
        let src = ShaderSource::new(path.clone(), bytes, stage);
        let report = read_syntax(&src, false).unwrap_or_else(|e| panic!("{path:?}: {e:?}"));
        assert_eq!(report.unparsed, [], "{path:?}");
        parsed += report.parsed;
    }
    assert!(
        parsed >= files.len(),
        "{parsed} bodies in {} files",
        files.len()
    );
}
