//! Per-image cost of rendering many SHADER x MODEL combinations in one process
//! (one instance, device and pipeline cache for all), against building a new
//! renderer for every picture. lavapipe; validation off, as `render` runs by
//! default.

use criterion::{criterion_group, criterion_main, Criterion};
use shadelab::compiler::discover::find_pair;
use shadelab::compiler::{compile_pair, CompileOptions, CompiledPair};
use shadelab::model::{self, Mesh, ModelOptions};
use shadelab::render::{RenderSettings, Renderer, RendererOptions};
use std::path::Path;

const SHADERS: [&str; 4] = ["simple", "phong_b", "blinnphong", "toon"];
const MODELS: [&str; 4] = ["bunny.obj", "teapot.obj", "cube", "sphere"];

fn pairs() -> Vec<CompiledPair> {
    let glsl = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    SHADERS
        .iter()
        .map(|s| {
            let src = find_pair(&glsl, s).expect("the reference shaders are in glsl/");
            compile_pair(&src, &CompileOptions::default())
                .unwrap_or_else(|_| panic!("{s} compiles"))
                .pair
        })
        .collect()
}

fn meshes() -> Vec<Mesh> {
    MODELS
        .iter()
        .map(|m| model::load(m, &ModelOptions::default()).unwrap())
        .collect()
}

fn options() -> RendererOptions {
    RendererOptions {
        cache_dir: None,
        ..RendererOptions::default()
    }
}

fn bench(c: &mut Criterion) {
    let pairs = pairs();
    let meshes = meshes();
    let settings = RenderSettings::default();
    let mut renderer = Renderer::new(options()).unwrap();
    let mut group = c.benchmark_group("render 512x512");
    group.sample_size(10);
    group.bench_function("phong_b on bunny, renderer reused", |b| {
        b.iter(|| {
            renderer
                .render(&pairs[1], &meshes[0], None, &settings)
                .unwrap()
        })
    });
    group.bench_function("16 shader x model pictures, renderer reused", |b| {
        b.iter(|| {
            for p in &pairs {
                for m in &meshes {
                    renderer.render(p, m, None, &settings).unwrap();
                }
            }
        })
    });
    group.bench_function("phong_b on bunny, new renderer each time", |b| {
        b.iter(|| {
            let mut r = Renderer::new(options()).unwrap();
            r.render(&pairs[1], &meshes[0], None, &settings).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
