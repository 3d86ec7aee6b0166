//! The f64 reference renderer on real models: effect selection, the lighting
//! models' landmarks (terminator, highlight, toon levels), numerically hard cases,
//! refusals, the default scenes and the `shadelab reference` command.

use glam::{DVec3, DVec4};
use shadelab::camera::{Light, OrbitCamera};
use shadelab::model::{self, Mesh, ModelOptions};
use shadelab::reference::raster::{self, ClipVertex};
use shadelab::reference::{
    self, CtTerms, Effect, EffectCounts, Params, Problem, ReferenceError, ReferenceScene, Rendering,
};
use shadelab::scene::Scene;
use std::path::Path;
use std::process::Command;

fn mesh(name: &str) -> Mesh {
    model::load(name, &ModelOptions::default()).expect(name)
}

fn scene(problem: Problem, model: &str, size: u32) -> ReferenceScene {
    ReferenceScene {
        problem,
        mesh: mesh(model),
        normal_map: None,
        camera: OrbitCamera::default(),
        light: Light::default(),
        size: (size, size),
        background: DVec3::ZERO,
        params: Params::default(),
        model_warnings: Vec::new(),
    }
}

fn render(s: &ReferenceScene) -> Rendering {
    reference::render(s).expect("renders")
}

fn covered(r: &Rendering) -> u64 {
    r.image.covered.iter().filter(|c| **c).count() as u64
}

/// Every covered pixel finite and each channel within [lo, hi].
fn assert_finite_within(r: &Rendering, lo: f64, hi: f64, what: &str) {
    assert_eq!(
        r.image.non_finite_counts(),
        (0, 0),
        "{what}: NaN/Inf pixels"
    );
    for (i, c) in r.image.rgb.iter().enumerate() {
        if r.image.covered[i] {
            assert!(
                c.min_element() >= lo && c.max_element() <= hi,
                "{what}: pixel {i} = {c} outside [{lo}, {hi}]"
            );
        }
    }
}

#[test]
fn d_only_cook_torrance_never_computes_f_or_g() {
    let mut s = scene(Problem::CookTorrance, "torus", 96);
    s.params.ct_terms = CtTerms::DOnly;
    let r = render(&s);
    let e = &r.evaluated;
    assert!(e.get(Effect::BeckmannD) > 0);
    assert_eq!(e.get(Effect::SchlickF), 0);
    assert_eq!(e.get(Effect::GeometryG), 0);
    assert!(!r.named.contains(Effect::SchlickF) && !r.named.contains(Effect::GeometryG));

    s.params.ct_terms = CtTerms::FOnly;
    let e = render(&s).evaluated;
    assert!(e.get(Effect::SchlickF) > 0);
    assert_eq!(e.get(Effect::BeckmannD) + e.get(Effect::GeometryG), 0);

    // The full model computes all three for the same lit fragments, and only for
    // lit fragments: the dark side gets ambient and diffuse only.
    s.params.ct_terms = CtTerms::Full;
    let r = render(&s);
    let e = &r.evaluated;
    assert!(e.get(Effect::BeckmannD) > 0);
    assert_eq!(e.get(Effect::BeckmannD), e.get(Effect::SchlickF));
    assert_eq!(e.get(Effect::BeckmannD), e.get(Effect::GeometryG));
    assert!(e.get(Effect::BeckmannD) < e.get(Effect::PerPixel));
    assert_eq!(e.get(Effect::PerPixel), covered(&r));
}

