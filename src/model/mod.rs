//! Models: what the runner draws and the reference renderer rasterises.
//!
//! In: an OBJ file (through tobj) or the name of a built-in model. Out: a [`Mesh`]
//! in the fixed vertex layout of `crate::interface::VERTEX_INPUTS`, plus the Model
//! matrix that centres it and scales it to the unit sphere. Refuses: missing or
//! malformed files, meshes without faces, out-of-range indices, non-finite
//! coordinates, meshes over the size limit, each with the file and line.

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
