//! Measurements on rendered pictures, for the problem tests: which pixels the
//! object covers, the shape of a bright region, distinct values, and where a
//! pixel's ray meets the analytic surface (sphere, torus) that a mesh
//! approximates. Pure functions, tested here on synthetic pictures.

use glam::{DMat4, DVec2, DVec3, DVec4};
use std::collections::HashSet;

/// A float RGBA picture, row 0 at the top.
pub struct Picture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<f32>,
}

impl Picture {
    pub fn rgb(&self, x: u32, y: u32) -> [f32; 3] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }

    /// Every pixel as (x, y, rgb), row by row.
    pub fn pixels(&self) -> impl Iterator<Item = (u32, u32, [f32; 3])> + '_ {
        (0..self.height).flat_map(move |y| (0..self.width).map(move |x| (x, y, self.rgb(x, y))))
    }

    /// A mask of the pixels that `keep` accepts.
    pub fn mask(&self, keep: impl Fn([f32; 3]) -> bool) -> Vec<bool> {
        self.pixels().map(|(_, _, c)| keep(c)).collect()
    }

    /// The pixels the object covers: every one that is not exactly the clear
    /// colour (a shader hitting it bit for bit is not a concern at these values).
    pub fn covered(&self, background: [f32; 3]) -> Vec<bool> {
        self.mask(|c| c != background)
    }

    /// The largest component of any pixel inside `mask`.
    pub fn peak(&self, mask: &[bool]) -> f32 {
        self.pixels()
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|((_, _, c), _)| c[0].max(c[1]).max(c[2]))
            .fold(0.0, f32::max)
    }

    /// The sum of each channel inside `mask`.
    pub fn energy(&self, mask: &[bool]) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for ((_, _, c), _) in self.pixels().zip(mask).filter(|(_, m)| **m) {
            for k in 0..3 {
                sum[k] += c[k] as f64;
            }
        }
        sum
    }

    /// The distinct colours inside `mask`, bit for bit.
    pub fn distinct(&self, mask: &[bool]) -> HashSet<[u32; 3]> {
        self.pixels()
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|((_, _, c), _)| c.map(f32::to_bits))
            .collect()
    }
}

/// The shape of a set of pixels: size, bounding box and spread along its
/// principal axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    pub count: usize,
    /// Bounding-box width and height in pixels.
    pub width: u32,
    pub height: u32,
    /// Standard deviation of the pixel positions along the widest direction and
    /// across it.
    pub major: f64,
    pub minor: f64,
    /// Unit vector of the widest direction, in image (x right, y down) axes.
    pub major_axis: DVec2,
}

pub fn region(mask: &[bool], width: u32) -> Region {
    let points: Vec<DVec2> = mask
        .iter()
        .enumerate()
        .filter(|(_, m)| **m)
        .map(|(i, _)| DVec2::new((i % width as usize) as f64, (i / width as usize) as f64))
        .collect();
    if points.is_empty() {
        return Region {
            count: 0,
            width: 0,
            height: 0,
            major: 0.0,
            minor: 0.0,
            major_axis: DVec2::X,
        };
    }
    let n = points.len() as f64;
    let mean = points.iter().copied().sum::<DVec2>() / n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in &points {
        let d = *p - mean;
        sxx += d.x * d.x / n;
        syy += d.y * d.y / n;
        sxy += d.x * d.y / n;
    }
    // Eigenvalues of the 2x2 covariance matrix.
    let half_trace = (sxx + syy) / 2.0;
    let root = (((sxx - syy) / 2.0).powi(2) + sxy * sxy).sqrt();
    let (l1, l2) = (half_trace + root, (half_trace - root).max(0.0));
    let axis = if sxy.abs() > 1e-12 {
        DVec2::new(l1 - syy, sxy).normalize()
    } else if sxx >= syy {
        DVec2::X
    } else {
        DVec2::Y
    };
    let lo = points.iter().copied().reduce(DVec2::min).unwrap();
    let hi = points.iter().copied().reduce(DVec2::max).unwrap();
    Region {
        count: points.len(),
        width: (hi.x - lo.x) as u32 + 1,
        height: (hi.y - lo.y) as u32 + 1,
        major: l1.sqrt(),
        minor: l2.sqrt(),
        major_axis: axis,
    }
}

/// Pixels of `mask` with a neighbour (8-connected) outside it, or on the border.
pub fn boundary(mask: &[bool], width: u32) -> Vec<bool> {
    let w = width as i64;
    let h = mask.len() as i64 / w;
    (0..mask.len() as i64)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let inside = |dx: i64, dy: i64| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0 && ny >= 0 && nx < w && ny < h && mask[(ny * w + nx) as usize]
            };
            mask[i as usize] && (-1..=1).any(|dy| (-1..=1).any(|dx| !inside(dx, dy)))
        })
        .collect()
}

