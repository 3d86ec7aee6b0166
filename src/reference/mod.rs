//! The f64 reference renderer: an independent, exact answer to compare GPU renders
//! with.
//!
//! In: a [`ReferenceScene`] (problem, mesh, normal map, camera, light, size, user
//! parameters). Out: a [`Rendering`]: the unclamped f64 image with its coverage and
//! the count of every shading effect evaluated. [`ReferenceScene::from_scene`] makes
//! one from a scene file's [`Scene`]. Refuses: absurd image sizes, meshes
//! with no triangles or out-of-range indices, normal maps whose bytes do not match
//! their size, a normal-map scene without a map, non-finite parameters.
//!
//! Independent of naga, glslang and Vulkan: the camera, Model matrix and framework
//! values come from `camera` and `framework_values` (the same code the runner uploads, rounded
//! there to f32), the rest is here:
//! - `raster`: clipping, Vulkan's coverage rules, perspective-correct
//!   interpolation, depth test;
//! - `effects`: the shading pieces, as the assignment writes them;
//! - `program`: per problem, which effects it uses, and the two stages;
//! - `output`: the float image, PNG and EXR;
//! - `accuracy`: a render's per-pixel error against the reference, with masks.

pub mod accuracy;
pub mod effects;
pub mod output;
pub mod program;
pub mod raster;

use crate::camera::{Light, OrbitCamera};
use crate::framework_values::FrameInputs;
use crate::model::{Mesh, ModelOptions};
use crate::normal_map::NormalMap;
use crate::scene::Scene;
use glam::DVec3;
use rayon::prelude::*;
use std::fmt;

pub use output::FloatImage;
pub use program::{Effect, EffectCounts, EffectSet, Program, Shaded};

/// The largest width or height accepted.
pub const MAX_SIZE: u32 = crate::limits::MAX_IMAGE_SIDE;
/// The most pixels accepted (an f64 image of this size is 1.6 GB with its
/// fragments, the most a test machine should be asked for).
pub const MAX_PIXELS: u64 = crate::limits::MAX_REFERENCE_PIXELS;

/// Errors of the reference renderer.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error(
        "image size {width}x{height} is not allowed: each side must be 1..={MAX_SIZE} \
         and the image at most {MAX_PIXELS} pixels"
    )]
    Size { width: u32, height: u32 },
    #[error("mesh `{mesh}` has no triangles")]
    NoTriangles { mesh: String },
    #[error("mesh `{mesh}`: {count} indices are not a whole number of triangles")]
    PartialTriangle { mesh: String, count: usize },
    #[error(
        "mesh `{mesh}`: triangle {triangle} refers to vertex {index}, but the mesh has \
         {vertices} vertices"
    )]
    IndexOutOfRange {
        mesh: String,
        triangle: usize,
        index: u32,
        vertices: usize,
    },
    #[error(
        "problem {problem} samples the normal map (use_normal_map = 1) but the scene has \
         none; give one or set use_normal_map = 0"
    )]
    MissingNormalMap { problem: Problem },
    #[error("normal map `{name}`: {len} bytes, but {width}x{height} RGBA8 needs {expected}")]
    NormalMapSize {
        name: String,
        width: u32,
        height: u32,
        len: usize,
        expected: usize,
    },
    #[error("unknown problem `{0}`; the problems are {list}", list = Problem::names())]
    UnknownProblem(String),
    #[error("parameter `{name}`: {reason}")]
    Parameter { name: String, reason: String },
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error(transparent)]
    Texture(#[from] crate::normal_map::TextureError),
    #[error(
        "scene `{scene}`: shader `{shader}` is not one of the problems ({list}); the \
         reference renderer simulates the problems' models only",
        list = Problem::names()
    )]
    NotAProblem { scene: String, shader: String },
    #[error("scene `{scene}`: parameter `{name}`: {reason}")]
    SceneParameter {
        scene: String,
        name: String,
        reason: String,
    },
    #[error(
        "the render is {}x{} but the reference is {}x{}",
        render.0, render.1, reference.0, reference.1
    )]
    SizeMismatch {
        reference: (u32, u32),
        render: (u32, u32),
    },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error("the heat map's legend: {0}")]
    Legend(String),
}

