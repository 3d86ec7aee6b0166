//! Smooth vertex normals for meshes whose file has none.
//!
//! In: positions and triangle indices. Out: one unit normal per vertex, the
//! area-weighted sum of the normals of the triangles around the vertex's position,
//! plus how many vertices had no area around them. Vertices at the same position
//! share one normal even when the OBJ loader split them (a texture seam must not
//! show up as a crease in the lighting).

use glam::DVec3;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Hashes position bit patterns. SipHash's defence against chosen keys buys nothing
/// for a model file and was most of the time on million-vertex models.
#[derive(Default)]
struct PositionHasher(u64);

impl Hasher for PositionHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.0 = (self.0.rotate_left(23) ^ u64::from_le_bytes(word))
                .wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }

    /// murmur3's finaliser: coordinates such as 1.0 or 0.5 have all-zero low bits,
    /// and the table picks buckets by the low bits of the hash.
    fn finish(&self) -> u64 {
        let mut x = self.0;
        x ^= x >> 33;
        x = x.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        x ^= x >> 33;
        x = x.wrapping_mul(0xC4CE_B9FE_1A85_EC53);
        x ^ (x >> 33)
    }
}

/// Area-weighted smooth normals, and the number of vertices whose triangles all have
/// zero area; those get the direction from the bounding-box centre (or +Y when they
/// sit at the centre), so no normal is ever zero or NaN.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> (Vec<[f32; 3]>, usize) {
    // One accumulator per distinct position: bit patterns, so -0.0 and 0.0 differ,
    // which only ever splits a position in two, never merges distinct ones.
    let mut slot_of: HashMap<[u32; 3], usize, BuildHasherDefault<PositionHasher>> =
        HashMap::with_capacity_and_hasher(positions.len(), Default::default());
    let slots: Vec<usize> = positions
        .iter()
        .map(|p| {
            let key = p.map(f32::to_bits);
            let next = slot_of.len();
            *slot_of.entry(key).or_insert(next)
        })
        .collect();
    let mut sums = vec![DVec3::ZERO; slot_of.len()];
    let at = |i: u32| {
        let p = positions[i as usize];
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    for tri in indices.chunks_exact(3) {
        let (a, b, c) = (at(tri[0]), at(tri[1]), at(tri[2]));
        // The cross product's length is twice the triangle's area: that is the weight.
        let n = (b - a).cross(c - a);
        for &i in tri {
            sums[slots[i as usize]] += n;
        }
    }

    let (lo, hi) = positions.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| {
            let p = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            (lo.min(p), hi.max(p))
        },
    );
    let centre = (lo + hi) * 0.5;
    let mut degenerate = 0;
    let normals = positions
        .iter()
        .zip(&slots)
        .map(|(p, &slot)| {
            let n = sums[slot].normalize_or_zero();
            let n = if n == DVec3::ZERO {
                degenerate += 1;
                let away = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) - centre;
                away.try_normalize().unwrap_or(DVec3::Y)
            } else {
                n
            };
            [n.x as f32, n.y as f32, n.z as f32]
        })
        .collect();
    (normals, degenerate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_quad_gets_its_face_normal() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let (n, degenerate) = smooth_normals(&p, &[0, 1, 2, 0, 2, 3]);
        assert_eq!(degenerate, 0);
        for v in n {
            assert_eq!(v, [0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn larger_triangles_weigh_more() {
        // A shared edge along x; a big triangle facing +z and a small one facing +y.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, 0.0, -0.1],
        ];
        let (n, _) = smooth_normals(&p, &[0, 1, 2, 0, 1, 3]);
        let shared = DVec3::new(n[0][0] as f64, n[0][1] as f64, n[0][2] as f64);
        assert!(shared.z > 0.99, "{shared}");
        assert!(shared.y > 0.0, "{shared}");
        assert!((shared.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn split_vertices_at_one_position_share_a_normal() {
        // Two triangles folded along the y axis, each with its own copy of the
        // shared edge's vertices (as a texture seam would leave them).
        let p = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 1.0],
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
        ];
        let (n, _) = smooth_normals(&p, &[0, 1, 2, 3, 4, 5]);
        assert_eq!(n[0], n[3]);
        assert_eq!(n[1], n[5]);
        assert!(n[0][2] > 0.99, "{:?}", n[0]);
    }

    #[test]
    fn zero_area_triangles_leave_no_zero_normal() {
        let p = [[2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [4.0, 0.0, 0.0]];
        let (n, degenerate) = smooth_normals(&p, &[0, 1, 2]);
        assert_eq!(degenerate, 3);
        assert_eq!(n[0], [-1.0, 0.0, 0.0]);
        assert_eq!(n[1], [0.0, 1.0, 0.0]);
        assert_eq!(n[2], [1.0, 0.0, 0.0]);
    }
}