#[test]
fn torus_without_normal_map_samples_none() {
    let mut s = scene(Problem::Uv, "uv-torus", 96);
    s.camera.elevation_deg = 35.0;
    s.params.use_normal_map = false;
    let plain = render(&s);
    assert_eq!(plain.evaluated.get(Effect::NormalMap), 0);
    assert!(!plain.named.contains(Effect::NormalMap));

    s.params.use_normal_map = true;
    s.normal_map = Some(shadelab::normal_map::load_normal_map("bumpy").unwrap());
    let bumpy = render(&s);
    assert_eq!(bumpy.evaluated.get(Effect::NormalMap), covered(&bumpy));
    // Same geometry, different normals: same coverage, different shading.
    assert_eq!(bumpy.image.covered, plain.image.covered);
    let changed = (0..bumpy.image.rgb.len())
        .filter(|&i| (bumpy.image.rgb[i] - plain.image.rgb[i]).length() > 0.01)
        .count();
    assert!(
        changed as u64 > covered(&bumpy) / 4,
        "{changed} pixels changed"
    );

    // A flat map (every texel (128, 128, 255)) gives nearly the smooth torus.
    s.normal_map = Some(shadelab::normal_map::load_normal_map("flat").unwrap());
    let flat = render(&s);
    let worst = (0..flat.image.rgb.len())
        .map(|i| (flat.image.rgb[i] - plain.image.rgb[i]).abs().max_element())
        .fold(0.0, f64::max);
    assert!(worst < 0.05, "flat map differs by {worst}");
}

#[test]
fn every_problem_evaluates_exactly_the_effects_it_names() {
    let cases = [
        (Problem::Simple, "sphere"),
        (Problem::Halflife, "sphere"),
        (Problem::PhongA, "sphere"),
        (Problem::PhongB, "sphere"),
        (Problem::BlinnPhong, "sphere"),
        (Problem::Toon, "sphere"),
        (Problem::Uv, "uv-torus"),
        (Problem::Aniso, "sphere"),
        (Problem::CookTorrance, "torus"),
    ];
    for (problem, model) in cases {
        let mut s = scene(problem, model, 48);
        if problem == Problem::Uv {
            s.normal_map = Some(shadelab::normal_map::load_normal_map("bumpy").unwrap());
        }
        let r = render(&s);
        assert_eq!(r.evaluated.evaluated(), r.named, "{problem}");
        assert_eq!(r.named, s.effects(), "{problem}");
    }
    // Gouraud evaluates per vertex: once per vertex, never per pixel.
    let s = scene(Problem::PhongA, "sphere", 48);
    let e: EffectCounts = render(&s).evaluated;
    assert_eq!(e.get(Effect::PerVertex), s.mesh.vertices.len() as u64);
    assert_eq!(e.get(Effect::PhongSpecular), s.mesh.vertices.len() as u64);
    assert_eq!(e.get(Effect::PerPixel), 0);
}

#[test]
fn half_life_terminator_is_at_half_intensity() {
    // A light far along +X: the terminator is the sphere's meridian x = 0, which the
    // camera on +Z sees as the image's middle column.
    let mut s = scene(Problem::Halflife, "sphere", 129);
    s.camera.elevation_deg = 0.0;
    s.light.position = [1e7, 0.0, 0.0];
    let r = render(&s);
    let c = model::DEFAULT_COLOR[0] as f64;
    let mut checked = 0;
    for y in 0..129 {
        if r.image.is_covered(64, y) {
            let v = r.image.pixel(64, y);
            assert!((v.x - 0.5 * c).abs() < 0.005, "row {y}: {v}");
            checked += 1;
        }
    }
    assert!(checked > 50);
    // The lit side reaches full intensity, the far side fades to 0 without clipping.
    assert_finite_within(&r, 0.0, c + 1e-9, "halflife");
    let brightest = r.image.rgb.iter().map(|c| c.x).fold(0.0, f64::max);
    assert!(brightest > 0.95 * c);
}

/// The point on the unit sphere whose mirror reflection takes the light to the eye.
fn mirror_point(light: DVec3, eye: DVec3) -> DVec3 {
    let mut p = (light.normalize() + eye.normalize()).normalize();
    for _ in 0..200 {
        p = ((light - p).normalize() + (eye - p).normalize()).normalize();
    }
    p
}

