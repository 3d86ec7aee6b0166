//! Models: what the runner draws and the reference renderer rasterises.
//!
//! In: an OBJ file (through tobj) or the name of a built-in model. Out: a [`Mesh`]
//! in the fixed vertex layout of `crate::interface::VERTEX_INPUTS`, plus the Model
//! matrix that centres it and scales it to the unit sphere. Refuses: missing or
//! malformed files, meshes without faces, out-of-range indices, non-finite
//! coordinates, meshes over the size limit, each with the file and line.
//!
//! [`load`] is the entry point: a built-in name (see [`BUILTIN_MODELS`]) or a path.
//! `obj` reads files, `builtin` generates the parametric shapes, `normals` computes
//! smooth normals for files that have none.

pub mod builtin;
mod normals;
mod obj;

pub use normals::smooth_normals;

use std::fmt;
use std::path::{Path, PathBuf};

use bytemuck::{Pod, Zeroable};
use glam::{DMat4, DVec3};

/// One vertex of the fixed layout, interleaved in location order. Models that lack
/// an attribute leave it zero (the uv-torus has only `in_parameter` and `texcoord`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: [f32; 3],
    pub in_parameter: [f32; 2],
    pub texcoord: [f32; 2],
}

impl Vertex {
    /// Byte offset of each attribute, in location order (0..=4).
    pub const OFFSETS: [u32; 5] = [0, 12, 24, 36, 44];
    pub const STRIDE: u32 = std::mem::size_of::<Vertex>() as u32;
}

/// An indexed triangle mesh.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Shown in messages and output file names (`bunny`, `uv-torus`, a file stem).
    pub name: String,
    pub vertices: Vec<Vertex>,
    /// Three per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
    /// Object space -> world space: centres the model and scales it to the unit
    /// sphere. The identity for the uv-torus, whose positions the shader makes.
    pub model_matrix: DMat4,
}

impl Mesh {
    /// Triangles whose corners are collinear or coincide.
    pub fn zero_area_triangles(&self) -> usize {
        let at = |i: u32| glam::Vec3::from(self.vertices[i as usize].position);
        self.indices
            .chunks_exact(3)
            .filter(|t| {
                let (a, b, c) = (at(t[0]), at(t[1]), at(t[2]));
                (b - a).cross(c - a).length_squared() == 0.0
            })
            .count()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The matrix that moves the bounding-box centre of `positions` to the origin
    /// and scales the farthest vertex to distance 1.
    pub fn fit_unit_sphere(positions: impl Iterator<Item = [f32; 3]> + Clone) -> DMat4 {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in positions.clone() {
            let p = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if !lo.is_finite() || !hi.is_finite() {
            return DMat4::IDENTITY;
        }
        let centre = (lo + hi) * 0.5;
        let radius = positions
            .map(|p| (DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) - centre).length())
            .fold(0.0f64, f64::max);
        let scale = if radius > 0.0 { 1.0 / radius } else { 1.0 };
        DMat4::from_scale(DVec3::splat(scale)) * DMat4::from_translation(-centre)
    }
}

/// The colour of vertices that have neither an OBJ vertex colour nor a material Kd.
pub const DEFAULT_COLOR: [f32; 3] = [0.8, 0.8, 0.8];

/// The uv-torus resolution when none is asked for: 64 x 64 quads.
pub const DEFAULT_GRID: u32 = 64;

/// The default triangle limit. 20 million triangles is about 1 GiB of vertex data in
/// the worst case (every corner its own vertex, 52 bytes each) and well past any
/// model a lighting exercise needs.
pub const DEFAULT_MAX_TRIANGLES: usize = 20_000_000;

/// The names [`load`] knows without a file, in the order they are listed to users.
pub const BUILTIN_MODELS: [&str; 7] = [
    "bunny.obj",
    "teapot.obj",
    "sphere",
    "torus",
    "cube",
    "plane",
    "uv-torus",
];

/// How models are built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelOptions {
    /// The uv-torus has `grid` x `grid` quads (2 * grid^2 triangles).
    pub grid: u32,
    /// Models with more triangles are refused with [`ModelError::TooManyTriangles`].
    pub max_triangles: usize,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            grid: DEFAULT_GRID,
            max_triangles: DEFAULT_MAX_TRIANGLES,
        }
    }
}