/// The world-space ray (origin, unit direction) through the centre of pixel
/// (x, y) for OpenGL-style matrices, y = 0 at the top of the picture.
pub fn pixel_ray(
    view_projection: DMat4,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
) -> (DVec3, DVec3) {
    let inverse = view_projection.inverse();
    let ndc_x = 2.0 * (x as f64 + 0.5) / width as f64 - 1.0;
    let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / height as f64;
    let unproject = |z: f64| {
        let p = inverse * DVec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let (near, far) = (unproject(-1.0), unproject(1.0));
    (near, (far - near).normalize())
}

/// The nearest intersection of a ray with the sphere around the origin.
pub fn hit_sphere(origin: DVec3, dir: DVec3, radius: f64) -> Option<DVec3> {
    let b = origin.dot(dir);
    let c = origin.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then(|| origin + dir * t)
}

/// The nearest intersection of a ray with the torus around the Z axis (ring
/// radius `ring`, tube radius `tube`), by sphere tracing its distance field.
pub fn hit_torus(origin: DVec3, dir: DVec3, ring: f64, tube: f64) -> Option<DVec3> {
    let distance = |p: DVec3| DVec2::new(p.truncate().length() - ring, p.z).length() - tube;
    // Start and stop at the bounding sphere.
    let bound = ring + tube;
    let b = origin.dot(dir);
    let disc = b * b - (origin.length_squared() - bound * bound);
    if disc < 0.0 {
        return None;
    }
    let (mut t, t_exit) = ((-b - disc.sqrt()).max(0.0), -b + disc.sqrt());
    for _ in 0..2000 {
        let d = distance(origin + dir * t);
        if d < 1e-9 {
            return Some(origin + dir * t);
        }
        t += d;
        if t > t_exit {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(width: u32, height: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Picture {
        let mut rgba = Vec::new();
        for y in 0..height {
            for x in 0..width {
                let c = f(x, y);
                rgba.extend([c[0], c[1], c[2], 1.0]);
            }
        }
        Picture {
            width,
            height,
            rgba,
        }
    }

    #[test]
    fn an_ellipse_has_its_axes_ratio_and_direction() {
        // Semi-axes 30 (along y) and 10 (along x).
        let p = picture(100, 100, |x, y| {
            let (dx, dy) = (x as f64 - 50.0, y as f64 - 50.0);
            let inside = (dx / 10.0).powi(2) + (dy / 30.0).powi(2) <= 1.0;
            if inside {
                [1.0; 3]
            } else {
                [0.0; 3]
            }
        });
        let r = region(&p.covered([0.0; 3]), 100);
        assert!((r.major / r.minor - 3.0).abs() < 0.1, "{r:?}");
        assert!(r.major_axis.y.abs() > 0.99, "{r:?}");
        assert_eq!((r.width, r.height), (21, 61));
    }

    #[test]
    fn peak_energy_and_distinct_values_look_only_inside_the_mask() {
        let p = picture(4, 1, |x, _| [x as f32, 0.5, 0.0]);
        let mask = [true, true, false, false];
        assert_eq!(p.peak(&mask), 1.0);
        assert_eq!(p.energy(&mask), [1.0, 1.0, 0.0]);
        assert_eq!(p.distinct(&mask).len(), 2);
    }

    #[test]
    fn boundary_pixels_are_those_touching_the_outside() {
        let mask: Vec<bool> = (0..25)
            .map(|i| (1..4).contains(&(i % 5)) && (1..4).contains(&(i / 5)))
            .collect();
        let b = boundary(&mask, 5);
        assert_eq!(b.iter().filter(|x| **x).count(), 8);
        assert!(!b[12]);
    }

    #[test]
    fn the_centre_ray_goes_through_the_origin() {
        let view = DMat4::look_at_rh(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO, DVec3::Y);
        let proj = DMat4::perspective_rh_gl(45f64.to_radians(), 1.0, 0.5, 10.0);
        // Pixel centres of an odd-sized picture: the middle one is on the axis.
        let (o, d) = pixel_ray(proj * view, 101, 101, 50, 50);
        assert!(o.cross(d).length() < 1e-9 && d.z < 0.0);
        let hit = hit_sphere(o, d, 1.0).unwrap();
        assert!((hit - DVec3::Z).length() < 1e-9);
        // The top row looks up: y = 0 is the top of the picture.
        let (_, up) = pixel_ray(proj * view, 101, 101, 50, 0);
        assert!(up.y > 0.0);
    }

    #[test]
    fn the_torus_is_hit_on_its_tube_and_missed_in_its_hole() {
        let down = DVec3::NEG_Z;
        let hit = hit_torus(DVec3::new(1.0, 0.0, 5.0), down, 1.0, 0.25).unwrap();
        assert!((hit - DVec3::new(1.0, 0.0, 0.25)).length() < 1e-6);
        assert!(hit_torus(DVec3::new(0.0, 0.0, 5.0), down, 1.0, 0.25).is_none());
        assert!(hit_torus(DVec3::new(0.5, 0.0, 5.0), down, 1.0, 0.25).is_none());
        assert!(hit_torus(DVec3::new(1.3, 0.0, 5.0), down, 1.0, 0.25).is_none());
    }
}