#[test]
fn phong_highlight_sits_where_the_reflection_meets_the_view() {
    for problem in [Problem::PhongB, Problem::BlinnPhong] {
        let mut s = scene(problem, "sphere", 201);
        s.params.shininess = 200.0;
        let r = render(&s);
        let frame = s.frame();
        let p = mirror_point(s.light.position(), s.camera.position());
        let clip = frame.projection() * frame.view() * DVec4::from((p, 1.0));
        let ndc = clip.truncate() / clip.w;
        let expected = ((ndc.x + 1.0) * 0.5 * 201.0, (1.0 - ndc.y) * 0.5 * 201.0);
        let (mut best, mut at) = (0.0, (0.0, 0.0));
        for y in 0..201 {
            for x in 0..201 {
                let v = r.image.pixel(x, y).x;
                if v > best {
                    best = v;
                    at = (x as f64 + 0.5, y as f64 + 0.5);
                }
            }
        }
        let dist = ((at.0 - expected.0).powi(2) + (at.1 - expected.1).powi(2)).sqrt();
        assert!(
            dist <= 1.5,
            "{problem}: highlight at {at:?}, mirror point at {expected:?}"
        );
        // The peak is the full specular on top of ambient and diffuse.
        assert!(best > 0.5 + 0.8 * 0.1, "{problem}: peak {best}");
    }
}

#[test]
fn toon_image_has_only_the_documented_levels() {
    let mut s = scene(Problem::Toon, "sphere", 96);
    s.params.shininess = 8.0;
    let r = render(&s);
    let p = s.params;
    let mut levels = vec![DVec3::ZERO];
    for d in [0.33, 0.66, 1.0] {
        for spec in [0.0, 1.0] {
            levels.push(p.toon_color * (p.ka + p.kd * d) + DVec3::splat(p.ks * spec));
        }
    }
    let mut seen = vec![false; levels.len()];
    for (i, c) in r.image.rgb.iter().enumerate() {
        if !r.image.covered[i] {
            continue;
        }
        let k = levels
            .iter()
            .position(|l| (*l - *c).abs().max_element() < 1e-12)
            .unwrap_or_else(|| panic!("pixel {i} = {c} is not a toon level"));
        seen[k] = true;
    }
    assert!(seen[0], "the silhouette outline is drawn");
    assert!(seen.iter().filter(|s| **s).count() >= 4, "{seen:?}");

    // silhouette = -1 switches the outline off: no black pixel on the model.
    s.params.silhouette = -1.0;
    let r = render(&s);
    assert_eq!(r.evaluated.get(Effect::Silhouette), 0);
    assert!(r
        .image
        .rgb
        .iter()
        .zip(&r.image.covered)
        .all(|(c, cov)| !cov || c.max_element() > 0.0));
}

#[test]
fn gouraud_loses_the_highlight_that_per_pixel_phong_keeps() {
    let coarse = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/models/coarse-sphere.obj");
    let m = model::load(coarse.to_str().unwrap(), &ModelOptions::default()).unwrap();
    let mut a = scene(Problem::PhongA, "sphere", 128);
    a.mesh = m;
    a.light.position = [2.0, 3.0, 6.0];
    let mut b = a.clone();
    b.problem = Problem::PhongB;
    let (ra, rb) = (render(&a), render(&b));
    assert_eq!(ra.image.covered, rb.image.covered);
    let peak = |r: &Rendering| r.image.rgb.iter().map(|c| c.x).fold(0.0, f64::max);
    assert!(
        peak(&rb) > peak(&ra) + 0.05,
        "{} vs {}",
        peak(&rb),
        peak(&ra)
    );
}

#[test]
fn anisotropic_sphere_stays_finite_at_the_poles_and_where_x_is_zero() {
    let p = Params::default();
    let bound = p.ka + p.kd + p.ks;
    // Looking at the brushing poles z = +-1 head-on, and along the +-Y axis where
    // the meridian x = 0 runs through the middle of the picture.
    for (az, el) in [
        (0.0, 0.0),
        (180.0, 0.0),
        (0.0, 90.0),
        (0.0, -90.0),
        (90.0, 0.0),
    ] {
        let mut s = scene(Problem::Aniso, "sphere", 65);
        s.camera.azimuth_deg = az;
        s.camera.elevation_deg = el;
        s.light.position = s.camera.position().to_array();
        let r = render(&s);
        assert_finite_within(&r, 0.0, bound, &format!("aniso az {az} el {el}"));
    }
}