/// Something a model file got wrong; each names the file, and the line where the
/// file has one.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{}", not_found_message(name, path, suggestion.as_deref()))]
    NotFound {
        name: String,
        path: PathBuf,
        suggestion: Option<String>,
    },
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}", path = path.display())]
    Malformed {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}:{line}: {what} is not a finite number (`{text}`)", path = path.display())]
    NonFinite {
        path: PathBuf,
        line: usize,
        what: &'static str,
        text: String,
    },
    #[error("{path}:{line}: {kind} index {index} is out of range: the file has {count} {plural}{defined}",
        path = path.display(), plural = if *count == 1 { kind.to_string() } else { kind.plural().to_string() },
        defined = if *relative { " defined before this line" } else { "" })]
    IndexOutOfRange {
        path: PathBuf,
        line: usize,
        kind: IndexKind,
        index: i64,
        count: usize,
        relative: bool,
    },
    #[error("{path}: the model has no faces (no `f` lines with three or more vertices)", path = path.display())]
    NoFaces { path: PathBuf },
    #[error("{path}: the model has {count} triangles, over the limit of {limit}", path = path.display())]
    TooManyTriangles {
        path: PathBuf,
        count: usize,
        limit: usize,
    },
    #[error("uv-torus grid {grid} is out of range: it must be 1..={max} (and 2 * grid^2 within the triangle limit of {limit})")]
    GridOutOfRange { grid: u32, max: u32, limit: usize },
    #[error("{path}: {source}", path = path.display())]
    Obj {
        path: PathBuf,
        source: tobj::LoadError,
    },
}

/// A name with a folder in it was meant as a file; a bare word may have been meant
/// as a built-in, so the built-ins are listed.
fn not_found_message(name: &str, path: &std::path::Path, suggestion: Option<&str>) -> String {
    let mut text = format!("{}: no such file", path.display());
    if !name.contains(['/', '\\']) {
        text.push_str(&format!(
            ", and `{name}` is not a built-in model (built-ins: {})",
            BUILTIN_MODELS.join(", ")
        ));
    }
    if let Some(s) = suggestion {
        text.push_str(&format!("; did you mean `{s}`?"));
    }
    text
}

/// Which of an OBJ face's three index kinds is meant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IndexKind {
    Position,
    Texcoord,
    Normal,
}

impl IndexKind {
    fn plural(self) -> &'static str {
        match self {
            IndexKind::Position => "vertices",
            IndexKind::Texcoord => "texture coordinates",
            IndexKind::Normal => "normals",
        }
    }
}

impl fmt::Display for IndexKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IndexKind::Position => "vertex",
            IndexKind::Texcoord => "texture coordinate",
            IndexKind::Normal => "normal",
        })
    }
}

/// Something a model file does that is allowed but probably not meant; the model
/// still loads.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelWarning {
    /// `vn` lines of zero length, kept as they are (the shaders must cope).
    ZeroLengthNormals {
        path: PathBuf,
        count: usize,
        first_line: usize,
    },
    /// Some faces carry normals and others do not, so every normal was computed.
    PartialNormals { path: PathBuf },
    /// Some faces carry texture coordinates and others do not, so none are used.
    PartialTexcoords { path: PathBuf },
    /// The material library could not be used; the default colour stands in.
    Materials { path: PathBuf, message: String },
    /// A `usemtl` names a material no library defines; its faces get the default
    /// colour.
    UnknownMaterial {
        path: PathBuf,
        line: usize,
        name: String,
    },
    /// Computed normals: vertices touched only by zero-area triangles, given the
    /// direction from the model's centre instead.
    DegenerateVertices { path: PathBuf, count: usize },
    /// Every triangle has zero area: the model draws nothing.
    AllTrianglesDegenerate { path: PathBuf, count: usize },
}

impl fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelWarning::ZeroLengthNormals {
                path,
                count,
                first_line,
            } => write!(
                f,
                "{}:{first_line}: {count} normal(s) of zero length, kept as they are",
                path.display()
            ),
            ModelWarning::PartialNormals { path } => write!(
                f,
                "{}: only some faces have normals; all normals were computed instead",
                path.display()
            ),
            ModelWarning::PartialTexcoords { path } => write!(
                f,
                "{}: only some faces have texture coordinates; none are used",
                path.display()
            ),
            ModelWarning::Materials { path, message } => write!(
                f,
                "{}: materials not used ({message}); vertices get the default colour",
                path.display()
            ),
            ModelWarning::UnknownMaterial { path, line, name } => write!(
                f,
                "{}:{line}: no material library defines `{name}`; its faces get the default colour",
                path.display()
            ),
            ModelWarning::DegenerateVertices { path, count } => write!(
                f,
                "{}: {count} vertex(es) touch only zero-area triangles; their normals point away from the centre",
                path.display()
            ),
            ModelWarning::AllTrianglesDegenerate { path, count } => write!(
                f,
                "{}: all {count} triangle(s) have zero area, so nothing will be drawn",
                path.display()
            ),
        }
    }
}

