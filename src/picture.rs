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

/// The one rule for the value a user parameter is given (a scene's
/// `[params]`, `--set`, the f64 reference's constants) for a uniform of
/// `components` scalars: that many values, or, for a vector, one value spread
/// to every component, as GLSL's `vec3(x)` spreads it. A matrix takes all its
/// values (GLSL's `mat3(x)` is a diagonal, not a spread). `None`: the value
/// does not fit.
pub fn parameter_value(value: &[f64], components: usize, matrix: bool) -> Option<Vec<f64>> {
    match value {
        v if v.len() == components => Some(v.to_vec()),
        [x] if !matrix && components <= 4 => Some(vec![*x; components]),
        _ => None,
    }
}

#[cfg(test)]
mod parameter_tests {
    use super::parameter_value;

    #[test]
    fn a_scalar_spreads_over_a_vector_and_nothing_else_is_stretched() {
        assert_eq!(parameter_value(&[0.1], 3, false), Some(vec![0.1; 3]));
        assert_eq!(
            parameter_value(&[1.0, 2.0, 3.0], 3, false),
            Some(vec![1.0, 2.0, 3.0])
        );
        assert_eq!(parameter_value(&[1.0, 2.0], 3, false), None);
        assert_eq!(parameter_value(&[1.0], 9, true), None);
        assert_eq!(parameter_value(&[2.0], 1, false), Some(vec![2.0]));
    }
}
