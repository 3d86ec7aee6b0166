//! GPU renders on lavapipe (validation layers on, every message fails) measured
//! against the f64 reference: the targets for every default scene, the one
//! documented exception and its cause, and the `shadelab accuracy` command.

use shadelab::compiler::discover::find_pair;
use shadelab::compiler::{compile_pair, CompileOptions};
use shadelab::reference::accuracy::AccuracyReport;
use shadelab::reference::effects;
use shadelab::reference::raster;
use shadelab::reference::{EffectCounts, Program, ReferenceScene};
use shadelab::render::{RenderSettings, Renderer, RendererOptions};
use shadelab::scene::{AssetRef, Scene};
use shadelab::scene_accuracy::measure_scene;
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
    let m = measure_scene(
        r,
        scene,
        &root().join("glsl"),
        None,
        &CompileOptions::standard(),
    )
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
    for entry in Scene::available(&root().join("scenes")).unwrap() {
        let name = entry.name.clone();
        let scene = entry.load().unwrap();
        let report = measure(&mut r, &scene);
        within(&report, &name);
        if name == "uv" {
            // The normal map's two limits agree with the reference as well: the
            // flat map and no normal mapping at all.
            let mut flat = scene.clone();
            flat.normal_map = Some(AssetRef::Builtin("flat".into()));
            within(&measure(&mut r, &flat), "uv with the flat map");
            let mut smooth = scene.clone();
            smooth.params.insert("use_normal_map".into(), vec![0.0]);
            within(&measure(&mut r, &smooth), "uv without normal map");
        }
    }
}

#[test]
fn gpu_normal_map_samples_are_the_exact_bilinear_value() {
    // A pair that writes the sampled texel: the sampler alone, against
    // effects::sample_bilinear_repeat at the same interpolated coordinate.
    let mut scene = Scene::load(&root().join("scenes/uv.toml")).unwrap();
    scene.size = (256, 256);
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
    let mut errs = Vec::new();
    for (i, f) in frags.iter().enumerate() {
        let Some(f) = f else { continue };
        let exact = effects::sample_bilinear_repeat(map, effects::torus_texcoord(f.varyings.uv));
        let gpu = &out.rgba[i * 4..i * 4 + 3];
        errs.extend((0..3).map(|c| (gpu[c] as f64 - exact[c]).abs() * 255.0));
    }
    errs.sort_by(|a, b| a.total_cmp(b));
    assert!(errs.len() > 3 * 10_000);
    // The texels travel as 16-bit UNORM (gpu/texture.rs), so the filter itself is
    // exact; what remains is the sampler's sub-texel precision (8 bits of
    // filter weight on lavapipe), which moves a sample by up to 1/256 of a texel
    // step: a few 1/255 on the steepest steps of the map, far less elsewhere.
    let (p99, worst) = (errs[errs.len() * 99 / 100], errs[errs.len() - 1]);
    assert!(
        p99 < 0.25,
        "99th percentile {p99}/255 from the exact bilinear value"
    );
    assert!(
        worst < 3.0,
        "GPU sample {worst}/255 from the exact bilinear value"
    );
}

/// The JSON document of a run that must succeed, and its text.
fn successful_json(out: &std::process::Output) -> (serde_json::Value, String) {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (serde_json::from_str(&stdout).unwrap(), stdout)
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
    let (json, stdout) = successful_json(&out);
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
    // The picture's pixels, then the legend band of the one heat scale
    // (narrow pictures are widened for it).
    let img = image::open(&heat).unwrap().to_rgb8();
    assert_eq!(
        (img.width(), img.height()),
        (
            shadelab::heat::LEGEND_WIDTH,
            128 + shadelab::heat::LEGEND_ROWS
        )
    );
    let band_has = |c: [u8; 3]| {
        (128..img.height()).any(|y| (0..img.width()).any(|x| img.get_pixel(x, y).0 == c))
    };
    assert!(
        band_has([255, 255, 0]),
        "the scale's top colour is in the legend"
    );
    assert!(
        band_has(shadelab::reference::accuracy::NOT_COMPARED[1].0),
        "masked edges are in the legend"
    );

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

/// A picture with nothing to compare (every pixel masked or background) is
/// no measurement: not met, exit 1, and no error figure that reads as a
/// perfect picture.
#[test]
fn nothing_compared_is_not_met_and_states_no_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = shadelab()
        .args(["accuracy", "phong_b", "--size", "2x2", "-o"])
        .arg(dir.path().join("heat.png"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("compared 0 pixels"), "{stdout}");
    assert!(stdout.contains("NOT met"), "{stdout}");
    assert!(
        !stdout.contains("PSNR") && !stdout.contains("max error"),
        "{stdout}"
    );
}

/// A student's pair with constants of its own is measured against the model
/// with those constants: the reference takes the pair's defaults where the
/// scene sets none, and both sides' constants are printed.
#[test]
fn a_pair_is_measured_with_its_own_constants() {
    let dir = tempfile::tempdir().unwrap();
    let glsl = root().join("glsl");
    std::fs::copy(glsl.join("vsPhong_b.txt"), dir.path().join("vsMine.txt")).unwrap();
    let fs = std::fs::read_to_string(glsl.join("fsPhong_b.txt")).unwrap();
    let mine = fs.replace("shininess = 32.0", "shininess = 24.0");
    assert_ne!(mine, fs, "the reference's exponent changed");
    std::fs::write(dir.path().join("fsMine.txt"), mine).unwrap();
    let out = shadelab()
        .args([
            "accuracy", "phong_b", "--json", "--size", "128x128", "--shader",
        ])
        .arg(dir.path().join("fsMine.txt"))
        .arg("-o")
        .arg(dir.path().join("heat.png"))
        .output()
        .unwrap();
    let (json, stdout) = successful_json(&out);
    assert_eq!(json["meets_targets"], true, "{stdout}");
    assert_eq!(json["constants"]["shininess"][0], 24.0, "{stdout}");
}