/// The problems of the assignment, one reference shader pair each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Problem {
    Simple,
    Halflife,
    PhongA,
    PhongB,
    BlinnPhong,
    Toon,
    Uv,
    Aniso,
    CookTorrance,
}

impl Problem {
    pub const ALL: [Problem; 9] = [
        Problem::Simple,
        Problem::Halflife,
        Problem::PhongA,
        Problem::PhongB,
        Problem::BlinnPhong,
        Problem::Toon,
        Problem::Uv,
        Problem::Aniso,
        Problem::CookTorrance,
    ];

    /// The shader pair's name (`vsPhong_b.txt` is `Phong_b`).
    pub fn name(self) -> &'static str {
        match self {
            Problem::Simple => "Simple",
            Problem::Halflife => "Halflife",
            Problem::PhongA => "Phong_a",
            Problem::PhongB => "Phong_b",
            Problem::BlinnPhong => "BlinnPhong",
            Problem::Toon => "Toon",
            Problem::Uv => "UV",
            Problem::Aniso => "Aniso",
            Problem::CookTorrance => "CookTorrance",
        }
    }

    /// Parses a pair name, ignoring case.
    pub fn from_name(name: &str) -> Result<Problem, ReferenceError> {
        Problem::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| ReferenceError::UnknownProblem(name.to_string()))
    }

    fn names() -> String {
        Problem::ALL.map(Problem::name).join(", ")
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which Cook-Torrance terms the specular uses (`uniform int ct_terms`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CtTerms {
    /// 0: D F G / (pi V.N N.L).
    Full,
    /// 1: D / (4 V.N N.L).
    DOnly,
    /// 2: F / (pi V.N N.L).
    FOnly,
}

/// The user parameters of the reference shaders, with their GLSL initialisers as
/// defaults (docs/lighting-math.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub shininess: f64,
    pub toon_color: DVec3,
    pub silhouette: f64,
    pub base_color: DVec3,
    pub use_normal_map: bool,
    pub m: f64,
    pub rho0: DVec3,
    pub ct_terms: CtTerms,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            ka: 0.1,
            kd: 0.8,
            ks: 0.5,
            shininess: 32.0,
            toon_color: DVec3::new(1.0, 0.55, 0.1),
            silhouette: 0.25,
            base_color: DVec3::splat(0.8),
            use_normal_map: true,
            m: 0.25,
            rho0: DVec3::splat(0.8),
            ct_terms: CtTerms::Full,
        }
    }
}

impl Params {
    /// Sets the user parameter `name` (its GLSL name) from its components.
    pub fn set(&mut self, name: &str, value: &[f64]) -> Result<(), ReferenceError> {
        let err = |reason: String| ReferenceError::Parameter {
            name: name.to_string(),
            reason,
        };
        if let Some(bad) = value.iter().find(|x| !x.is_finite()) {
            return Err(err(format!("{bad} is not a finite number")));
        }
        // The rule every command follows (a scalar spreads over a vector).
        let fit = |n: usize| {
            crate::picture::parameter_value(value, n, false)
                .ok_or_else(|| err(format!("expects {n} component(s), got {}", value.len())))
        };
        let scalar = || fit(1).map(|v| v[0]);
        let vec3 = || fit(3).map(|v| DVec3::new(v[0], v[1], v[2]));
        match name {
            "ka" => self.ka = scalar()?,
            "kd" => self.kd = scalar()?,
            "ks" => self.ks = scalar()?,
            "shininess" => self.shininess = scalar()?,
            "silhouette" => self.silhouette = scalar()?,
            "m" => self.m = scalar()?,
            "toon_color" => self.toon_color = vec3()?,
            "base_color" => self.base_color = vec3()?,
            "rho0" => self.rho0 = vec3()?,
            "use_normal_map" => self.use_normal_map = scalar()? != 0.0,
            "ct_terms" => {
                self.ct_terms = match scalar()? {
                    0.0 => CtTerms::Full,
                    1.0 => CtTerms::DOnly,
                    2.0 => CtTerms::FOnly,
                    other => return Err(err(format!("{other} is not 0, 1 or 2"))),
                }
            }
            _ => {
                return Err(err(
                    "is not a parameter of the reference shaders (ka, kd, ks, shininess, \
                     toon_color, silhouette, base_color, use_normal_map, m, rho0, ct_terms)"
                        .to_string(),
                ))
            }
        }
        Ok(())
    }
}

