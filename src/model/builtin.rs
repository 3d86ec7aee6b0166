//! The built-in models: the two embedded OBJ assets and the shapes made in code.
//!
//! In: a name and the [`ModelOptions`]. Out: the model, or `None` when the name is
//! not a built-in (then it is a path). Every generated surface is a grid over
//! (s, t) in [0, 1]^2 with `texcoord = (s, t)`, oriented so that dp/ds x dp/dt
//! points outward: that makes the triangles counter-clockwise seen from outside and
//! gives a tangent frame (dp/ds, dp/dt, normal) that matches the normal maps.
//! Generated meshes are [`DEFAULT_COLOR`] grey, so brightness differences in a
//! picture come from the lighting alone.

use super::{
    obj, LoadedModel, Mesh, ModelError, ModelOptions, Vertex, BUILTIN_MODELS, DEFAULT_COLOR,
};
use glam::{DMat4, DVec3};
use std::f64::consts::{PI, TAU};
use std::path::Path;

const BUNNY_OBJ: &str = include_str!("../../assets/models/bunny.obj");
const TEAPOT_OBJ: &str = include_str!("../../assets/models/teapot.obj");

/// The torus the assignment asks for: ring radius R and tube radius r. The torus mesh
/// uses the same numbers as the uv-torus, so the two can be compared.
pub const TORUS_R: f64 = 1.0;
pub const TORUS_TUBE_R: f64 = 0.25;

/// The largest uv-torus grid: 4096^2 quads is already over the default triangle
/// limit, and (4097)^2 vertices still index with u32.
pub const MAX_GRID: u32 = 4096;

/// The built-in model called `name`, or `None`.
pub(super) fn load(name: &str, opts: &ModelOptions) -> Result<Option<LoadedModel>, ModelError> {
    let plain = |mesh: Mesh| {
        Ok(Some(LoadedModel {
            mesh,
            warnings: Vec::new(),
        }))
    };
    match name {
        "bunny" | "bunny.obj" => {
            obj::load_text(Path::new("bunny.obj"), "bunny", BUNNY_OBJ, None, opts).map(Some)
        }
        "teapot" | "teapot.obj" => {
            obj::load_text(Path::new("teapot.obj"), "teapot", TEAPOT_OBJ, None, opts).map(Some)
        }
        "sphere" => plain(sphere()),
        "torus" => plain(torus()),
        "cube" => plain(cube()),
        "plane" => plain(plane()),
        "uv-torus" => plain(uv_torus(opts)?),
        _ => Ok(None),
    }
}

/// The built-in name closest to a mistyped one, if any is close.
pub(super) fn closest(name: &str) -> Option<String> {
    let lower = name.to_ascii_lowercase();
    BUILTIN_MODELS
        .iter()
        .chain(["bunny", "teapot"].iter())
        .map(|b| (strsim::levenshtein(&lower, b), *b))
        .filter(|(d, b)| *d <= 2 && *d < b.len())
        .min()
        .map(|(_, b)| b.to_string())
}

/// A point and its unit normal.
struct Sample {
    position: DVec3,
    normal: DVec3,
}

