//! What a render pays before the GPU sees anything: loading the built-in models,
//! generating the normal maps, and comparing two 512 x 512 images.

use criterion::{criterion_group, criterion_main, Criterion};
use shadelab::compare::{compare_images, difference_image, Image, Tolerance};
use shadelab::model::{self, ModelOptions};
use shadelab::normal_map;
use std::hint::black_box;

fn models(c: &mut Criterion) {
    let opts = ModelOptions::default();
    for name in ["bunny.obj", "teapot.obj", "sphere", "uv-torus"] {
        c.bench_function(&format!("model::load {name}"), |b| {
            b.iter(|| model::load(black_box(name), &opts).unwrap())
        });
    }
    let fine = ModelOptions { grid: 1024, ..opts };
    c.bench_function("model::load uv-torus --grid 1024", |b| {
        b.iter(|| model::load("uv-torus", black_box(&fine)).unwrap())
    });
}

fn normal_maps(c: &mut Criterion) {
    for name in normal_map::BUILTIN_NORMAL_MAPS {
        c.bench_function(&format!("texture::load_normal_map {name}"), |b| {
            b.iter(|| normal_map::load_normal_map(black_box(name)).unwrap())
        });
    }
}

fn comparison(c: &mut Criterion) {
    let n = 512u32;
    let a: Vec<u8> = (0..n * n * 4).map(|i| (i % 251) as u8).collect();
    let b: Vec<u8> = a.iter().map(|&v| v.saturating_add(1)).collect();
    let a = Image::from_rgba8(n, n, &a).unwrap();
    let b = Image::from_rgba8(n, n, &b).unwrap();
    let tol = Tolerance::default();
    c.bench_function("compare_images 512x512", |bench| {
        bench.iter(|| compare_images(black_box(&a), black_box(&b), &tol).unwrap())
    });
    c.bench_function("difference_image 512x512", |bench| {
        bench.iter(|| difference_image(black_box(&a), black_box(&b), &tol).unwrap())
    });
}

criterion_group!(benches, models, normal_maps, comparison);
criterion_main!(benches);
