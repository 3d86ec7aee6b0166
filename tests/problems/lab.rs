//! Renders scenes for the tests, for real: the pair compiled from `glsl/`, the
//! scene's model and normal map, a renderer with the validation layers on, and
//! any validation message fails the test. Shared by two test crates, each using
//! part of it.
#![allow(dead_code)]

use shadelab::compiler::{compile_pair, discover::find_pair, CompileOptions, CompilerKind};
use shadelab::render::{RenderOutput, Renderer, RendererOptions};
use shadelab::scene::{Scene, SceneOverrides};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenes_dir() -> PathBuf {
    root().join("scenes")
}

/// A shipped scene by name.
pub fn scene(name: &str) -> Scene {
    Scene::find(name, &scenes_dir()).unwrap_or_else(|e| panic!("{e}"))
}

/// `scene` with the overrides `edit` makes.
pub fn overridden(scene: &Scene, edit: impl FnOnce(&mut SceneOverrides)) -> Scene {
    let mut o = SceneOverrides::default();
    edit(&mut o);
    scene
        .clone()
        .with_overrides(&o)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Parameter values for [`SceneOverrides::params`].
pub fn params(values: &[(&str, &[f64])]) -> BTreeMap<String, Vec<f64>> {
    values
        .iter()
        .map(|(name, v)| (name.to_string(), v.to_vec()))
        .collect()
}

pub struct Lab {
    renderer: Renderer,
}

impl Lab {
    pub fn new() -> Lab {
        let options = RendererOptions {
            validation: true,
            cache_dir: None,
            ..RendererOptions::default()
        };
        Lab {
            renderer: Renderer::new(options).unwrap_or_else(|e| panic!("{e}")),
        }
    }

    /// Renders `scene`; panics on any error, validation message or non-finite
    /// pixel (no reference shader makes one, whatever the parameters here).
    pub fn render(&mut self, scene: &Scene) -> RenderOutput {
        self.render_with(scene, None)
    }

    /// Renders `scene` with the SPIR-V of the `force`d compiler (default: naga's).
    pub fn render_with(&mut self, scene: &Scene, force: Option<CompilerKind>) -> RenderOutput {
        let sources = find_pair(&root().join("glsl"), &scene.shader)
            .unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        // glslang only when its SPIR-V is drawn: its opinion on these files is the
        // compiler tests' job.
        let options = CompileOptions {
            glslang: force == Some(CompilerKind::Glslang),
            force,
            cache: None,
            ..CompileOptions::default()
        };
        let compiled = compile_pair(&sources, &options)
            .unwrap_or_else(|f| panic!("{}: {:?}", scene.name, f.diagnostics));
        let mesh = scene.load_mesh().unwrap_or_else(|e| panic!("{e}"));
        let map = scene.load_normal_map().unwrap_or_else(|e| panic!("{e}"));
        let out = self
            .renderer
            .render(
                &compiled.pair,
                &mesh,
                map.as_ref(),
                &scene.render_settings(),
            )
            .unwrap_or_else(|e| panic!("{}: {e}", scene.name));
        let messages = self.renderer.validation_messages();
        assert!(
            messages.is_empty(),
            "{}: validation messages:\n{}",
            scene.name,
            messages.join("\n")
        );
        assert_eq!(
            (out.nan_pixels, out.inf_pixels),
            (0, 0),
            "{}: non-finite pixels, the first at {:?}",
            scene.name,
            out.first_bad_pixel
        );
        out
    }
}