#[test]
fn pole_fragment_is_exactly_the_pole_and_shades_finitely() {
    // With an odd image size the z = +1 pole vertex projects onto pixel (32, 32)'s
    // centre, so that fragment's interpolated object position is the pole itself and
    // the brushing direction meets atan(0, 0).
    let mut s = scene(Problem::Aniso, "sphere", 65);
    s.camera.elevation_deg = 0.0;
    let frame = s.frame();
    let program = reference::Program::new(s.problem, s.params, &frame, None);
    let mut counts = EffectCounts::default();
    let verts: Vec<ClipVertex<_>> = s
        .mesh
        .vertices
        .iter()
        .map(|v| program.vertex(v, &mut counts))
        .collect();
    let frags = raster::rasterize(65, 65, &verts, &s.mesh.indices);
    let f = frags[32 * 65 + 32].expect("the pole is covered");
    let q = f.varyings.object_position;
    assert!(
        q.x.abs() < 1e-15 && q.y.abs() < 1e-15 && (q.z - 1.0).abs() < 1e-12,
        "{q}"
    );
    let rgb = program.fragment(&f.varyings, &mut counts);
    assert!(rgb.is_finite(), "{rgb}");
}

#[test]
fn uv_torus_seams_stay_finite() {
    let p = Params::default();
    let bound = p.base_color.x * (p.ka + p.kd) + p.ks;
    for grid in [1, 2, 8, 96] {
        let mut s = scene(Problem::Uv, "uv-torus", 64);
        s.mesh = model::load(
            "uv-torus",
            &ModelOptions {
                grid,
                ..ModelOptions::default()
            },
        )
        .unwrap();
        s.normal_map = Some(shadelab::normal_map::load_normal_map("bricks").unwrap());
        // From +X the seam u = 0 = 2 pi faces the camera; from +Z (elevation 90)
        // the seam v = 0 = 2 pi runs around the outer rim.
        for (az, el) in [(90.0, 0.0), (0.0, 89.0), (0.0, 35.0)] {
            s.camera.azimuth_deg = az;
            s.camera.elevation_deg = el;
            let r = render(&s);
            assert_finite_within(&r, 0.0, bound, &format!("grid {grid} az {az} el {el}"));
            if grid >= 8 {
                assert!(covered(&r) > 100, "grid {grid}: {}", covered(&r));
            }
        }
    }
}

#[test]
fn cook_torrance_extreme_parameters_stay_finite() {
    for (m, rho0) in [
        (0.05, 0.8),
        (0.01, 0.8),
        (0.25, 0.0),
        (0.25, 1.0),
        (0.01, 1.0),
    ] {
        for terms in [CtTerms::Full, CtTerms::DOnly, CtTerms::FOnly] {
            let mut s = scene(Problem::CookTorrance, "sphere", 64);
            s.params.m = m;
            s.params.rho0 = DVec3::splat(rho0);
            s.params.ct_terms = terms;
            // The light beside the camera: N.H -> 1 in the middle of the sphere.
            s.light.position = (s.camera.position() * 1.01).to_array();
            let r = render(&s);
            let (nan, inf) = r.image.non_finite_counts();
            assert_eq!((nan, inf), (0, 0), "m {m} rho0 {rho0} {terms:?}");
            assert!(r.image.rgb.iter().all(|c| c.min_element() >= 0.0));
        }
    }
}

