//! The values of the framework uniforms for one frame, computed on demand.
//!
//! In: the model's Model matrix, the camera, the light, the viewport and the time.
//! Out: the value of any framework uniform by name, as f64 scalars in GLSL's
//! column-major order. Nothing is computed until a name is asked for, so a shader
//! that reads no inverse matrix causes no inversion.

use crate::camera::{Light, OrbitCamera};
use crate::interface::framework_uniform;
use glam::{DMat3, DMat4, DVec3};

/// Everything a frame's framework uniforms are derived from.
#[derive(Debug, Clone, Copy)]
pub struct FrameInputs {
    pub model: DMat4,
    pub camera: OrbitCamera,
    pub light: Light,
    pub viewport: (u32, u32),
    pub time: f64,
}

impl FrameInputs {
    /// A still frame (time 0): what a scene or a grading view is drawn at.
    pub fn still(model: DMat4, camera: OrbitCamera, light: Light, viewport: (u32, u32)) -> Self {
        FrameInputs {
            model,
            camera,
            light,
            viewport,
            time: 0.0,
        }
    }

    pub fn view(&self) -> DMat4 {
        self.camera.view()
    }

    pub fn projection(&self) -> DMat4 {
        let (w, h) = self.viewport;
        self.camera.projection(w.max(1) as f64 / h.max(1) as f64)
    }

    pub fn model_view(&self) -> DMat4 {
        self.view() * self.model
    }

    pub fn model_view_projection(&self) -> DMat4 {
        self.projection() * self.model_view()
    }

    /// Inverse transpose of ModelView's upper 3x3: takes object-space normals to
    /// camera space.
    pub fn normal_matrix(&self) -> DMat3 {
        DMat3::from_mat4(self.model_view()).inverse().transpose()
    }

    /// Unit vector from the model's centre (world origin after the Model matrix)
    /// toward the light.
    pub fn light_direction(&self) -> DVec3 {
        let centre = self.model.transform_point3(DVec3::ZERO);
        (self.light.position() - centre).normalize_or(DVec3::Y)
    }

    /// The value of the framework uniform `name`, or `None` when the name is not a
    /// framework uniform.
    pub fn value(&self, name: &str) -> Option<Vec<f64>> {
        framework_uniform(name)?;
        let m4 = |m: DMat4| m.to_cols_array().to_vec();
        Some(match name {
            "Model" => m4(self.model),
            "View" => m4(self.view()),
            "Projection" => m4(self.projection()),
            "ModelView" => m4(self.model_view()),
            "ModelViewProjection" => m4(self.model_view_projection()),
            "ModelInverse" => m4(self.model.inverse()),
            "ViewInverse" => m4(self.view().inverse()),
            "ProjectionInverse" => m4(self.projection().inverse()),
            "ModelViewInverse" => m4(self.model_view().inverse()),
            "ModelViewProjectionInverse" => m4(self.model_view_projection().inverse()),
            "NormalMatrix" => self.normal_matrix().to_cols_array().to_vec(),
            "light_position" => self.light.position.to_vec(),
            "light_direction" => self.light_direction().to_array().to_vec(),
            "camera_position" => self.camera.position().to_array().to_vec(),
            "time" => vec![self.time],
            "viewport_size" => vec![self.viewport.0 as f64, self.viewport.1 as f64],
            _ => unreachable!("framework_uniform accepted {name} but value() lacks it"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::FRAMEWORK_UNIFORMS;

    fn inputs() -> FrameInputs {
        FrameInputs {
            model: DMat4::from_scale(DVec3::splat(0.5)),
            camera: OrbitCamera::default(),
            light: Light::default(),
            viewport: (640, 480),
            time: 1.5,
        }
    }

    #[test]
    fn every_framework_uniform_has_a_value_of_its_size() {
        let f = inputs();
        for u in &FRAMEWORK_UNIFORMS {
            let v = f.value(u.name).expect(u.name);
            assert_eq!(v.len(), u.ty.components(), "{}", u.name);
            assert!(v.iter().all(|x| x.is_finite()), "{}", u.name);
        }
    }

    #[test]
    fn inverses_are_inverses() {
        let f = inputs();
        let mv = DMat4::from_cols_slice(&f.value("ModelView").unwrap());
        let mvi = DMat4::from_cols_slice(&f.value("ModelViewInverse").unwrap());
        assert!((mv * mvi).abs_diff_eq(DMat4::IDENTITY, 1e-12));
    }

    #[test]
    fn normal_matrix_keeps_normals_perpendicular_under_non_uniform_scale() {
        let mut f = inputs();
        f.model = DMat4::from_scale(DVec3::new(1.0, 3.0, 0.5));
        let tangent = DVec3::new(1.0, -1.0, 0.0);
        let normal = DVec3::new(1.0, 1.0, 0.0);
        let t_cam = f.model_view().transform_vector3(tangent);
        let n_cam = f.normal_matrix() * normal;
        assert!(t_cam.dot(n_cam).abs() < 1e-12);
    }

    #[test]
    fn unknown_names_have_no_value() {
        assert!(inputs().value("shininess").is_none());
    }
}
