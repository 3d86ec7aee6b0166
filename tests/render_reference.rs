//! The reference shaders in glsl/ compiled from GLSL 1.50 and drawn on the
//! built-in models: real image properties, and the same picture from naga's and
//! glslang's SPIR-V. lavapipe, validation on.

mod common;

use common::{assert_clean, covered, luminance, pair_names, renderer};
use shadelab::camera::{Light, OrbitCamera};
use shadelab::compiler::discover::find_pair;
use shadelab::compiler::{compile_pair, CompileOptions, CompiledPair, CompilerKind};
use shadelab::interface::NORMAL_MAP;
use shadelab::model::{self, Mesh, ModelOptions};
use shadelab::normal_map;
use shadelab::render::{RenderOutput, RenderSettings, Renderer};
use shadelab::scene::Scene;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn compile(dir: &Path, name: &str, force: Option<CompilerKind>) -> CompiledPair {
    let sources = find_pair(dir, name).unwrap();
    let options = CompileOptions {
        glslang: force == Some(CompilerKind::Glslang),
        force,
        ..CompileOptions::default()
    };
    match compile_pair(&sources, &options) {
        Ok(c) => c.pair,
        Err(f) => panic!("{name} did not compile: {:#?}", f.diagnostics),
    }
}

fn mesh(name: &str) -> Mesh {
    model::load(name, &ModelOptions::default()).unwrap()
}

const BG: [f32; 3] = [0.0, 0.0, 0.0];

fn settings(size: u32) -> RenderSettings {
    RenderSettings {
        size: (size, size),
        background: BG,
        ..RenderSettings::default()
    }
}

/// Background at the corners and a coverage fraction in `range`.
fn check_framing(out: &RenderOutput, range: std::ops::Range<f64>, what: &str) {
    let (w, h) = (out.width - 1, out.height - 1);
    for (x, y) in [(0, 0), (w, 0), (0, h), (w, h)] {
        assert_eq!(&out.pixel(x, y)[..3], &BG, "{what}: corner ({x}, {y})");
    }
    let f = covered(out, BG).len() as f64 / (out.width * out.height) as f64;
    assert!(range.contains(&f), "{what}: coverage {:.1}%", f * 100.0);
    assert_eq!(out.nan_pixels + out.inf_pixels, 0, "{what}");
}

/// The covered width of the first and last `rows` covered rows.
fn top_and_bottom_width(out: &RenderOutput, rows: u32) -> (usize, usize) {
    let pts = covered(out, BG);
    let top = pts.iter().map(|p| p.1).min().unwrap();
    let bottom = pts.iter().map(|p| p.1).max().unwrap();
    let width = |lo: u32, hi: u32| {
        (lo..=hi)
            .map(|y| pts.iter().filter(|p| p.1 == y).count())
            .max()
            .unwrap()
    };
    (width(top, top + rows), width(bottom - rows, bottom))
}

#[test]
fn simple_and_phong_b_draw_every_builtin_model_framed_and_upright() {
    let glsl = root().join("glsl");
    let mut r = renderer(None);
    for shader in ["simple", "phong_b"] {
        let pair = compile(&glsl, shader, None);
        for model in ["bunny.obj", "teapot.obj", "cube"] {
            let out = r.render(&pair, &mesh(model), None, &settings(96)).unwrap();
            check_framing(&out, 0.08..0.7, &format!("{shader} on {model}"));
        }
        // The teapot seen from the side: the lid's knob on top is narrow, the base
        // is wide. Upside down it would be the other way round.
        let side = RenderSettings {
            camera: OrbitCamera {
                elevation_deg: 0.0,
                ..OrbitCamera::default()
            },
            ..settings(128)
        };
        let out = r.render(&pair, &mesh("teapot.obj"), None, &side).unwrap();
        let (top, bottom) = top_and_bottom_width(&out, 2);
        assert!(
            top * 2 < bottom,
            "{shader}: knob {top} px wide, base {bottom} px"
        );
    }
    assert_clean(&r);
}

