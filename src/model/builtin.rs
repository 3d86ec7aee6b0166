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
    crate::suggest::closest(
        name,
        BUILTIN_MODELS.iter().copied().chain(["bunny", "teapot"]),
    )
    .map(str::to_string)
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
            // The seam (s = 1) and the poles get exactly the positions of s = 0 and
            // of each other, so the surface is watertight: no crack for a pixel
            // to fall through.
            let phi = TAU * (s % 1.0);
            let (sin_theta, cos_theta) = match t {
                0.0 => (0.0, -1.0),
                1.0 => (0.0, 1.0),
                _ => (PI * (1.0 - t)).sin_cos(),
            };
            let p = if sin_theta == 0.0 {
                // Not 0 * sin(phi): that is -0.0 for half the pole's copies.
                DVec3::new(0.0, cos_theta, 0.0)
            } else {
                DVec3::new(sin_theta * phi.sin(), cos_theta, sin_theta * phi.cos())
            };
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
            // The seams repeat the positions of s = 0 and t = 0 exactly (watertight).
            let (position, normal) = torus_point(TAU * (s % 1.0), TAU * (t % 1.0));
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn p(v: &Vertex) -> DVec3 {
        glam::Vec3::from_array(v.position).as_dvec3()
    }

    fn n(v: &Vertex) -> DVec3 {
        glam::Vec3::from_array(v.normal).as_dvec3()
    }

    /// Twice the signed area vector of each triangle, and its centroid.
    fn faces(positions: &[DVec3], indices: &[u32]) -> Vec<(DVec3, DVec3)> {
        indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| positions[t[k] as usize]);
                ((b - a).cross(c - a), (a + b + c) / 3.0)
            })
            .collect()
    }

    /// Every edge (between positions, seams welded) is used once in each direction:
    /// the surface is closed and consistently oriented.
    fn assert_closed_and_oriented(mesh: &Mesh) {
        let key = |i: u32| {
            glam::Vec3::from_array(mesh.vertices[i as usize].position)
                .to_array()
                .map(f32::to_bits)
        };
        let mut edges: HashMap<([u32; 3], [u32; 3]), i32> = HashMap::new();
        for t in mesh.indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
                *edges.entry((a, b)).or_default() += 1;
            }
        }
        for (&(a, b), &count) in &edges {
            assert_eq!(count, 1, "{}: edge used {count} times one way", mesh.name);
            assert_eq!(edges.get(&(b, a)), Some(&1), "{}: open edge", mesh.name);
        }
    }

    fn builtin(name: &str) -> Mesh {
        load(name, &ModelOptions::default()).unwrap().unwrap().mesh
    }

    #[test]
    fn the_sphere_is_closed_with_unit_outward_normals() {
        let mesh = builtin("sphere");
        assert_closed_and_oriented(&mesh);
        for v in &mesh.vertices {
            assert!((n(v).length() - 1.0).abs() < 1e-6);
            assert!(n(v).dot(p(v)) > 0.999);
            assert_eq!(v.color, DEFAULT_COLOR);
        }
        let positions: Vec<DVec3> = mesh.vertices.iter().map(p).collect();
        for (area, centroid) in faces(&positions, &mesh.indices) {
            assert!(area.dot(centroid) > 0.0, "a triangle faces inward");
        }
        let top = positions.iter().map(|q| q.y).fold(f64::MIN, f64::max);
        assert!((top - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_torus_mesh_is_the_assignments_torus_facing_out() {
        let mesh = builtin("torus");
        assert_closed_and_oriented(&mesh);
        for v in &mesh.vertices {
            let q = p(v);
            let ring = DVec3::new(q.x, q.y, 0.0).normalize() * TORUS_R;
            assert!(((q - ring).length() - TORUS_TUBE_R).abs() < 1e-6);
            assert!((n(v) - (q - ring) / TORUS_TUBE_R).length() < 1e-5);
        }
        let positions: Vec<DVec3> = mesh.vertices.iter().map(p).collect();
        for (t, (area, _)) in mesh
            .indices
            .chunks_exact(3)
            .zip(faces(&positions, &mesh.indices))
        {
            assert!(area.dot(n(&mesh.vertices[t[0] as usize])) > 0.0);
        }
        // Fitted: the outer equator (radius R + r) lands on the unit sphere.
        let far = positions
            .iter()
            .map(|q| mesh.model_matrix.transform_point3(*q).length())
            .fold(0.0, f64::max);
        assert!((far - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_cube_has_sharp_faces_pointing_out() {
        let mesh = builtin("cube");
        assert_eq!(mesh.triangle_count(), 6 * 8 * 8 * 2);
        assert_closed_and_oriented(&mesh);
        let positions: Vec<DVec3> = mesh.vertices.iter().map(p).collect();
        for (t, (area, centroid)) in mesh
            .indices
            .chunks_exact(3)
            .zip(faces(&positions, &mesh.indices))
        {
            let normal = n(&mesh.vertices[t[0] as usize]);
            assert!((area.normalize() - normal).length() < 1e-9);
            // The face normal is the axis the centroid lies farthest along.
            assert!((centroid.dot(normal) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_plane_faces_up() {
        let mesh = builtin("plane");
        let positions: Vec<DVec3> = mesh.vertices.iter().map(p).collect();
        for (area, _) in faces(&positions, &mesh.indices) {
            assert!(area.normalize().dot(DVec3::Y) > 0.999999);
        }
        assert!(mesh
            .vertices
            .iter()
            .all(|v| v.normal == [0.0, 1.0, 0.0] && v.position[1] == 0.0));
    }

    #[test]
    fn the_uv_torus_covers_the_parameter_square_with_seams_duplicated() {
        let opts = ModelOptions {
            grid: 16,
            ..ModelOptions::default()
        };
        let mesh = load("uv-torus", &opts).unwrap().unwrap().mesh;
        assert_eq!(mesh.vertices.len(), 17 * 17);
        assert_eq!(mesh.triangle_count(), 2 * 16 * 16);
        assert_eq!(mesh.model_matrix, DMat4::IDENTITY);
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for v in &mesh.vertices {
            assert_eq!(v.position, [0.0; 3]);
            assert_eq!(v.normal, [0.0; 3]);
            for k in 0..2 {
                lo[k] = lo[k].min(v.in_parameter[k]);
                hi[k] = hi[k].max(v.in_parameter[k]);
                assert!((v.texcoord[k] - v.in_parameter[k] / TAU as f32).abs() < 1e-6);
            }
        }
        assert_eq!(lo, [0.0, 0.0]);
        assert_eq!(hi, [TAU as f32, TAU as f32]);
        // The seam: u = 0 and u = 2pi both exist on every row, as separate vertices.
        for j in 0..=16 {
            let row: Vec<&Vertex> = mesh.vertices[j * 17..(j + 1) * 17].iter().collect();
            assert_eq!(row[0].in_parameter[0], 0.0);
            assert_eq!(row[16].in_parameter[0], TAU as f32);
            assert_eq!(row[0].in_parameter[1], row[16].in_parameter[1]);
        }
        // Made into the torus the way a shader would, every triangle faces out.
        let made: Vec<(DVec3, DVec3)> = mesh
            .vertices
            .iter()
            .map(|v| torus_point(v.in_parameter[0] as f64, v.in_parameter[1] as f64))
            .collect();
        let positions: Vec<DVec3> = made.iter().map(|m| m.0).collect();
        for (t, (area, _)) in mesh
            .indices
            .chunks_exact(3)
            .zip(faces(&positions, &mesh.indices))
        {
            assert!(area.dot(made[t[0] as usize].1) > 0.0);
        }
    }

    #[test]
    fn uv_torus_grids_outside_the_limits_are_refused() {
        for grid in [0, MAX_GRID + 1] {
            let opts = ModelOptions {
                grid,
                ..ModelOptions::default()
            };
            let err = load("uv-torus", &opts).unwrap_err();
            assert!(matches!(err, ModelError::GridOutOfRange { .. }), "{err}");
        }
        let opts = ModelOptions {
            grid: 100,
            max_triangles: 1000,
        };
        let err = load("uv-torus", &opts).unwrap_err().to_string();
        assert!(err.contains("1000"), "{err}");
    }

    #[test]
    fn bunny_and_teapot_load_upright_and_fitted() {
        for (name, vertices, triangles) in [("bunny.obj", 1839, 3674), ("teapot", 529, 992)] {
            let loaded = load(name, &ModelOptions::default()).unwrap().unwrap();
            assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
            let mesh = loaded.mesh;
            assert_eq!(mesh.vertices.len(), vertices, "{name}");
            assert_eq!(mesh.triangle_count(), triangles, "{name}");
            let world: Vec<DVec3> = mesh
                .vertices
                .iter()
                .map(|v| mesh.model_matrix.transform_point3(p(v)))
                .collect();
            let far = world.iter().map(|q| q.length()).fold(0.0, f64::max);
            assert!((far - 1.0).abs() < 1e-6, "{name}: {far}");
            // Counter-clockwise outside: the enclosed volume is positive.
            let volume: f64 = mesh
                .indices
                .chunks_exact(3)
                .map(|t| {
                    let [a, b, c] = [0, 1, 2].map(|k| world[t[k] as usize]);
                    a.dot(b.cross(c)) / 6.0
                })
                .sum();
            assert!(volume > 0.0, "{name}: volume {volume}");
            for v in &mesh.vertices {
                assert!((n(v).length() - 1.0).abs() < 1e-5);
                assert_eq!(v.color, DEFAULT_COLOR);
            }
        }
        // +Y up: the teapot's highest point is the lid's knob, on the body's axis,
        // and its widest extent (spout to handle) is along x.
        let teapot = builtin("teapot");
        let top = teapot
            .vertices
            .iter()
            .max_by(|a, b| a.position[1].total_cmp(&b.position[1]))
            .unwrap();
        let bottom = teapot
            .vertices
            .iter()
            .min_by(|a, b| a.position[1].total_cmp(&b.position[1]))
            .unwrap();
        assert!((top.position[0] - bottom.position[0]).abs() < 1e-6);
        assert!(top.normal[1] > 0.9 && bottom.normal[1] < -0.9);
    }

    #[test]
    fn the_bunny_is_closed_and_the_teapot_consistently_oriented() {
        assert_closed_and_oriented(&builtin("bunny"));
        // The teapot has open edges (the rim under the lid, the spout's tip, where
        // handle and spout meet the body), but no edge is used twice in one
        // direction: no face is flipped.
        let teapot = builtin("teapot");
        let mut directed = std::collections::HashSet::new();
        for t in teapot.indices.chunks_exact(3) {
            for k in 0..3 {
                assert!(
                    directed.insert((t[k], t[(k + 1) % 3])),
                    "flipped face near {t:?}"
                );
            }
        }
    }

    #[test]
    fn the_embedded_assets_name_their_source_and_licence() {
        for (text, package) in [(BUNNY_OBJ, "bunny@1.0.1"), (TEAPOT_OBJ, "teapot@1.0.0")] {
            let header: String = text.lines().take_while(|l| l.starts_with('#')).collect();
            assert!(header.contains(package), "{header}");
            assert!(header.contains("Public Domain"), "{header}");
            assert!(header.contains("tools/convert-models"), "{header}");
        }
    }

    #[test]
    fn near_misses_of_builtin_names_are_suggested() {
        assert_eq!(closest("bunny.ob").as_deref(), Some("bunny.obj"));
        assert_eq!(closest("Sphere").as_deref(), Some("sphere"));
        assert_eq!(closest("uvtorus").as_deref(), Some("uv-torus"));
        assert_eq!(closest("my_model.obj"), None);
    }
}
