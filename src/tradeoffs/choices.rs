//! Each shading choice drawn and timed, on its scene, with the error measure
//! it is judged by.

use super::error::{supersampled, Exact};
use super::*;
use crate::bundled::{find_pair, read_in, VARIANTS};
use crate::compiler::{compile_pair, CompiledPair, ShaderSource, Stage};
use crate::model::Mesh;
use crate::reference::ReferenceScene;
use crate::render::RenderOutput;
use crate::scene::Scene;
use std::time::Instant;

/// Per-vertex Phong, per-pixel Phong and per-pixel Phong without the fragment
/// stage's normalize, all against the per-pixel model on the coarse sphere.
pub fn phong(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "phong_a")?;
    scene.shader = "Phong_b".into();
    let exact = Exact::new(&scene)?;
    let setup = format!(
        "{} ({}), vs per-pixel Phong",
        scene_setup(&scene),
        exact.scene.mesh.name
    );
    let pairs = [
        ("Phong_a (per vertex)", pair(config, "Phong_a", None)?),
        ("Phong_b (per pixel)", pair(config, "Phong_b", None)?),
        (
            "Phong_b without FS normalize",
            pair(config, "Phong_b", Some("fsPhong_b_unnormalized.txt"))?,
        ),
    ];
    pairs
        .iter()
        .map(|(choice, p)| {
            let (timing, out) = timed(renderer, config, &scene, p, &exact.scene.mesh, 1)?;
            Ok(Measurement {
                group: Group::Phong,
                choice: choice.to_string(),
                setup: setup.clone(),
                timing,
                error: Some(exact.error(&out)?),
            })
        })
        .collect()
}

/// Cook-Torrance with arccos/cos and with dot products, against the model in f64.
pub fn cook_torrance(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let scene = scene(config, "cooktorrance")?;
    let exact = Exact::new(&scene)?;
    let setup = format!("{}, vs the model in f64", scene_setup(&scene));
    let pairs = [
        (
            "CookTorrance as written (arccos/cos)",
            pair(config, "CookTorrance", Some("fsCookTorrance_acos.txt"))?,
        ),
        (
            "CookTorrance dot products",
            pair(config, "CookTorrance", None)?,
        ),
    ];
    pairs
        .iter()
        .map(|(choice, p)| {
            let (timing, out) = timed(renderer, config, &scene, p, &exact.scene.mesh, 1)?;
            Ok(Measurement {
                group: Group::CookTorrance,
                choice: choice.to_string(),
                setup: setup.clone(),
                timing,
                error: Some(exact.error(&out)?),
            })
        })
        .collect()
}

/// MSAA 1x and 4x: the error on silhouette pixels (partly covered in the
/// supersampled reference) against the reference box-filtered down.
pub fn msaa(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let scene = scene(config, "phong_b")?;
    let base = ReferenceScene::from_scene(&scene)?;
    let filtered = supersampled(&base, SUPERSAMPLE)?;
    let p = pair(config, "Phong_b", None)?;
    let setup = format!(
        "{}, silhouette pixels vs the reference at {SUPERSAMPLE}x{SUPERSAMPLE} samples per pixel",
        scene_setup(&scene)
    );
    [1, 4]
        .into_iter()
        .map(|samples| {
            let (timing, out) = timed(renderer, config, &scene, &p, &base.mesh, samples)?;
            Ok(Measurement {
                group: Group::Msaa,
                choice: format!("MSAA {samples}x"),
                setup: setup.clone(),
                timing,
                error: Some(filtered.silhouette_error(&out)),
            })
        })
        .collect()
}

/// The uv-torus at each grid of the config, against the reference on
/// `reference_grid`.
pub fn torus_grid(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "uv")?;
    scene.grid = Some(config.reference_grid);
    let exact = Exact::new(&scene)?;
    let p = pair(config, "UV", None)?;
    let setup = format!(
        "{}, inside pixels vs the reference on a {g}x{g} grid",
        scene_setup(&scene),
        g = config.reference_grid
    );
    config
        .grids
        .iter()
        .map(|&grid| {
            scene.grid = Some(grid);
            let mesh = ReferenceScene::from_scene(&scene)?.mesh;
            let (timing, out) = timed(renderer, config, &scene, &p, &mesh, 1)?;
            Ok(Measurement {
                group: Group::TorusGrid,
                choice: format!("uv-torus {grid}x{grid}"),
                setup: setup.clone(),
                timing,
                error: Some(exact.interior_error(&out)),
            })
        })
        .collect()
}