/// Everything one reference picture needs.
#[derive(Debug, Clone)]
pub struct ReferenceScene {
    pub problem: Problem,
    pub mesh: Mesh,
    pub normal_map: Option<NormalMap>,
    pub camera: OrbitCamera,
    pub light: Light,
    /// Width, height in pixels.
    pub size: (u32, u32),
    /// The clear colour where no triangle covers a pixel.
    pub background: DVec3,
    pub params: Params,
    /// What was odd about the model file, for the caller to show.
    pub model_warnings: Vec<crate::model::ModelWarning>,
}

impl ReferenceScene {
    /// The reference scene of a checked [`Scene`]: its problem from the shader
    /// name (a problem name, or a path whose file is `vsNAME.txt` / `fsNAME.txt`),
    /// its model and normal map loaded as the runner loads them, and its
    /// parameters laid over the shaders' defaults.
    pub fn from_scene(scene: &Scene) -> Result<ReferenceScene, ReferenceError> {
        let problem =
            problem_of_shader(&scene.shader).ok_or_else(|| ReferenceError::NotAProblem {
                scene: scene.name.clone(),
                shader: scene.shader.clone(),
            })?;
        let options = ModelOptions {
            grid: scene.grid.unwrap_or(crate::model::DEFAULT_GRID),
            ..ModelOptions::default()
        };
        let crate::model::LoadedModel {
            mesh,
            warnings: model_warnings,
        } = scene.model.load_model(&options)?;
        let normal_map = match &scene.normal_map {
            Some(map) => Some(map.load_normal_map()?),
            None => None,
        };
        let mut params = Params::default();
        for (name, value) in &scene.params {
            params
                .set(name, value)
                .map_err(|e| ReferenceError::SceneParameter {
                    scene: scene.name.clone(),
                    name: name.clone(),
                    reason: match e {
                        ReferenceError::Parameter { reason, .. } => reason,
                        other => other.to_string(),
                    },
                })?;
        }
        Ok(ReferenceScene {
            problem,
            mesh,
            normal_map,
            camera: scene.camera,
            light: scene.light,
            size: scene.size,
            background: DVec3::from_array(scene.background.map(f64::from)),
            params,
            model_warnings,
        })
    }

    /// The framework values of this scene's frame (time 0).
    pub fn frame(&self) -> FrameInputs {
        FrameInputs::still(self.mesh.model_matrix, self.camera, self.light, self.size)
    }

    /// The effects this scene names.
    pub fn effects(&self) -> EffectSet {
        EffectSet::for_problem(self.problem, &self.params)
    }

    fn validate(&self) -> Result<(), ReferenceError> {
        let (width, height) = self.size;
        if width == 0
            || height == 0
            || width > MAX_SIZE
            || height > MAX_SIZE
            || width as u64 * height as u64 > MAX_PIXELS
        {
            return Err(ReferenceError::Size { width, height });
        }
        let mesh = &self.mesh;
        if !mesh.indices.len().is_multiple_of(3) {
            return Err(ReferenceError::PartialTriangle {
                mesh: mesh.name.clone(),
                count: mesh.indices.len(),
            });
        }
        if mesh.indices.is_empty() {
            return Err(ReferenceError::NoTriangles {
                mesh: mesh.name.clone(),
            });
        }
        if let Some((at, &index)) = mesh
            .indices
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= mesh.vertices.len())
        {
            return Err(ReferenceError::IndexOutOfRange {
                mesh: mesh.name.clone(),
                triangle: at / 3,
                index,
                vertices: mesh.vertices.len(),
            });
        }
        if self.effects().contains(Effect::NormalMap) {
            let map = self
                .normal_map
                .as_ref()
                .ok_or(ReferenceError::MissingNormalMap {
                    problem: self.problem,
                })?;
            let expected = map.width as usize * map.height as usize * 4;
            if map.rgba8.len() != expected || expected == 0 {
                return Err(ReferenceError::NormalMapSize {
                    name: map.name.clone(),
                    width: map.width,
                    height: map.height,
                    len: map.rgba8.len(),
                    expected,
                });
            }
        }
        let p = &self.params;
        let scalars = [
            ("ka", p.ka),
            ("kd", p.kd),
            ("ks", p.ks),
            ("shininess", p.shininess),
            ("silhouette", p.silhouette),
            ("m", p.m),
        ];
        let vectors = [
            ("toon_color", p.toon_color),
            ("base_color", p.base_color),
            ("rho0", p.rho0),
        ];
        for (name, value) in scalars {
            if !value.is_finite() {
                return Err(ReferenceError::Parameter {
                    name: name.to_string(),
                    reason: format!("{value} is not a finite number"),
                });
            }
        }
        for (name, value) in vectors {
            if !value.is_finite() {
                return Err(ReferenceError::Parameter {
                    name: name.to_string(),
                    reason: format!("{value} is not finite"),
                });
            }
        }
        Ok(())
    }
}