/// Appends a `cols` x `rows` grid of `surface(s, t)` to `vertices`/`indices`,
/// leaving out triangles of zero area (the poles of a sphere).
fn grid(
    cols: u32,
    rows: u32,
    surface: impl Fn(f64, f64) -> Sample,
    vertices: &mut Vec<Vertex>,
    indices: &mut Vec<u32>,
) {
    let base = vertices.len() as u32;
    for j in 0..=rows {
        for i in 0..=cols {
            let (s, t) = (i as f64 / cols as f64, j as f64 / rows as f64);
            let Sample { position, normal } = surface(s, t);
            vertices.push(Vertex {
                position: position.as_vec3().to_array(),
                normal: normal.as_vec3().to_array(),
                color: DEFAULT_COLOR,
                in_parameter: [0.0, 0.0],
                texcoord: [s as f32, t as f32],
            });
        }
    }
    let at = |i: u32, j: u32| base + j * (cols + 1) + i;
    let area2 = |vs: &[Vertex], tri: [u32; 3]| {
        let p = tri.map(|k| glam::Vec3::from_array(vs[k as usize].position).as_dvec3());
        (p[1] - p[0]).cross(p[2] - p[0]).length()
    };
    for j in 0..rows {
        for i in 0..cols {
            for tri in [
                [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
            ] {
                if area2(vertices, tri) > 1e-12 {
                    indices.extend(tri);
                }
            }
        }
    }
}

/// A unit UV sphere, +Y through the poles, 64 x 32 quads; the seam at s = 0 = 1 is
/// duplicated for the texture coordinates.
fn sphere() -> Mesh {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    grid(
        64,
        32,
        |s, t| {
            // t runs from the south pole (t = 0) to the north pole, so that
            // dp/ds x dp/dt points outward.
            let (phi, theta) = (TAU * s, PI * (1.0 - t));
            let p = DVec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            Sample {
                position: p,
                normal: p,
            }
        },
        &mut vertices,
        &mut indices,
    );
    Mesh::fitted("sphere", vertices, indices)
}

/// The torus point and normal at parameters (u, v) in radians, as the assignment
/// defines it: the ring around +Z, u around the ring, v around the tube.
pub fn torus_point(u: f64, v: f64) -> (DVec3, DVec3) {
    let normal = DVec3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
    let centre = DVec3::new(u.cos(), u.sin(), 0.0) * TORUS_R;
    (centre + normal * TORUS_TUBE_R, normal)
}

/// The torus as a mesh, 64 x 32 quads.
fn torus() -> Mesh {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    grid(
        64,
        32,
        |s, t| {
            let (position, normal) = torus_point(TAU * s, TAU * t);
            Sample { position, normal }
        },
        &mut vertices,
        &mut indices,
    );
    Mesh::fitted("torus", vertices, indices)
}

/// The cube [-1, 1]^3, each face 8 x 8 quads with its own flat normal (the edges
/// are sharp). Side faces have t pointing up.
fn cube() -> Mesh {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    // (normal, s axis, t axis) with s x t = normal.
    let faces = [
        (DVec3::X, DVec3::NEG_Z, DVec3::Y),
        (DVec3::NEG_X, DVec3::Z, DVec3::Y),
        (DVec3::Z, DVec3::X, DVec3::Y),
        (DVec3::NEG_Z, DVec3::NEG_X, DVec3::Y),
        (DVec3::Y, DVec3::X, DVec3::NEG_Z),
        (DVec3::NEG_Y, DVec3::X, DVec3::Z),
    ];
    for (n, a, b) in faces {
        grid(
            8,
            8,
            |s, t| Sample {
                position: n + a * (2.0 * s - 1.0) + b * (2.0 * t - 1.0),
                normal: n,
            },
            &mut vertices,
            &mut indices,
        );
    }
    Mesh::fitted("cube", vertices, indices)
}

/// The square [-1, 1]^2 in the XZ plane facing +Y, 16 x 16 quads.
fn plane() -> Mesh {
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    grid(
        16,
        16,
        |s, t| Sample {
            position: DVec3::new(2.0 * s - 1.0, 0.0, 1.0 - 2.0 * t),
            normal: DVec3::Y,
        },
        &mut vertices,
        &mut indices,
    );
    Mesh::fitted("plane", vertices, indices)
}

/// The parametric grid: `in_parameter = (u, v)` in radians over [0, 2pi]^2 and
/// `texcoord = (u, v) / 2pi`, nothing else; the shader makes positions and normals.
/// Row and column 0 are repeated at 2pi so the texture coordinates do not wrap
/// inside a triangle. Triangles follow the same (u, v) order as the torus mesh, so
/// they are counter-clockwise seen from outside when the shader uses
/// [`torus_point`]'s formula.
fn uv_torus(opts: &ModelOptions) -> Result<Mesh, ModelError> {
    let n = opts.grid;
    let triangles = 2 * (n as u64) * (n as u64);
    if n == 0 || n > MAX_GRID || triangles > opts.max_triangles as u64 {
        return Err(ModelError::GridOutOfRange {
            grid: n,
            max: MAX_GRID,
            limit: opts.max_triangles,
        });
    }
    let mut vertices = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
            vertices.push(Vertex {
                in_parameter: [(TAU * s) as f32, (TAU * t) as f32],
                texcoord: [s as f32, t as f32],
                ..Vertex::default()
            });
        }
    }
    let at = |i: u32, j: u32| j * (n + 1) + i;
    let mut indices = Vec::with_capacity(triangles as usize * 3);
    for j in 0..n {
        for i in 0..n {
            indices.extend([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            indices.extend([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Ok(Mesh {
        name: "uv-torus".to_string(),
        vertices,
        indices,
        model_matrix: DMat4::IDENTITY,
    })
}
