//! What one picture looks like: size, samples, background, camera, light, the
//! user parameters and the time. Scenes build it, the renderer draws it, the
//! f64 reference simulates it; it knows nothing of Vulkan, so neither do the
//! scene and the reference.

use crate::camera::{Light, OrbitCamera};
use std::collections::BTreeMap;

/// What one picture looks like; how the device is set up is the renderer's
/// (`render::RendererOptions`), not the picture's.
#[derive(Debug, Clone)]
pub struct RenderSettings {
    pub size: (u32, u32),
    /// 1 or 4.
    pub msaa: u32,
    pub background: [f32; 3],
    pub camera: OrbitCamera,
    pub light: Light,
    /// User parameter values given on purpose (`--set NAME=VALUE`), by name:
    /// each must be a user parameter of the pair.
    pub params: BTreeMap<String, Vec<f64>>,
    /// The scene's user parameter values, by name: they belong to the scene's
    /// own pair, so each is used where the pair drawn declares a parameter of
    /// that name and size and skipped otherwise
    /// (`gpu::uniforms::skipped_scene_parameters` says which). `params` wins.
    pub scene_params: BTreeMap<String, Vec<f64>>,
    pub time: f64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            size: (512, 512),
            msaa: 1,
            background: [0.0, 0.0, 0.0],
            camera: OrbitCamera::default(),
            light: Light::default(),
            params: BTreeMap::new(),
            scene_params: BTreeMap::new(),
            time: 0.0,
        }
    }
}
