//! The camera and light of a scene, and the OpenGL-style matrices built from them.
//!
//! Everything here is f64: the GPU runner rounds to f32 at upload time, the f64
//! reference renderer uses the values as they are, so both see the same scene.
//! Conventions (docs/shader-interface.md): right-handed world, +Y up, camera space
//! looks down -Z, the projection maps camera space to OpenGL clip space (z in
//! [-w, w]); the runner maps that to Vulkan's depth range and y direction.

use glam::{DMat4, DVec3};
use serde::{Deserialize, Serialize};

/// An orbit camera looking at the world origin (where every model is centred).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrbitCamera {
    /// Degrees around +Y, measured from +Z toward +X.
    pub azimuth_deg: f64,
    /// Degrees above the XZ plane.
    pub elevation_deg: f64,
    /// Distance from the origin, in world units (models fit the unit sphere).
    pub distance: f64,
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov_y_deg: f64,
}

fn default_fov() -> f64 {
    45.0
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 20.0,
            distance: 3.0,
            fov_y_deg: default_fov(),
        }
    }
}

impl OrbitCamera {
    /// The camera's position in world space.
    pub fn position(&self) -> DVec3 {
        let az = self.azimuth_deg.to_radians();
        let el = self.elevation_deg.to_radians();
        DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos()) * self.distance
    }

    /// World -> camera space. Near the poles the up vector switches to +Z so the
    /// basis never degenerates.
    pub fn view(&self) -> DMat4 {
        let eye = self.position();
        let up = if self.elevation_deg.abs() > 89.9 {
            DVec3::Z * -self.elevation_deg.signum()
        } else {
            DVec3::Y
        };
        DMat4::look_at_rh(eye, DVec3::ZERO, up)
    }

    /// The near and far planes: proportional to the distance so that a camera very
    /// near or very far keeps the same depth precision around the unit-sphere model.
    pub fn clip_planes(&self) -> (f64, f64) {
        let near = (self.distance - 1.5).max(self.distance * 0.01);
        let far = self.distance + 1.5;
        (near, far)
    }

    /// Camera -> OpenGL clip space for the given width / height.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let (near, far) = self.clip_planes();
        DMat4::perspective_rh_gl(self.fov_y_deg.to_radians(), aspect, near, far)
    }
}

/// A point light in world space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Light {
    pub position: [f64; 3],
}

impl Default for Light {
    fn default() -> Self {
        Light {
            position: [3.0, 4.0, 5.0],
        }
    }
}

impl Light {
    pub fn position(&self) -> DVec3 {
        DVec3::from_array(self.position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_camera_looks_at_origin_down_minus_z() {
        let cam = OrbitCamera::default();
        let origin_in_camera = cam.view().transform_point3(DVec3::ZERO);
        assert!(origin_in_camera.x.abs() < 1e-12 && origin_in_camera.y.abs() < 1e-12);
        assert!((origin_in_camera.z + cam.distance).abs() < 1e-12);
    }

    #[test]
    fn azimuth_90_puts_camera_on_plus_x() {
        let cam = OrbitCamera {
            azimuth_deg: 90.0,
            elevation_deg: 0.0,
            ..OrbitCamera::default()
        };
        let p = cam.position();
        assert!((p.x - cam.distance).abs() < 1e-12 && p.y.abs() < 1e-12 && p.z.abs() < 1e-9);
    }

    #[test]
    fn unit_sphere_lies_between_the_clip_planes() {
        for distance in [1.6, 3.0, 50.0, 1e4] {
            let cam = OrbitCamera {
                distance,
                ..OrbitCamera::default()
            };
            let (near, far) = cam.clip_planes();
            assert!(near > 0.0 && near <= distance - 1.0 && far >= distance + 1.0);
        }
    }

    #[test]
    fn camera_at_the_pole_has_a_valid_view() {
        let cam = OrbitCamera {
            elevation_deg: 90.0,
            ..OrbitCamera::default()
        };
        assert!(cam.view().is_finite());
    }
}