/// The problem a scene's `shader` value names: `Phong_b`, or a path such as
/// `glsl/vsPhong_b.txt`.
fn problem_of_shader(shader: &str) -> Option<Problem> {
    let stem = std::path::Path::new(shader).file_stem()?.to_str()?;
    Problem::from_name(stem).ok().or_else(|| {
        let pair = stem
            .strip_prefix("vs")
            .or_else(|| stem.strip_prefix("fs"))?;
        Problem::from_name(pair).ok()
    })
}

/// A finished reference picture.
#[derive(Debug, Clone)]
pub struct Rendering {
    pub image: FloatImage,
    /// Per pixel, the triangle (index into the mesh's triangles) drawn there.
    pub triangles: Vec<Option<u32>>,
    /// Per pixel, how near the model's nearest discontinuity the fragment is
    /// ([`program::Shaded::margin`]; infinite for the background).
    pub margins: Vec<f64>,
    /// The effects the scene names.
    pub named: EffectSet,
    /// How often each effect was evaluated (vertex and fragment stages).
    pub evaluated: EffectCounts,
}

/// Renders the scene in f64.
pub fn render(scene: &ReferenceScene) -> Result<Rendering, ReferenceError> {
    scene.validate()?;
    let (width, height) = scene.size;
    let frame = scene.frame();
    let program = Program::new(
        scene.problem,
        scene.params,
        &frame,
        scene.normal_map.as_ref(),
    );

    let stage: Vec<(raster::ClipVertex<program::Varyings>, EffectCounts)> = scene
        .mesh
        .vertices
        .par_iter()
        .map(|v| {
            let mut counts = EffectCounts::default();
            (program.vertex(v, &mut counts), counts)
        })
        .collect();
    let vertex_counts = stage
        .iter()
        .fold(EffectCounts::default(), |acc, (_, c)| acc.merge(*c));
    let vertices: Vec<_> = stage.into_iter().map(|(v, _)| v).collect();
    let raster = raster::Raster::new(width, height, &vertices, &scene.mesh.indices);

    // Each pixel shaded as soon as its fragment is interpolated: the
    // picture's fragments are never all in memory at once.
    let w = width as usize;
    let rows: Vec<(Vec<Option<(Shaded, u32)>>, EffectCounts)> = (0..height as usize)
        .into_par_iter()
        .map(|y| {
            let mut counts = EffectCounts::default();
            let px = (y * w..(y + 1) * w)
                .map(|i| {
                    raster.fragment(i).map(|f| {
                        (
                            program.fragment_with_margin(&f.varyings, &mut counts),
                            f.triangle,
                        )
                    })
                })
                .collect();
            (px, counts)
        })
        .collect();
    drop(raster);
    let fragment_counts = rows
        .iter()
        .fold(EffectCounts::default(), |acc, (_, c)| acc.merge(*c));
    let shaded: Vec<Option<(Shaded, u32)>> = rows.into_iter().flat_map(|(px, _)| px).collect();
    Ok(Rendering {
        image: FloatImage {
            width,
            height,
            rgb: shaded
                .iter()
                .map(|s| s.map_or(scene.background, |(s, _)| s.rgb))
                .collect(),
            covered: shaded.iter().map(Option::is_some).collect(),
        },
        triangles: shaded.iter().map(|s| s.map(|(_, t)| t)).collect(),
        margins: shaded
            .iter()
            .map(|s| s.map_or(f64::INFINITY, |(s, _)| s.margin))
            .collect(),
        named: program.effects(),
        evaluated: vertex_counts.merge(fragment_counts),
    })
}
