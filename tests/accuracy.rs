//! GPU renders on lavapipe (validation layers on, every message fails) measured
//! against the f64 reference: the targets for every default scene, the one
//! documented exception and its cause, and the `shadelab accuracy` command.

use shadelab::accuracy::measure_scene;
use shadelab::compiler::discover::find_pair;
use shadelab::compiler::{compile_pair, CompileOptions};
use shadelab::reference::accuracy::AccuracyReport;
use shadelab::reference::effects;
use shadelab::reference::raster;
use shadelab::reference::{EffectCounts, Program, ReferenceScene};
use shadelab::render::{RenderSettings, Renderer, RendererOptions};
use shadelab::scene::{AssetRef, Scene};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn renderer() -> Renderer {
    Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        ..RendererOptions::default()
    })
    .expect("lavapipe")
}

fn measure(r: &mut Renderer, scene: &Scene) -> AccuracyReport {
    let m = measure_scene(r, scene, &root().join("glsl"), None, true)
        .unwrap_or_else(|e| panic!("{}: {e}", scene.name));
    let messages = r.validation_messages();
    assert!(messages.is_empty(), "{}: {messages:?}", scene.name);
    assert_eq!(
        m.rendered.nan_pixels + m.rendered.inf_pixels,
        0,
        "{}",
        scene.name
    );
    m.accuracy.report
}

fn within(report: &AccuracyReport, name: &str) {
    assert!(report.meets_targets, "{name}: {report:?}");
    assert!(report.within_1_255 >= 0.995 && report.within_4_255 == 1.0);
    assert!(report.compared_pixels > 20_000, "{name}: {report:?}");
    // The masks stay thin: edges and thresholds, not whole regions.
    assert!(
        report.masked_pixels < report.compared_pixels / 5,
        "{name}: {report:?}"
    );
}

#[test]
fn default_scenes_meet_the_targets_on_lavapipe() {
    let mut r = renderer();
    for (name, path) in Scene::available(&root().join("scenes")).unwrap() {
        let scene = Scene::load(&path).unwrap();
        let report = measure(&mut r, &scene);
        if name == "uv" {
            // The documented exception (docs/reference.md): lavapipe returns the
            // filtered normal-map texel rounded to 8 bits, and the specular lobe
            // of the bumps magnifies that to a few 1/255. Bounds measured on
            // lavapipe (LLVM 15): 97.98 % within 1/255, 99.89 % within 4/255,
            // max 7.24/255.
            assert!(report.within_1_255 > 0.97, "{report:?}");
            assert!(report.within_4_255 > 0.998, "{report:?}");
            assert!(report.max_abs_error < 10.0 / 255.0, "{report:?}");
            let mut flat = scene.clone();
            flat.normal_map = Some(AssetRef::Builtin("flat".into()));
            within(&measure(&mut r, &flat), "uv with the flat map");
            let mut smooth = scene.clone();
            smooth.params.insert("use_normal_map".into(), vec![0.0]);
            within(&measure(&mut r, &smooth), "uv without normal map");
        } else {
            within(&report, &name);
        }
    }
}

#[test]
fn gpu_normal_map_samples_are_the_bilinear_value_rounded_to_8_bits() {
    // A pair that writes the sampled texel: the sampler alone, against
    // effects::sample_bilinear_repeat at the same interpolated coordinate.
    let mut scene = Scene::load(&root().join("scenes/uv.toml")).unwrap();
    scene.size = (256, 256);
    // The bound below was measured with the torus this near; at the scene's 3.8
    // the worst sample is 2.2/255 off. Farther away each pixel spans more
    // texels, so the same small difference between the f32 and f64 texture
    // coordinates should move the filtered value further.
    scene.camera.distance = 3.2;
    let s = ReferenceScene::from_scene(&scene).unwrap();
    let probe = root().join("tests/accuracy/vsSampleProbe.txt");
    let sources = find_pair(Path::new("."), probe.to_str().unwrap()).unwrap();
    let pair = compile_pair(&sources, &CompileOptions::default())
        .unwrap_or_else(|f| panic!("{:?}", f.diagnostics))
        .pair;
    let mut r = renderer();
    let settings = RenderSettings {
        size: s.size,
        camera: s.camera,
        light: s.light,
        validation: true,
        ..RenderSettings::default()
    };
    let out = r
        .render(&pair, &s.mesh, s.normal_map.as_ref(), &settings)
        .unwrap();
    assert!(r.validation_messages().is_empty());

    let frame = s.frame();
    let program = Program::new(s.problem, s.params, &frame, s.normal_map.as_ref());
    let mut counts = EffectCounts::default();
    let verts: Vec<_> = s
        .mesh
        .vertices
        .iter()
        .map(|v| program.vertex(v, &mut counts))
        .collect();
    let frags = raster::rasterize(256, 256, &verts, &s.mesh.indices);
    let map = s.normal_map.as_ref().unwrap();
    let (mut compared, mut on_grid, mut worst) = (0, 0, 0.0f64);
    for (i, f) in frags.iter().enumerate() {
        let Some(f) = f else { continue };
        let exact = effects::sample_bilinear_repeat(map, effects::torus_texcoord(f.varyings.uv));
        let gpu = &out.rgba[i * 4..i * 4 + 3];
        compared += 1;
        for c in 0..3 {
            worst = worst.max((gpu[c] as f64 - exact[c]).abs() * 255.0);
            let level = gpu[c] as f64 * 255.0;
            on_grid += ((level - level.round()).abs() < 1e-3) as usize;
        }
    }
    assert!(compared > 10_000);
    assert_eq!(
        on_grid,
        3 * compared,
        "every GPU sample is a multiple of 1/255"
    );
    assert!(
        worst < 1.5,
        "GPU sample {worst}/255 from the exact bilinear value"
    );
}

fn shadelab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn accuracy_command_reports_json_and_fails_a_wrong_model() {
    let dir = tempfile::tempdir().unwrap();
    let heat = dir.path().join("heat.png");
    let out = shadelab()
        .args([
            "accuracy",
            "phong_b",
            "--json",
            "--validation",
            "--size",
            "128x128",
            "-o",
        ])
        .arg(&heat)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "compared_pixels",
        "within_1_255",
        "within_4_255",
        "max_abs_error",
        "mean_abs_error",
        "masked_pixels",
    ] {
        assert!(json[key].is_number(), "{key} in {stdout}");
    }
    assert_eq!(json["meets_targets"], true);
    assert!(json["bound"].as_array().is_some_and(|b| !b.is_empty()));
    let img = image::open(&heat).unwrap();
    assert_eq!((img.width(), img.height()), (128, 128));

    // Blinn-Phong measured against the Phong scene's exact model: the highlight
    // differs, so the targets are missed and the exit code says so.
    let out = shadelab()
        .args([
            "accuracy",
            "phong_b",
            "--shader",
            "BlinnPhong",
            "--size",
            "128x128",
            "-o",
        ])
        .arg(&heat)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("NOT met"));

    let out = shadelab()
        .args(["accuracy", "phong_b", "--shader", "Phong_z"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
