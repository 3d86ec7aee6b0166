//! Scenes built to break naive shaders, rendered on lavapipe into the float target
//! and simulated in f64: no NaN or infinity where the model is defined, values in
//! range, and the error against the reference within the targets, or a documented
//! exception (docs/reference.md).

use shadelab::render::{Renderer, RendererOptions};
use shadelab::scene::{AssetRef, Scene};
use shadelab::scene_accuracy::{measure_scene, SceneAccuracy};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn base(shader: &str, model: &str, size: u32) -> Scene {
    let mut s = Scene::load(&root().join("scenes/phong_b.toml")).unwrap();
    s.name = format!("{shader} on {model}");
    s.shader = shader.into();
    s.model = AssetRef::Builtin(model.into());
    s.size = (size, size);
    s.camera.elevation_deg = 0.0;
    s
}

fn run(r: &mut Renderer, s: &Scene) -> SceneAccuracy {
    let m = measure_scene(
        r,
        s,
        &root().join("glsl"),
        None,
        &shadelab::compiler::CompileOptions::standard(),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", s.name));
    assert!(r.validation_messages().is_empty(), "{}", s.name);
    m
}

/// The case holds: finite everywhere on both sides, channels in [0, hi], targets met.
fn holds(m: &SceneAccuracy, name: &str, hi: f64) {
    stable(m, name, hi);
    let rep = &m.accuracy.report;
    assert!(rep.meets_targets, "{name}: {rep:?}");
}

/// Finite everywhere on both sides, channels in [0, hi]: what a case must
/// keep even where no pixel is left to compare.
fn stable(m: &SceneAccuracy, name: &str, hi: f64) {
    let rep = &m.accuracy.report;
    eprintln!(
        "{name}: {rep:?} gpu nan {} inf {}",
        m.rendered.nan_pixels, m.rendered.inf_pixels
    );
    assert_eq!(
        (m.rendered.nan_pixels, m.rendered.inf_pixels),
        (0, 0),
        "{name}: GPU"
    );
    assert_eq!(
        m.simulated.image.non_finite_counts(),
        (0, 0),
        "{name}: reference"
    );
    for (i, c) in m.simulated.image.rgb.iter().enumerate() {
        if m.simulated.image.covered[i] {
            assert!(
                c.min_element() >= 0.0 && c.max_element() <= hi,
                "{name}: {c}"
            );
        }
    }
}

#[test]
fn grazing_and_hidden_lights() {
    let mut r = Renderer::new(RendererOptions {
        validation: true,
        ..RendererOptions::default()
    })
    .unwrap();
    for shader in [
        "Phong_b",
        "BlinnPhong",
        "Halflife",
        "Toon",
        "CookTorrance",
        "Aniso",
    ] {
        // Ambient + diffuse + specular at their largest (toon_color has a 1.0).
        let bound = if shader == "CookTorrance" {
            20.0
        } else {
            1.0 * (0.1 + 0.8) + 0.5
        };
        // Grazing light: the terminator N.L = 0 runs down the middle of the view.
        let mut s = base(shader, "sphere", 96);
        s.light.position = [1e3, 0.0, 0.0];
        holds(&run(&mut r, &s), &format!("{shader} grazing light"), bound);
        // The light exactly behind the visible surface.
        s.light.position = [0.0, 0.0, -1e3];
        holds(&run(&mut r, &s), &format!("{shader} light behind"), bound);
    }
}

fn renderer() -> Renderer {
    Renderer::new(RendererOptions {
        validation: true,
        ..RendererOptions::default()
    })
    .unwrap()
}

#[test]
fn cook_torrance_extremes() {
    let mut r = renderer();
    for (m, rho0) in [(0.05, 0.8), (0.01, 0.8), (0.25, 0.0), (0.25, 1.0)] {
        for terms in [0.0, 1.0, 2.0] {
            let mut s = base("CookTorrance", "sphere", 96);
            // The light beside the camera: N.H -> 1 in the middle of the sphere,
            // V.H -> 1 everywhere; the rim has V.N -> 0.
            s.light.position = [0.0, 0.0, 3.03];
            s.params.insert("m".into(), vec![m]);
            s.params.insert("rho0".into(), vec![rho0; 3]);
            s.params.insert("ct_terms".into(), vec![terms]);
            holds(
                &run(&mut r, &s),
                &format!("m {m} rho0 {rho0} terms {terms}"),
                1e6,
            );
        }
    }
}

#[test]
fn anisotropy_at_the_poles_and_where_x_is_zero() {
    let mut r = renderer();
    // An odd size puts the z = +-1 pole vertex on a pixel centre (atan(0, 0));
    // from above, the meridian x = 0 runs down the middle.
    for (az, el) in [(0.0, 0.0), (180.0, 0.0), (0.0, 90.0), (90.0, 0.0)] {
        let mut s = base("Aniso", "sphere", 65);
        s.camera.azimuth_deg = az;
        s.camera.elevation_deg = el;
        s.light.position = [0.0, 3.0, 3.0];
        holds(&run(&mut r, &s), &format!("aniso az {az} el {el}"), 1.5);
    }
}

#[test]
fn torus_seams_and_degenerate_grids() {
    let mut r = renderer();
    for grid in [3, 8, 96] {
        for (az, el) in [(90.0, 0.0), (0.0, 89.0)] {
            let mut s = base("UV", "uv-torus", 96);
            s.normal_map = Some(AssetRef::Builtin("flat".into()));
            s.grid = Some(grid);
            s.camera.azimuth_deg = az;
            s.camera.elevation_deg = el;
            holds(
                &run(&mut r, &s),
                &format!("uv grid {grid} az {az} el {el}"),
                1.5,
            );
        }
    }
}

/// The coarse sphere's OBJ with every coordinate multiplied by `scale`.
fn scaled_sphere(dir: &std::path::Path, scale: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenes/models/coarse-sphere.obj")).unwrap();
    let scaled: String = text
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let v: Vec<String> = rest
                    .split_whitespace()
                    .map(|x| format!("{:e}", x.parse::<f64>().unwrap() * scale))
                    .collect();
                format!("v {}\n", v.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    let path = dir.join(format!("sphere-{scale:e}.obj"));
    std::fs::write(&path, scaled).unwrap();
    path
}

#[test]
fn tiny_and_huge_models_and_near_and_far_cameras() {
    let mut r = renderer();
    let dir = tempfile::tempdir().unwrap();
    for scale in [1e-4, 1e4] {
        let mut s = base("Phong_b", "sphere", 96);
        s.model = AssetRef::File(scaled_sphere(dir.path(), scale));
        holds(&run(&mut r, &s), &format!("sphere scaled {scale:e}"), 1.5);
    }
    for distance in [1.2, 1e4] {
        let mut s = base("Phong_b", "sphere", 96);
        s.camera.distance = distance;
        let name = format!("camera at {distance}");
        let m = run(&mut r, &s);
        // From 10,000 away the sphere is smaller than a pixel: nothing is
        // left to compare (which meets no target), and nothing may be NaN.
        if distance > 100.0 {
            stable(&m, &name, 1.5);
            assert_eq!(m.accuracy.report.compared_pixels, 0, "{name}");
        } else {
            holds(&m, &name, 1.5);
            assert!(m.accuracy.report.compared_pixels > 0, "{name}");
        }
    }
}

#[test]
fn light_at_the_surface_point_and_zero_normals() {
    let mut r = renderer();
    // The light on the sphere's surface, at the vertex that lands on pixel
    // (32, 32)'s centre: Lc - P is a rounding error there.
    let mut s = base("Phong_b", "sphere", 65);
    s.light.position = [0.0, 0.0, 1.0];
    holds(&run(&mut r, &s), "light on the surface", 1.5);
    // An OBJ with a zero-length normal: N is NaN on its triangle, and max(N.L, 0)
    // is 0 both on lavapipe and in the reference (IEEE maxNum), so the triangle
    // shows the ambient term and no NaN reaches the picture.
    let mut s = base("Phong_b", "sphere", 65);
    s.model = AssetRef::File(root().join("tests/models/zero_normal.obj"));
    let m = run(&mut r, &s);
    holds(&m, "zero-length normals", 1.5);
    let ambient = 0.1 * 0.8;
    let mut lit = m
        .simulated
        .image
        .rgb
        .iter()
        .zip(&m.simulated.image.covered)
        .filter(|(_, c)| **c);
    assert!(lit.clone().count() > 100);
    assert!(
        lit.all(|(c, _)| (c.x - ambient).abs() < 1e-6),
        "ambient only"
    );
}