/// A loaded model and what was odd about it.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    pub mesh: Mesh,
    pub warnings: Vec<ModelWarning>,
}

/// Loads a built-in model by name or an OBJ file by path; warnings are dropped (use
/// [`load_with_warnings`] to show them).
pub fn load(name_or_path: &str, opts: &ModelOptions) -> Result<Mesh, ModelError> {
    load_with_warnings(name_or_path, opts).map(|loaded| loaded.mesh)
}

/// The error [`load`] gives for a name that is neither a built-in nor an
/// existing file, found without loading anything (the viewer checks its model
/// before it opens a window).
pub fn check_name(name_or_path: &str) -> Result<(), ModelError> {
    let builtin =
        BUILTIN_MODELS.contains(&name_or_path) || ["bunny", "teapot"].contains(&name_or_path);
    if builtin || Path::new(name_or_path).exists() {
        return Ok(());
    }
    Err(ModelError::NotFound {
        name: name_or_path.to_string(),
        path: PathBuf::from(name_or_path),
        suggestion: builtin::closest(name_or_path),
    })
}

/// Like [`load`], also returning the warnings.
pub fn load_with_warnings(
    name_or_path: &str,
    opts: &ModelOptions,
) -> Result<LoadedModel, ModelError> {
    if let Some(loaded) = builtin::load(name_or_path, opts)? {
        return Ok(loaded);
    }
    check_name(name_or_path)?;
    let path = PathBuf::from(name_or_path);
    let mut loaded = obj::load_file(&path, opts)?;
    let triangles = loaded.mesh.triangle_count();
    if triangles > 0 && loaded.mesh.zero_area_triangles() == triangles {
        loaded.warnings.push(ModelWarning::AllTrianglesDegenerate {
            path,
            count: triangles,
        });
    }
    Ok(loaded)
}

/// Loads OBJ text that is not a file of the user's (a built-in scene's model);
/// `path` names it in messages and gives the mesh its name.
pub fn load_obj_text(
    path: &Path,
    text: &str,
    opts: &ModelOptions,
) -> Result<LoadedModel, ModelError> {
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_string());
    obj::load_text(path, &name, text, None, opts)
}

impl Mesh {
    /// Builds a mesh whose Model matrix fits it to the unit sphere.
    pub(crate) fn fitted(name: &str, vertices: Vec<Vertex>, indices: Vec<u32>) -> Mesh {
        let model_matrix = Mesh::fit_unit_sphere(vertices.iter().map(|v| v.position));
        Mesh {
            name: name.to_string(),
            vertices,
            indices,
            model_matrix,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_layout_matches_the_interface_offsets() {
        let v = Vertex::default();
        let base = &v as *const Vertex as usize;
        let offsets = [
            &v.position as *const _ as usize,
            &v.normal as *const _ as usize,
            &v.color as *const _ as usize,
            &v.in_parameter as *const _ as usize,
            &v.texcoord as *const _ as usize,
        ];
        for (i, o) in offsets.iter().enumerate() {
            assert_eq!((o - base) as u32, Vertex::OFFSETS[i]);
        }
        assert_eq!(Vertex::STRIDE, 52);
    }

    #[test]
    fn fit_unit_sphere_centres_and_scales() {
        let pts = [[10.0f32, 0.0, 0.0], [14.0, 0.0, 0.0], [12.0, 1.0, 0.0]];
        let m = Mesh::fit_unit_sphere(pts.iter().copied());
        let far = pts
            .iter()
            .map(|p| {
                m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
                    .length()
            })
            .fold(0.0f64, f64::max);
        assert!((far - 1.0).abs() < 1e-9);
        let c = m.transform_point3(DVec3::new(12.0, 0.5, 0.0));
        assert!(c.length() < 1e-9);
    }
}
