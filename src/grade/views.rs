//! The views a problem is judged in, and the f64 geometry of each view's pixels.
//!
//! In: a [`Problem`] and the grading image size. Out: [`View`]s (mesh, camera,
//! light, normal map, what the view is for) and, per view, a [`Geometry`]: for
//! every pixel the reference rasteriser covers, the triangle and its
//! perspective-correct barycentric weights, with the per-vertex camera-space
//! quantities the lighting models use (position, normal, colour, tangent frame,
//! torus parameter). Geometry does not depend on the student: it is computed once
//! per view and shared by the class. Refuses nothing: the views are built in.
//!
//! The views: the problem's default scene, a coarse sphere where interpolation
//! shows (Phong_a against Phong_b, a missing renormalisation), and the default
//! model seen from a moved camera under a moved light, so a picture tuned to one
//! view cannot pass, and for the problems with a highlight a grazing view: a low
//! camera and a light from the side, where N.L and V.N both approach 0.

use crate::camera::{Light, OrbitCamera};
use crate::framework_values::FrameInputs;
use crate::model::{Mesh, ModelOptions, Vertex};
use crate::normal_map::NormalMap;
use crate::picture::RenderSettings;
use crate::reference::program::{FrameConsts, Varyings};
use crate::reference::raster::{rasterize, ClipVertex, Varying};
use crate::reference::Problem;
use glam::DVec3;
use rayon::prelude::*;

/// One picture a problem is judged on.
#[derive(Debug, Clone)]
pub struct View {
    /// `default`, `coarse`, `moved`, `grazing`.
    pub name: &'static str,
    pub mesh: Mesh,
    pub normal_map: Option<NormalMap>,
    pub camera: OrbitCamera,
    pub light: Light,
    pub size: (u32, u32),
}

impl View {
    /// What the runner draws for this view: the student's own parameter values.
    pub fn settings(&self) -> RenderSettings {
        RenderSettings {
            size: self.size,
            msaa: 1,
            background: [0.0; 3],
            camera: self.camera,
            light: self.light,
            ..RenderSettings::default()
        }
    }

    pub fn frame(&self) -> FrameInputs {
        FrameInputs::still(self.mesh.model_matrix, self.camera, self.light, self.size)
    }
}

fn camera(azimuth: f64, elevation: f64, distance: f64) -> OrbitCamera {
    OrbitCamera {
        azimuth_deg: azimuth,
        elevation_deg: elevation,
        distance,
        ..OrbitCamera::default()
    }
}

fn light(x: f64, y: f64, z: f64) -> Light {
    Light {
        position: [x, y, z],
    }
}

/// The views of `problem`, each `size` pixels.
pub fn views_for(problem: Problem, size: (u32, u32)) -> Vec<View> {
    let load = |name: &str, grid: u32| {
        let options = ModelOptions {
            grid,
            ..ModelOptions::default()
        };
        crate::model::load(name, &options).expect("the built-in models load")
    };
    let (model, cam, lit) = match problem {
        Problem::Uv => (
            load("uv-torus", 96),
            camera(0.0, 35.0, 3.8),
            light(3.0, 4.0, 5.0),
        ),
        Problem::CookTorrance => (
            load("torus", 0),
            camera(0.0, 35.0, 3.0),
            light(4.0, 4.0, 4.0),
        ),
        Problem::Aniso => (
            load("sphere", 0),
            camera(90.0, 15.0, 3.0),
            light(4.0, 3.0, 3.0),
        ),
        Problem::PhongA => (
            coarse_sphere(),
            camera(20.0, 10.0, 3.0),
            light(4.0, 3.0, 4.0),
        ),
        _ => (
            load("bunny", 0),
            camera(0.0, 20.0, 3.0),
            light(4.0, 4.0, 4.0),
        ),
    };
    let normal_map = (problem == Problem::Uv)
        .then(|| crate::normal_map::builtin_normal_map("bumpy").expect("built-in map"));
    let view = |name, mesh: Mesh, camera, light| View {
        name,
        mesh,
        normal_map: normal_map.clone(),
        camera,
        light,
        size,
    };
    let mut views = vec![view("default", model.clone(), cam, lit)];
    if problem != Problem::Uv {
        let (c, l) = if problem == Problem::PhongA {
            (camera(-30.0, 25.0, 3.0), light(-3.0, 4.0, 3.0))
        } else {
            (camera(20.0, 10.0, 3.0), light(4.0, 3.0, 4.0))
        };
        let coarse = if problem == Problem::PhongA {
            load("bunny", 0)
        } else {
            coarse_sphere()
        };
        views.push(view("coarse", coarse, c, l));
    }
    let moved_camera = camera(
        cam.azimuth_deg + 130.0,
        cam.elevation_deg + 10.0,
        cam.distance,
    );
    views.push(view(
        "moved",
        model.clone(),
        moved_camera,
        light(-3.0, 4.0, 2.0),
    ));
    if matches!(
        problem,
        Problem::PhongB | Problem::BlinnPhong | Problem::Aniso | Problem::CookTorrance
    ) {
        // The hard case: a low camera and a light from the side and a little
        // behind, so the highlight sits where both N.L and V.N approach 0 (a
        // division by one of them, or pow and acos at their domain's edge,
        // shows here first).
        let low = camera(cam.azimuth_deg, 5.0, cam.distance);
        let az = (cam.azimuth_deg + 100.0).to_radians();
        let (el, d) = (10f64.to_radians(), 5.0);
        let side = light(
            az.sin() * el.cos() * d,
            el.sin() * d,
            az.cos() * el.cos() * d,
        );
        views.push(view("grazing", model, low, side));
    }
    views
}