#[test]
fn bad_inputs_are_refused_with_a_message() {
    let mut s = scene(Problem::PhongB, "cube", 32);
    for size in [(0, 32), (32, 0), (20000, 10), (16384, 16384)] {
        s.size = size;
        let e = reference::render(&s).unwrap_err();
        assert!(matches!(e, ReferenceError::Size { .. }), "{e}");
        assert!(e.to_string().contains(&format!("{}x{}", size.0, size.1)));
    }
    s.size = (32, 32);
    let mut bad = s.clone();
    bad.mesh.indices[4] = 9999;
    let e = reference::render(&bad).unwrap_err().to_string();
    assert!(
        e.contains("cube") && e.contains("9999") && e.contains("triangle 1"),
        "{e}"
    );
    let mut bad = s.clone();
    bad.mesh.indices.pop();
    let e = reference::render(&bad).unwrap_err().to_string();
    assert!(e.contains("whole number of triangles"), "{e}");
    let mut bad = s.clone();
    bad.mesh.indices.clear();
    assert!(reference::render(&bad)
        .unwrap_err()
        .to_string()
        .contains("no triangles"));
    let mut bad = s.clone();
    bad.params.shininess = f64::NAN;
    assert!(reference::render(&bad)
        .unwrap_err()
        .to_string()
        .contains("shininess"));

    let torus = scene(Problem::Uv, "uv-torus", 32);
    let e = reference::render(&torus).unwrap_err().to_string();
    assert!(e.contains("use_normal_map"), "{e}");

    let e = Problem::from_name("Phong_c").unwrap_err().to_string();
    assert!(e.contains("Phong_c") && e.contains("Phong_b"), "{e}");
    let mut p = Params::default();
    assert!(p.set("ct_terms", &[3.0]).is_err());
    assert!(p.set("rho0", &[1.0, 2.0]).is_err());
    assert!(p
        .set("nonsense", &[1.0])
        .unwrap_err()
        .to_string()
        .contains("nonsense"));
    p.set("rho0", &[0.1, 0.2, 0.3]).unwrap();
    assert_eq!(p.rho0, DVec3::new(0.1, 0.2, 0.3));
}

#[test]
fn every_default_scene_simulates_without_nan() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let scenes = Scene::available(&dir).unwrap();
    assert!(scenes.len() >= 8);
    for entry in scenes {
        let name = &entry.name;
        let mut scene = entry.load().unwrap();
        scene.size = (64, 64);
        let s = ReferenceScene::from_scene(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = render(&s);
        assert_eq!(r.image.non_finite_counts(), (0, 0), "{name}");
        assert!(covered(&r) > 200, "{name}: {} covered", covered(&r));
        assert_eq!(r.evaluated.evaluated(), r.named, "{name}");
    }
}

fn shadelab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn reference_command_writes_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let (png, exr) = (dir.path().join("a.png"), dir.path().join("a.exr"));
    let out = shadelab()
        .args([
            "reference",
            "cooktorrance",
            "--size",
            "40x30",
            "--verbose",
            "-o",
        ])
        .arg(&png)
        .arg("--float")
        .arg(&exr)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("Beckmann D") && stdout.contains("not evaluated"),
        "{stdout}"
    );
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (40, 30));
    let float = image::open(&exr).unwrap().to_rgba32f();
    assert_eq!(float.dimensions(), (40, 30));
    assert!(float.pixels().any(|p| p.0[3] == 1.0) && float.pixels().any(|p| p.0[3] == 0.0));
}

#[test]
fn reference_command_refuses_unknown_scenes_and_bad_sizes() {
    let out = shadelab().args(["reference", "phong_c"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("phong_c") && err.contains("phong_b"), "{err}");
    assert!(!err.contains("panicked"));

    let out = shadelab()
        .args(["reference", "phong_b", "--size", "64by64"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = shadelab()
        .args([
            "reference",
            "phong_b",
            "--size",
            "0x64",
            "-o",
            "/nonexistent/x.png",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("0x64"));
}

#[test]
fn reference_without_output_keeps_an_existing_picture() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    std::fs::write(dir.path().join("phong_b-reference.png"), b"mine").unwrap();
    let out = shadelab()
        .current_dir(dir.path())
        .args(["reference", "phong_b", "--size", "32x32", "--scene-dir"])
        .arg(&scenes)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(dir.path().join("phong_b-reference.png")).unwrap(),
        b"mine"
    );
    let img = image::open(dir.path().join("phong_b-reference-1.png")).unwrap();
    assert_eq!((img.width(), img.height()), (32, 32));
}