#[test]
fn phong_b_lights_the_side_facing_the_light() {
    let pair = compile(&root().join("glsl"), "phong_b", None);
    let mut r = renderer(None);
    let mut halves = |light: [f64; 3]| {
        let s = RenderSettings {
            light: Light { position: light },
            camera: OrbitCamera {
                elevation_deg: 0.0,
                ..OrbitCamera::default()
            },
            ..settings(96)
        };
        let out = r.render(&pair, &mesh("sphere"), None, &s).unwrap();
        let (mut l, mut nl, mut rt, mut nr) = (0.0, 0, 0.0, 0);
        for (x, y) in covered(&out, BG) {
            let v = luminance(out.pixel(x, y));
            if x < 40 {
                l += v;
                nl += 1;
            } else if x > 56 {
                rt += v;
                nr += 1;
            }
        }
        (l / nl as f32, rt / nr as f32)
    };
    let (left, right) = halves([5.0, 0.0, 1.0]);
    assert!(
        right > left * 1.5,
        "light at +X: left {left}, right {right}"
    );
    let (left, right) = halves([-5.0, 0.0, 1.0]);
    assert!(
        left > right * 1.5,
        "light at -X: left {left}, right {right}"
    );
    assert_clean(&r);
}

#[test]
fn the_uv_torus_is_made_in_the_vertex_shader_from_the_parameter_alone() {
    let pair = compile(&root().join("tests/shaders"), "TorusTest", None);
    let names: Vec<&str> = pair
        .interface
        .vertex_inputs
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(names, ["in_parameter"]);
    let mut r = renderer(None);
    let s = RenderSettings {
        camera: OrbitCamera {
            elevation_deg: 60.0,
            ..OrbitCamera::default()
        },
        ..settings(96)
    };
    let out = r.render(&pair, &mesh("uv-torus"), None, &s).unwrap();
    assert_clean(&r);
    check_framing(&out, 0.15..0.7, "uv-torus");
    // The hole in the middle shows the background; the ring around it is drawn.
    assert_eq!(&out.pixel(48, 48)[..3], &BG);
    assert_ne!(&out.pixel(48, 48 + 24)[..3], &BG);
    assert_ne!(&out.pixel(48 + 28, 48)[..3], &BG);
    assert!(out
        .bound
        .iter()
        .any(|b| b.contains("vertex attributes: in_parameter (location 3)")));
}

/// Every pair in glsl/, on its scene when scenes/ has one.
fn reference_pairs() -> Vec<(String, Option<Scene>)> {
    let glsl = root().join("glsl");
    let scenes = root().join("scenes");
    pair_names(&glsl)
        .into_iter()
        .map(|n| {
            let scene = Scene::find(&n, &scenes).ok();
            (n, scene)
        })
        .collect()
}

fn scene_render(r: &mut Renderer, pair: &CompiledPair, scene: Option<&Scene>) -> RenderOutput {
    let (mesh, normal_map, s) = match scene {
        Some(sc) => (
            sc.load_mesh().unwrap(),
            sc.load_normal_map().unwrap(),
            RenderSettings {
                size: (96, 96),
                msaa: 1,
                background: sc.background,
                camera: sc.camera,
                light: sc.light,
                params: sc.params.clone(),
                ..RenderSettings::default()
            },
        ),
        None => {
            let uses_map = pair.interface.textures.iter().any(|t| t.name == NORMAL_MAP);
            (
                mesh("bunny.obj"),
                uses_map.then(|| normal_map::load_normal_map("bumpy").unwrap()),
                settings(96),
            )
        }
    };
    r.render(pair, &mesh, normal_map.as_ref(), &s).unwrap()
}

#[test]
fn naga_and_glslang_spirv_draw_the_same_picture_for_every_reference_shader() {
    let glsl: PathBuf = root().join("glsl");
    let pairs = reference_pairs();
    assert!(pairs.len() >= 2, "glsl/ holds the reference shaders");
    let mut r = renderer(None);
    for (name, scene) in &pairs {
        let naga = compile(&glsl, name, Some(CompilerKind::Naga));
        let glslang = compile(&glsl, name, Some(CompilerKind::Glslang));
        assert_eq!(naga.interface.compiler, CompilerKind::Naga);
        assert_eq!(glslang.interface.compiler, CompilerKind::Glslang);
        let a = scene_render(&mut r, &naga, scene.as_ref());
        let b = scene_render(&mut r, &glslang, scene.as_ref());
        let clamp = |v: f32| v.clamp(0.0, 1.0);
        let worst = a
            .rgba
            .iter()
            .zip(&b.rgba)
            .map(|(x, y)| (clamp(*x) - clamp(*y)).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= 1.0 / 255.0,
            "{name}: naga and glslang differ by {worst}"
        );
        assert!(
            covered(&a, [a.rgba[0], a.rgba[1], a.rgba[2]]).len() > 100,
            "{name} drew something"
        );
    }
    assert_clean(&r);
}
