//! Accuracy of a GPU render against the f64 reference, for one scene.
//!
//! In: a [`Scene`], the folder its shader pair is found in (or another pair to
//! measure against the scene's problem) and a [`Renderer`]. Out: a
//! [`SceneAccuracy`]: the render, the reference and their comparison
//! (`reference::accuracy`). The render uses one sample per pixel into the float
//! target whatever the scene's MSAA, because the reference has one sample.
//! Refuses: pairs that do not compile (with their diagnostics), scenes whose shader
//! is not one of the problems, render errors.

use crate::bundled::{find_pair, Folder};
use crate::compiler::discover::DiscoverError;
use crate::compiler::{compile_pair, CompileFailure, CompileOptions};
use crate::reference::accuracy::{self, Accuracy};
use crate::reference::{self, ReferenceError, ReferenceScene, Rendering};
use crate::render::{RenderError, RenderOutput, RenderSettings, Renderer};
use crate::scene::Scene;
use std::collections::BTreeMap;

#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    #[error(transparent)]
    Discover(#[from] DiscoverError),
    #[error(transparent)]
    Compile(#[from] CompileFailure),
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// One scene measured.
pub struct SceneAccuracy {
    pub reference: ReferenceScene,
    pub simulated: Rendering,
    pub rendered: RenderOutput,
    pub accuracy: Accuracy,
    /// The pair drawn (`Phong_b`).
    pub pair: String,
    /// Said when the pair drawn is the built-in reference solution.
    pub pair_note: Option<String>,
    /// The constants both sides drew with, by their GLSL names: the scene's
    /// parameters, and the pair's own defaults for the reference's
    /// parameters the scene does not set.
    pub constants: BTreeMap<String, Vec<f64>>,
}

/// Renders `scene` with the pair `shader` (default: the scene's own) from
/// `shader_dir` (`bundled::find_pair`), compiled as `compile` says, simulates
/// it, and compares.
pub fn measure_scene(
    renderer: &mut Renderer,
    scene: &Scene,
    shader_dir: impl Into<Folder>,
    shader: Option<&str>,
    compile: &CompileOptions,
) -> Result<SceneAccuracy, AccuracyError> {
    let shader_dir = shader_dir.into();
    let mut refscene = ReferenceScene::from_scene(scene)?;
    let found = find_pair(&shader_dir, shader.unwrap_or(&scene.shader))?;
    let pair_note = found.note(&shader_dir);
    let compiled = compile_pair(&found.sources, compile)?;
    // The reference draws with the constants the GPU does: the scene's, and
    // where the scene sets none, the pair's own defaults (a student's
    // `shininess = 24.0` is measured against the model with 24).
    let mut constants = scene.params.clone();
    let members = compiled.pair.interface.uniform_block.iter();
    for member in members.flat_map(|b| &b.members) {
        let Some(default) = &member.default else {
            continue;
        };
        if constants.contains_key(&member.name) {
            continue;
        }
        if refscene.params.set(&member.name, default).is_ok() {
            constants.insert(member.name.clone(), default.to_vec());
        }
    }
    let settings = RenderSettings {
        size: refscene.size,
        msaa: 1,
        background: scene.background,
        camera: scene.camera,
        light: scene.light,
        params: BTreeMap::new(),
        scene_params: scene.params.clone(),
        time: 0.0,
    };
    let rendered = renderer.render(
        &compiled.pair,
        &refscene.mesh,
        refscene.normal_map.as_ref(),
        &settings,
    )?;
    let simulated = reference::render(&refscene)?;
    let accuracy = accuracy::measure(
        &simulated,
        &refscene.mesh.indices,
        rendered.width,
        rendered.height,
        &rendered.rgba,
    )?;
    Ok(SceneAccuracy {
        reference: refscene,
        simulated,
        rendered,
        accuracy,
        pair: compiled.pair.name.clone(),
        pair_note,
        constants,
    })
}