/// `phong_b` at each size of the sweep on the GPU, and the f64 reference's time
/// for the same picture.
pub fn resolution(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "phong_b")?;
    let p = pair(config, "Phong_b", None)?;
    let mut out = Vec::new();
    for &side in &config.resolutions {
        scene.size = (side, side);
        let refscene = ReferenceScene::from_scene(&scene)?;
        let mut reference_ms = Vec::with_capacity(REFERENCE_RUNS);
        let mut rendering = None;
        for _ in 0..REFERENCE_RUNS {
            let started = Instant::now();
            rendering = Some(reference::render(&refscene)?);
            reference_ms.push(started.elapsed().as_secs_f64() * 1e3);
        }
        let exact = Exact {
            scene: refscene,
            rendering: rendering.expect("REFERENCE_RUNS > 0"),
        };
        let (timing, rendered) = timed(renderer, config, &scene, &p, &exact.scene.mesh, 1)?;
        out.push(Measurement {
            group: Group::Resolution,
            choice: format!("Phong_b at {side}x{side}"),
            setup: format!("{}, vs the reference", scene_setup(&scene)),
            timing,
            error: Some(exact.error(&rendered)?),
        });
        out.push(Measurement {
            group: Group::Reference,
            choice: format!("f64 reference at {side}x{side}"),
            setup: format!(
                "{}, rayon over rows on {} threads",
                scene_setup(&scene),
                rayon::current_num_threads()
            ),
            timing: Timing::Cpu(Spread::of(reference_ms).expect("REFERENCE_RUNS > 0")),
            error: None,
        });
    }
    Ok(out)
}

/// A scene from the config's folder at the config's size.
fn scene(config: &TradeoffsConfig, name: &str) -> Result<Scene, TradeoffsError> {
    let mut scene = Scene::find(name, &config.scenes)?;
    scene.size = config.size;
    Ok(scene)
}

fn scene_setup(scene: &Scene) -> String {
    format!("scene {} at {}x{}", scene.name, scene.size.0, scene.size.1)
}

/// The pair `name` from the shader folder, its fragment stage replaced by the
/// variant file `fragment` when given.
fn pair(
    config: &TradeoffsConfig,
    name: &str,
    fragment: Option<&str>,
) -> Result<CompiledPair, TradeoffsError> {
    let mut sources = find_pair(&config.shader_dir, name)?.sources;
    if let Some(file) = fragment {
        let (path, bytes) = read_in(&config.variants, VARIANTS, file).map_err(|source| {
            TradeoffsError::Variant {
                path: config.variants.path().join(file),
                source,
            }
        })?;
        sources.name = file
            .trim_start_matches("fs")
            .trim_end_matches(".txt")
            .to_string();
        sources.fragment = ShaderSource {
            path,
            bytes,
            stage: Stage::Fragment,
        };
    }
    Ok(compile_pair(&sources, &config.compile)?.pair)
}

/// Draws `pair` on `mesh` with the scene's settings, `config.draws` times.
fn timed(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
    scene: &Scene,
    pair: &CompiledPair,
    mesh: &Mesh,
    msaa: u32,
) -> Result<(Timing, RenderOutput), TradeoffsError> {
    config.check()?;
    let settings = crate::render::RenderSettings {
        msaa,
        ..scene.render_settings()
    };
    let normal_map = scene.load_normal_map()?;
    let (out, times) =
        renderer.time_draws(pair, mesh, normal_map.as_ref(), &settings, config.draws)?;
    let timing = Timing::Gpu {
        timestamps: Spread::of(times.gpu_ms),
        frame: Spread::of(times.submit_ms).expect("at least one submission"),
    };
    Ok((timing, out))
}
