//! Scenes: everything one picture needs besides the shader source.
//!
//! In: a small TOML file (`scenes/phong_b.toml`, format in `docs/scenes.md`) naming
//! the shader pair, the model, the normal map, the light, the camera, the image size,
//! MSAA, the background and user-parameter values; or the name of such a file in a
//! scenes folder (case-insensitive, `Scene::find`). Out: a checked [`Scene`], with
//! file references resolved relative to the scene file, that command-line
//! [`SceneOverrides`] can be laid over. Refuses: unreadable files, TOML syntax errors
//! and unknown keys (with line and column), out-of-range values (size, MSAA, camera
//! distance, non-finite numbers), malformed parameter values, unknown scene names
//! (with the available names and the closest one).

use crate::camera::{Light, OrbitCamera};
use crate::model::{Mesh, ModelError, ModelOptions};
use crate::normal_map::{NormalMap, TextureError};
use crate::picture::RenderSettings;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The largest image side a scene may ask for; the runner may refuse less when the
/// device's limit is lower.
pub const MAX_SIZE: u32 = crate::limits::MAX_IMAGE_SIDE;

/// The image size when a scene does not say.
pub const DEFAULT_SIZE: (u32, u32) = (512, 512);

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("scene {}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("scene {}: `{field}`: {message}", path.display())]
    Invalid {
        path: PathBuf,
        field: String,
        message: String,
    },
    #[error("cannot list scenes in {}: {source}", dir.display())]
    ReadDir {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("no scene named `{name}` in {} or built in{}", dir.display(), not_found_hint(available, suggestion))]
    NotFound {
        name: String,
        dir: PathBuf,
        available: Vec<String>,
        suggestion: Option<String>,
    },
    #[error("override `{field}`: {message}")]
    Override { field: String, message: String },
    #[error("scene {scene}: {source}")]
    Model { scene: String, source: ModelError },
    #[error("scene {scene}: {source}")]
    NormalMap { scene: String, source: TextureError },
}

fn not_found_hint(available: &[String], suggestion: &Option<String>) -> String {
    let mut s = String::new();
    if let Some(best) = suggestion {
        s.push_str(&format!("; did you mean `{best}`?"));
    }
    s.push_str(&format!(" (available: {})", available.join(", ")));
    s
}

/// A model or normal map: a built-in name the loaders know (`bunny`, `uv-torus`,
/// `bumpy`), or a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AssetRef {
    Builtin(String),
    File(PathBuf),
    /// A file of a built-in scene (`crate::bundled::SCENE_FILES`).
    BuiltInFile(&'static crate::bundled::File),
}

impl AssetRef {
    /// Reads a value as written in a scene or on the command line. A value with a
    /// path separator, or one that names an existing file under `base`, is a file
    /// (kept relative to `base`); anything else is a built-in name, so that a scene
    /// saying `model = "bunny.obj"` gets the built-in bunny unless a `bunny.obj`
    /// lies next to it.
    pub fn resolve(value: &str, base: &Path) -> AssetRef {
        let candidate = base.join(value);
        if value.contains('/') || value.contains(std::path::MAIN_SEPARATOR) || candidate.is_file() {
            AssetRef::File(candidate)
        } else {
            AssetRef::Builtin(value.to_string())
        }
    }

    /// Reads a value as written in a built-in scene: a value with a path
    /// separator is one of the built-in scenes' files, anything else a built-in
    /// name.
    fn resolve_built_in(value: &str) -> AssetRef {
        if !value.contains('/') {
            return AssetRef::Builtin(value.to_string());
        }
        match crate::bundled::find(crate::bundled::SCENE_FILES, &format!("scenes/{value}")) {
            Some(file) => AssetRef::BuiltInFile(file),
            None => AssetRef::File(Path::new(crate::bundled::PREFIX).join("scenes").join(value)),
        }
    }

    /// The model this names, loaded (a built-in, a built-in scene's file or
    /// an OBJ file), with what was odd about it.
    pub fn load_model(&self, opts: &ModelOptions) -> Result<crate::model::LoadedModel, ModelError> {
        match self {
            AssetRef::Builtin(name) => crate::model::load_with_warnings(name, opts),
            AssetRef::File(path) => crate::model::load_with_warnings(&path.to_string_lossy(), opts),
            AssetRef::BuiltInFile(file) => {
                crate::model::load_obj_text(&file.display_path(), file.text, opts)
            }
        }
    }

