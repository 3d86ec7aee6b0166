//! The f64 reference renderer's time for each default scene at 512x512.

use criterion::{criterion_group, criterion_main, Criterion};
use shadelab::reference::{self, ReferenceScene};
use shadelab::scene::Scene;
use std::path::Path;
use std::time::Duration;

fn default_scenes(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut group = c.benchmark_group("reference-512");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for entry in Scene::available(&dir).expect("scenes folder") {
        let name = entry.name.clone();
        let mut scene = entry.load().expect("default scene");
        scene.size = (512, 512);
        let refscene = ReferenceScene::from_scene(&scene).expect("reference scene");
        group.bench_function(&name, |b| {
            b.iter(|| reference::render(&refscene).expect("renders"))
        });
    }
    group.finish();
}

criterion_group!(benches, default_scenes);
criterion_main!(benches);