/// A unit sphere of 12 x 6 segments with smooth normals: big triangles, so
/// interpolated colours and unnormalised interpolated normals show.
pub fn coarse_sphere() -> Mesh {
    let (cols, rows) = (12u32, 6u32);
    let mut vertices = Vec::new();
    for j in 0..=rows {
        for i in 0..=cols {
            let theta = std::f64::consts::PI * j as f64 / rows as f64;
            let phi = std::f64::consts::TAU * i as f64 / cols as f64;
            let p = DVec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            vertices.push(Vertex {
                position: p.as_vec3().to_array(),
                normal: p.as_vec3().to_array(),
                color: [0.8, 0.8, 0.8],
                ..Vertex::default()
            });
        }
    }
    let at = |i: u32, j: u32| j * (cols + 1) + i;
    let mut indices = Vec::new();
    for j in 0..rows {
        for i in 0..cols {
            if j != 0 {
                indices.extend([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
            }
            if j != rows - 1 {
                indices.extend([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            }
        }
    }
    Mesh {
        name: "coarse-sphere".into(),
        vertices,
        indices,
        model_matrix: glam::DMat4::IDENTITY,
    }
}

/// What the vertex stage knows of one vertex, in camera space unless named:
/// the reference's varyings, before any lighting.
pub type VertexGeometry = Varyings;

/// Barycentric weights as a varying: one-hot at the corners of an unshared triangle.
#[derive(Debug, Clone, Copy)]
struct Bary(DVec3);

impl Varying for Bary {
    fn weighted(a: &Self, b: &Self, c: &Self, w: [f64; 3]) -> Self {
        Bary(a.0 * w[0] + b.0 * w[1] + c.0 * w[2])
    }
}

/// A covered pixel: its index, the triangle and the weights of its corners.
#[derive(Debug, Clone, Copy)]
pub struct Covered {
    pub pixel: usize,
    pub corners: [u32; 3],
    pub weights: DVec3,
}

/// The f64 geometry of one view.
#[derive(Debug, Clone)]
pub struct Geometry {
    pub width: u32,
    pub height: u32,
    /// Camera-space light position.
    pub light: DVec3,
    /// The framework's `light_direction` in camera space (a unit vector).
    pub light_direction: DVec3,
    pub vertices: Vec<VertexGeometry>,
    /// Per pixel, the triangle drawn there (an index into the mesh's triangles).
    pub triangles: Vec<Option<u32>>,
    pub covered: Vec<Covered>,
    /// Per pixel, whether it is next to a change of coverage or an occluding
    /// contour, where the GPU and the reference may disagree on which triangle
    /// (or none) the pixel samples: not compared. It depends on the view alone,
    /// so it is worked out once with the geometry.
    pub band: Vec<bool>,
}

impl Geometry {
    /// The vertex stage of every vertex and the reference raster of the view.
    pub fn of(view: &View, problem: Problem) -> Geometry {
        let frame = view.frame();
        let consts = FrameConsts::of(&frame);
        let uv_torus = problem == Problem::Uv;
        let vertices: Vec<ClipVertex<VertexGeometry>> = view
            .mesh
            .vertices
            .par_iter()
            .map(|v| {
                // The uv-torus carries no colour: the object colour is the
                // student's constant, which the fitted weights absorb.
                let color = if uv_torus {
                    DVec3::ONE
                } else {
                    DVec3::from_array(v.color.map(f64::from))
                };
                consts.vertex(v, uv_torus, color)
            })
            .collect();
        let indices = &view.mesh.indices;
        let corners = [DVec3::X, DVec3::Y, DVec3::Z];
        let unshared: Vec<ClipVertex<Bary>> = indices
            .iter()
            .enumerate()
            .map(|(k, &i)| ClipVertex {
                clip: vertices[i as usize].clip,
                varyings: Bary(corners[k % 3]),
            })
            .collect();
        let order: Vec<u32> = (0..unshared.len() as u32).collect();
        let (w, h) = view.size;
        let fragments = rasterize(w, h, &unshared, &order);
        let covered = fragments
            .iter()
            .enumerate()
            .filter_map(|(pixel, f)| {
                let f = f.as_ref()?;
                let t = f.triangle as usize;
                Some(Covered {
                    pixel,
                    corners: [indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]],
                    weights: f.varyings.0,
                })
            })
            .collect();
        let mut g = Geometry {
            width: w,
            height: h,
            light: consts.light,
            light_direction: frame
                .view()
                .transform_vector3(frame.light_direction())
                .normalize_or(DVec3::Z),
            vertices: vertices.into_iter().map(|v| v.varyings).collect(),
            triangles: fragments.iter().map(|f| f.map(|f| f.triangle)).collect(),
            covered,
            band: Vec::new(),
        };
        g.band = edge_band(&g, indices, view.camera.fov_y_deg);
        g
    }

    /// The interpolated vertex quantities at a covered pixel.
    pub fn at(&self, c: &Covered) -> VertexGeometry {
        let v = c.corners.map(|i| &self.vertices[i as usize]);
        let w = c.weights;
        VertexGeometry::weighted(v[0], v[1], v[2], [w.x, w.y, w.z])
    }

    /// The three corners' vertex quantities.
    pub fn corners(&self, c: &Covered) -> [&VertexGeometry; 3] {
        c.corners.map(|i| &self.vertices[i as usize])
    }
}

/// Pixels not to compare: next to a coverage change or an occluding contour.
fn edge_band(g: &Geometry, corners: &[u32], fov_y_deg: f64) -> Vec<bool> {
    let (w, h) = (g.width as i64, g.height as i64);
    // Triangles smaller than a pixel (the uv-torus at grading size) put
    // neighbouring pixels on triangles that share no corner although the surface
    // is continuous: two pixels are on one surface when their camera-space
    // points are within a few pixel footprints of each other.
    let footprint = 2.0 * (fov_y_deg.to_radians() / 2.0).tan() / h as f64;
    let mut position = vec![None; (w * h) as usize];
    for c in &g.covered {
        position[c.pixel] = Some(g.at(c).position);
    }
    let near = |a: usize, b: usize| match (position[a], position[b]) {
        (Some(p), Some(q)) => p.distance(q) < 4.0 * footprint * p.z.abs().max(q.z.abs()),
        _ => false,
    };
    let tri = |x: i64, y: i64| g.triangles[(y * w + x) as usize];
    let shares = |a: u32, b: u32| {
        let (a, b) = (
            &corners[3 * a as usize..3 * a as usize + 3],
            &corners[3 * b as usize..3 * b as usize + 3],
        );
        a.iter().any(|v| b.contains(v))
    };
    let mut band = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let here = tri(x, y);
            let edge = [
                (-1, 0),
                (1, 0),
                (0, -1),
                (0, 1),
                (-1, -1),
                (1, 1),
                (-1, 1),
                (1, -1),
            ]
            .iter()
            .any(|(dx, dy)| {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    return here.is_some();
                }
                match (here, tri(nx, ny)) {
                    (None, None) => false,
                    (Some(a), Some(b)) => {
                        a != b
                            && !shares(a, b)
                            && !near((y * w + x) as usize, (ny * w + nx) as usize)
                    }
                    _ => true,
                }
            });
            band[(y * w + x) as usize] = edge;
        }
    }
    band
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_problem_has_a_default_and_a_moved_view() {
        for p in Problem::ALL {
            let names: Vec<_> = views_for(p, (32, 32)).iter().map(|v| v.name).collect();
            assert_eq!(names.first(), Some(&"default"), "{p}");
            assert!(names.contains(&"moved"), "{p}");
            let highlight = matches!(
                p,
                Problem::PhongB | Problem::BlinnPhong | Problem::Aniso | Problem::CookTorrance
            );
            assert_eq!(names.contains(&"grazing"), highlight, "{p}");
        }
    }

    #[test]
    fn the_coarse_sphere_is_closed_with_unit_normals_and_covers_the_middle() {
        let view = View {
            name: "coarse",
            mesh: coarse_sphere(),
            normal_map: None,
            camera: camera(0.0, 0.0, 3.0),
            light: light(0.0, 0.0, 4.0),
            size: (33, 33),
        };
        let g = Geometry::of(&view, Problem::PhongB);
        assert!(g.triangles[16 * 33 + 16].is_some());
        assert!(g.triangles[0].is_none());
        for c in &g.covered {
            let w = c.weights;
            assert!((w.x + w.y + w.z - 1.0).abs() < 1e-9);
            assert!(w.min_element() > -1e-9);
        }
        for v in &g.vertices {
            assert!((v.normal.length() - 1.0).abs() < 1e-6);
        }
    }
}
