//! Golden images: every scene in `scenes/`, rendered at 256x256, against the PNG
//! of the same name in `tests/golden/` within the tolerance kept beside it in
//! `tests/golden/tolerances.toml`. On a mismatch `NAME-actual.png` and
//! `NAME-diff.png` are written next to the golden; `tools/bless-goldens`
//! re-renders them all.

#[path = "problems/lab.rs"]
mod lab;

use serde::Deserialize;
use shadelab::compare::{check_golden, compare_images, Image, Tolerance};
use shadelab::compiler::CompilerKind;
use shadelab::scene::Scene;
use std::collections::BTreeMap;

const SIZE: (u32, u32) = (256, 256);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Tolerances {
    default: Tolerance,
    #[serde(default)]
    scenes: BTreeMap<String, Tolerance>,
}

#[test]
fn every_scene_matches_its_golden_image() {
    let dir = lab::root().join("tests/golden");
    let text = std::fs::read_to_string(dir.join("tolerances.toml")).unwrap();
    let tolerances: Tolerances = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    let scenes = Scene::available(&lab::scenes_dir()).unwrap();
    for name in tolerances.scenes.keys() {
        assert!(
            scenes.iter().any(|e| &e.name == name),
            "tolerances.toml names `{name}`, which is no scene"
        );
    }
    let mut lab = lab::Lab::new();
    let mut failures = Vec::new();
    for entry in scenes {
        let name = entry.name.clone();
        let scene = entry.load().unwrap();
        let scene = lab::overridden(&scene, |o| o.size = Some(SIZE));
        let out = lab.render(&scene);
        let rgba8: Vec<u8> = out
            .rgb8()
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let tol = tolerances.scenes.get(&name).unwrap_or(&tolerances.default);
        if let Err(e) = check_golden(
            &dir.join(format!("{name}.png")),
            &rgba8,
            out.width,
            out.height,
            tol,
        ) {
            failures.push(format!("{name}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn naga_and_glslang_spirv_draw_every_scene_alike() {
    let mut lab = lab::Lab::new();
    let tol = Tolerance {
        per_channel: 1.0 / 255.0,
        max_fraction_over: 0.0,
        alpha: true,
    };
    for entry in Scene::available(&lab::scenes_dir()).unwrap() {
        let name = &entry.name;
        let scene = lab::overridden(&entry.load().unwrap(), |o| o.size = Some((128, 128)));
        let image = |out: shadelab::render::RenderOutput| {
            Image::from_rgba32f(out.width, out.height, out.rgba).unwrap()
        };
        let naga = image(lab.render_with(&scene, Some(CompilerKind::Naga)));
        let glslang = image(lab.render_with(&scene, Some(CompilerKind::Glslang)));
        let c = compare_images(&naga, &glslang, &tol).unwrap();
        assert!(c.within, "{name}: {}", c.summary());
    }
}
