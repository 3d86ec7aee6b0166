//! Compile speed: the naga path per pair in process (adapter + naga, no external
//! tools), a full compile with and without glslang, cold and cached. The
//! whole-process numbers (`shadelab check glsl/` against glslangValidator per
//! file) come from `tools/bench-check`; both are in docs/compiler.md.

use std::path::Path;

use criterion::{criterion_main, Criterion};
use shadelab::compiler::adapt::{adapt_pair, AdaptOptions};
use shadelab::compiler::discover::{discover, CheckUnit};
use shadelab::compiler::{compile_pair, naga_path, CompileOptions, PairSources, Stage};

/// The pairs in `glsl/`, or in `$SHADELAB_BENCH_DIR` when set.
fn pairs() -> Vec<PairSources> {
    let dir = std::env::var_os("SHADELAB_BENCH_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl"));
    discover(&[dir])
        .expect("glsl/ has shaders")
        .into_iter()
        .filter_map(|u| match u {
            CheckUnit::Pair(p) => Some(p),
            CheckUnit::Single { .. } => None,
        })
        .collect()
}

fn naga_path_per_pair(c: &mut Criterion) {
    let mut group = c.benchmark_group("naga_path");
    for pair in pairs() {
        group.bench_function(&pair.name, |b| {
            b.iter(|| {
                let adapted = adapt_pair(&pair.vertex, &pair.fragment, &AdaptOptions::default())
                    .expect("the repository's shaders adapt");
                let v = naga_path::compile_stage(&adapted.vertex.text, Stage::Vertex).unwrap();
                let f = naga_path::compile_stage(&adapted.fragment.text, Stage::Fragment).unwrap();
                (v, f)
            })
        });
    }
    group.finish();
}

fn full_compile(c: &mut Criterion) {
    let pairs = pairs();
    let cache_dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("compile_pair");
    group.sample_size(10);
    let variants = [
        ("cold_with_glslang", true, None),
        ("cold_without_glslang", false, None),
        (
            "cached_with_glslang",
            true,
            Some(cache_dir.path().to_path_buf()),
        ),
    ];
    for (label, glslang, cache) in variants {
        let opts = CompileOptions {
            glslang,
            cache,
            ..CompileOptions::default()
        };
        for pair in &pairs {
            // Fill the cache once so the cached variant measures hits only.
            compile_pair(pair, &opts).expect("the repository's shaders compile");
            group.bench_function(format!("{label}/{}", pair.name), |b| {
                b.iter(|| compile_pair(pair, &opts).unwrap())
            });
        }
    }
    group.finish();
}

/// glslang's jobs go to workers started from the shadelab binary, as in the
/// command-line tool (a bench binary cannot serve as one), unless the
/// environment already names a worker or forces glslangValidator processes
/// (`SHADELAB_GLSLANG`).
fn use_the_binary_as_worker() {
    if std::env::var_os("SHADELAB_GLSLANG_WORKER").is_none() {
        // Set before criterion starts any thread.
        std::env::set_var("SHADELAB_GLSLANG_WORKER", env!("CARGO_BIN_EXE_shadelab"));
    }
}

fn benches() {
    use_the_binary_as_worker();
    let mut c = Criterion::default().configure_from_args();
    naga_path_per_pair(&mut c);
    full_compile(&mut c);
}

criterion_main!(benches);