    /// The normal map this names, loaded (a built-in or a PNG file).
    pub fn load_normal_map(&self) -> Result<NormalMap, TextureError> {
        match self {
            AssetRef::Builtin(name) => crate::normal_map::load_normal_map(name),
            AssetRef::File(path) => crate::normal_map::load_normal_map(&path.to_string_lossy()),
            AssetRef::BuiltInFile(file) => {
                crate::normal_map::load_normal_map(&file.display_path().to_string_lossy())
            }
        }
    }
}

impl fmt::Display for AssetRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AssetRef::Builtin(name) => f.write_str(name),
            AssetRef::File(path) => write!(f, "{}", path.display()),
            AssetRef::BuiltInFile(file) => write!(f, "{}", file.display_path().display()),
        }
    }
}

/// One checked scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The file stem (`phong_b`), or `command-line` for a scene built from flags.
    pub name: String,
    /// Where it was read from (`<built-in>/scenes/NAME.toml` for a built-in scene).
    pub path: Option<PathBuf>,
    pub origin: SceneOrigin,
    /// A problem name (`Phong_b`) or a path to either file of a pair.
    pub shader: String,
    pub model: AssetRef,
    pub normal_map: Option<AssetRef>,
    /// Grid resolution for parametric models (the uv-torus); `None`: the loader's
    /// default.
    pub grid: Option<u32>,
    pub light: Light,
    pub camera: OrbitCamera,
    pub size: (u32, u32),
    /// 1 or 4.
    pub msaa: u32,
    /// Linear RGB in [0, 1].
    pub background: [f32; 3],
    /// User-parameter values by uniform name, scalar components in order (a bool or
    /// int is one component; a `vec3` three).
    pub params: BTreeMap<String, Vec<f64>>,
}

/// Where a scene came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneOrigin {
    /// A scene file (or the command line).
    File,
    /// One of the scenes built into shadelab.
    BuiltIn,
    /// A scene file that replaces a different built-in scene of the same name.
    ReplacesBuiltIn,
}

/// Values given on the command line; each `Some` replaces the scene's value and
/// `params` are laid over the scene's parameters name by name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneOverrides {
    /// A model name or a path relative to the current folder.
    pub model: Option<String>,
    pub normal_map: Option<String>,
    pub grid: Option<u32>,
    pub light: Option<[f64; 3]>,
    /// Azimuth, elevation (degrees) and distance.
    pub camera: Option<(f64, f64, f64)>,
    pub size: Option<(u32, u32)>,
    pub msaa: Option<u32>,
    pub background: Option<[f32; 3]>,
    pub params: BTreeMap<String, Vec<f64>>,
}

/// The file format as written (see `docs/scenes.md`); checked into a [`Scene`].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    shader: String,
    model: String,
    normal_map: Option<String>,
    grid: Option<u32>,
    light: Option<[f64; 3]>,
    camera: Option<CameraFile>,
    size: Option<[u32; 2]>,
    msaa: Option<u32>,
    background: Option<[f32; 3]>,
    #[serde(default)]
    params: BTreeMap<String, toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    azimuth: Option<f64>,
    elevation: Option<f64>,
    distance: Option<f64>,
    fov_y: Option<f64>,
}

impl Scene {
    /// Reads and checks one scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text =
            crate::input::read_text(path, crate::input::Kind::Settings).map_err(|source| {
                SceneError::Read {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        Scene::parse(&text, path)
    }

    /// Checks scene text as if read from `path` (which names it and anchors its
    /// relative file references).
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
        let base = path.parent().unwrap_or(Path::new("."));
        Scene::parse_with(text, path, &|value| AssetRef::resolve(value, base))
    }

    /// Checks a built-in scene; its file references are the built-in scenes'
    /// files.
    pub fn parse_built_in(file: &crate::bundled::File) -> Result<Scene, SceneError> {
        let mut scene =
            Scene::parse_with(file.text, &file.display_path(), &AssetRef::resolve_built_in)?;
        scene.origin = SceneOrigin::BuiltIn;
        Ok(scene)
    }

    fn parse_with(
        text: &str,
        path: &Path,
        resolve: &dyn Fn(&str) -> AssetRef,
    ) -> Result<Scene, SceneError> {
        let file: SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let invalid = |field: &str, message: String| SceneError::Invalid {
            path: path.to_path_buf(),
            field: field.to_string(),
            message,
        };
        if file.shader.trim().is_empty() {
            return Err(invalid("shader", "must name a shader pair".into()));
        }
        if file.model.trim().is_empty() {
            return Err(invalid("model", "must name a model".into()));
        }
        let defaults = OrbitCamera::default();
        let camera = match file.camera {
            None => defaults,
            Some(c) => OrbitCamera {
                azimuth_deg: c.azimuth.unwrap_or(defaults.azimuth_deg),
                elevation_deg: c.elevation.unwrap_or(defaults.elevation_deg),
                distance: c.distance.unwrap_or(defaults.distance),
                fov_y_deg: c.fov_y.unwrap_or(defaults.fov_y_deg),
            },
        };
        let mut params = BTreeMap::new();
        for (name, value) in &file.params {
            let components =
                param_components(value).map_err(|m| invalid(&format!("params.{name}"), m))?;
            params.insert(name.clone(), components);
        }
        let scene = Scene {
            name: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            path: Some(path.to_path_buf()),
            origin: SceneOrigin::File,
            shader: file.shader,
            model: resolve(&file.model),
            normal_map: file.normal_map.as_deref().map(resolve),
            grid: file.grid,
            light: file
                .light
                .map(|position| Light { position })
                .unwrap_or_default(),
            camera,
            size: file.size.map(|[w, h]| (w, h)).unwrap_or(DEFAULT_SIZE),
            msaa: file.msaa.unwrap_or(1),
            background: file.background.unwrap_or([0.0; 3]),
            params,
        };
        scene
            .check()
            .map_err(|(field, message)| invalid(field, message))?;
        Ok(scene)
    }

    /// Lays command-line values over the scene; paths in `overrides` are relative to
    /// the current folder. The result is checked like a scene file.
    pub fn with_overrides(mut self, overrides: &SceneOverrides) -> Result<Scene, SceneError> {
        let cwd = Path::new(".");
        if let Some(model) = &overrides.model {
            self.model = AssetRef::resolve(model, cwd);
        }
        if let Some(map) = &overrides.normal_map {
            self.normal_map = Some(AssetRef::resolve(map, cwd));
        }
        if let Some(grid) = overrides.grid {
            self.grid = Some(grid);
        }
        if let Some(position) = overrides.light {
            self.light = Light { position };
        }
        if let Some((azimuth, elevation, distance)) = overrides.camera {
            self.camera.azimuth_deg = azimuth;
            self.camera.elevation_deg = elevation;
            self.camera.distance = distance;
        }
        if let Some(size) = overrides.size {
            self.size = size;
        }
        if let Some(msaa) = overrides.msaa {
            self.msaa = msaa;
        }
        if let Some(background) = overrides.background {
            self.background = background;
        }
        for (name, value) in &overrides.params {
            self.params.insert(name.clone(), value.clone());
        }
        self.check()
            .map_err(|(field, message)| SceneError::Override {
                field: field.to_string(),
                message,
            })?;
        Ok(self)
    }

    /// The runner's settings for this scene's picture (validation, device and
    /// verbosity are the caller's and keep their defaults).
    pub fn render_settings(&self) -> RenderSettings {
        RenderSettings {
            size: self.size,
            msaa: self.msaa,
            background: self.background,
            camera: self.camera,
            light: self.light,
            scene_params: self.params.clone(),
            ..RenderSettings::default()
        }
    }

    /// How the model loader is asked for this scene's model.
    pub fn model_options(&self) -> ModelOptions {
        let defaults = ModelOptions::default();
        ModelOptions {
            grid: self.grid.unwrap_or(defaults.grid),
            ..defaults
        }
    }

    /// The scene's model, loaded.
    pub fn load_mesh(&self) -> Result<Mesh, SceneError> {
        self.load_model().map(|loaded| loaded.mesh)
    }

    /// The scene's model, loaded, with what was odd about it.
    pub fn load_model(&self) -> Result<crate::model::LoadedModel, SceneError> {
        self.model
            .load_model(&self.model_options())
            .map_err(|source| SceneError::Model {
                scene: self.name.clone(),
                source,
            })
    }

    /// What a command prints when a scene file replaces a built-in scene that
    /// says something else, so that nobody takes one for the other.
    pub fn origin_note(&self) -> Option<String> {
        let path = self.path.as_ref()?;
        (self.origin == SceneOrigin::ReplacesBuiltIn).then(|| {
            format!(
                "note: scene {} is {}, not the built-in scene of that name",
                self.name,
                path.display()
            )
        })
    }

    /// The scene's normal map, loaded, or `None` when it names none.
    pub fn load_normal_map(&self) -> Result<Option<NormalMap>, SceneError> {
        self.normal_map
            .as_ref()
            .map(|map| {
                map.load_normal_map()
                    .map_err(|source| SceneError::NormalMap {
                        scene: self.name.clone(),
                        source,
                    })
            })
            .transpose()
    }

    /// The range checks shared by files and overrides: (field, message) on failure.
    fn check(&self) -> Result<(), (&'static str, String)> {
        let (w, h) = self.size;
        if !crate::limits::image_side_ok(w) || !crate::limits::image_side_ok(h) {
            return Err((
                "size",
                format!("{w}x{h} is outside 1x1 ..= {MAX_SIZE}x{MAX_SIZE}"),
            ));
        }
        if self.msaa != 1 && self.msaa != 4 {
            return Err(("msaa", format!("{} is not 1 or 4", self.msaa)));
        }
        if self.grid == Some(0) {
            return Err(("grid", "must be at least 1".into()));
        }
        if !self.light.position.iter().all(|x| x.is_finite()) {
            return Err(("light", "coordinates must be finite".into()));
        }
        let c = &self.camera;
        if !(c.azimuth_deg.is_finite() && c.elevation_deg.is_finite()) {
            return Err(("camera", "angles must be finite".into()));
        }
        if !(c.distance.is_finite() && c.distance > 0.0) {
            return Err((
                "camera",
                format!("distance {} must be finite and > 0", c.distance),
            ));
        }
        if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
            return Err((
                "camera",
                format!("fov_y {} must lie in (0, 180) degrees", c.fov_y_deg),
            ));
        }
        if !self
            .background
            .iter()
            .all(|x| x.is_finite() && (0.0..=1.0).contains(x))
        {
            return Err(("background", "components must lie in [0, 1]".into()));
        }
        for (name, value) in &self.params {
            if !is_identifier(name) {
                return Err(("params", format!("`{name}` is not a GLSL identifier")));
            }
            if value.is_empty() || value.len() > 4 || !value.iter().all(|x| x.is_finite()) {
                return Err(("params", format!("`{name}` needs 1 to 4 finite components")));
            }
        }
        Ok(())
    }
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// A TOML parameter value as scalar components: a number, a bool (1 or 0), or an
/// array of 1 to 4 numbers.
fn param_components(value: &toml::Value) -> Result<Vec<f64>, String> {
    let scalar = |v: &toml::Value| match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
        _ => None,
    };
    let components = match value {
        toml::Value::Array(items) => items
            .iter()
            .map(scalar)
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| "array items must be numbers or booleans".to_string())?,
        other => vec![scalar(other).ok_or_else(|| {
            format!(
                "a {} is not a parameter value (use a number, a boolean or an array)",
                other.type_str()
            )
        })?],
    };
    if components.is_empty() || components.len() > 4 {
        return Err(format!("{} components; 1 to 4 expected", components.len()));
    }
    if !components.iter().all(|x| x.is_finite()) {
        return Err("components must be finite".into());
    }
    Ok(components)
}

mod lookup;
pub use lookup::{SceneEntry, SceneSource};

#[cfg(test)]
mod tests;
