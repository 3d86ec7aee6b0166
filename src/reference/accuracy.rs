//! Accuracy of a render against the reference: per-pixel error, with the pixels
//! where the two may rightly disagree masked and counted apart.
//!
//! In: a [`Rendering`] of the reference, the mesh's indices and the render's
//! unclamped RGBA f32 pixels of the same size. Out: an [`Accuracy`]: the figures
//! ([`AccuracyReport`], serialisable), the per-pixel error and class, and a heat
//! map. Refuses: a render whose size differs from the reference's.
//!
//! Masked, never compared:
//! - edges: pixels next to a change of coverage, or next to a pixel drawn by a
//!   triangle that shares no vertex with theirs (an occluding contour). There a
//!   1/256-pixel difference in where an f32 vertex snaps moves the boundary; a
//!   band one pixel wide on each side holds every such flip. Duplicated seam
//!   vertices (the uv-torus and the sphere) count as such a contour too.
//! - discontinuities: fragments whose model takes a discontinuous decision within
//!   [`DISCONTINUITY_BAND`] of its threshold (toon levels, the silhouette test, the
//!   specular gates N.L > 0 and V.N > 0), where f32 rounding may pick the other side.

use super::{ReferenceError, Rendering};
use serde::Serialize;

/// Distance from a threshold (in the compared variable, a cosine or an
/// intensity) below which a fragment is masked. On lavapipe the bunny's V.N, made
/// from f32 vertices, interpolated and normalised in f32, was seen to differ from
/// the f64 value by 1.6e-4 (a silhouette pixel flipped there); 1e-3 covers that
/// with room and still masks a band about one pixel wide.
pub const DISCONTINUITY_BAND: f64 = 1e-3;

/// The targets for the reference shaders: this fraction within 1/255, none
/// beyond 4/255.
pub const TARGET_WITHIN_1: f64 = 0.995;

/// How a pixel was treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PixelClass {
    /// Background in the reference, away from any edge.
    Background,
    Compared,
    MaskedEdge,
    MaskedDiscontinuity,
}

/// The figures of one comparison. Errors are the largest channel difference per
/// pixel, unclamped, in the images' units (1.0 = full scale).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccuracyReport {
    pub compared_pixels: u64,
    /// Fraction of compared pixels within 1/255 and within 4/255.
    pub within_1_255: f64,
    pub within_4_255: f64,
    pub max_abs_error: f64,
    pub mean_abs_error: f64,
    /// Over compared pixels and channels, full scale 1.0; `None` when identical.
    pub psnr_db: Option<f64>,
    /// All masked pixels, then by reason.
    pub masked_pixels: u64,
    pub masked_edge_pixels: u64,
    pub masked_discontinuity_pixels: u64,
    /// Compared pixels where the render is NaN or infinite (counted as errors).
    pub non_finite_pixels: u64,
    /// Where the largest error is, (x, y) with y = 0 at the top.
    pub worst_pixel: Option<(u32, u32)>,
    /// At least [`TARGET_WITHIN_1`] within 1/255, none beyond 4/255, no NaN.
    pub meets_targets: bool,
}

/// A comparison: the figures, each pixel's class and error.
#[derive(Debug, Clone)]
pub struct Accuracy {
    pub width: u32,
    pub height: u32,
    pub report: AccuracyReport,
    pub classes: Vec<PixelClass>,
    /// Largest channel difference; 0 where not compared, infinite where the
    /// render is not finite.
    pub errors: Vec<f64>,
}

/// Compares a render (`rgba`: width * height * 4 floats, row 0 at the top) with
/// the reference rendering of the same scene, whose mesh had `indices`.
pub fn measure(
    reference: &Rendering,
    indices: &[u32],
    width: u32,
    height: u32,
    rgba: &[f32],
) -> Result<Accuracy, ReferenceError> {
    let img = &reference.image;
    if (width, height) != (img.width, img.height) || rgba.len() != img.rgb.len() * 4 {
        return Err(ReferenceError::SizeMismatch {
            reference: (img.width, img.height),
            render: (width, height),
        });
    }
    let (w, h) = (width as usize, height as usize);
    let edges = edge_band(reference, indices, w, h);
    let mut classes = Vec::with_capacity(w * h);
    let mut errors = vec![0.0; w * h];
    let (mut compared, mut within1, mut within4, mut non_finite) = (0u64, 0u64, 0u64, 0u64);
    let (mut sum, mut sum_sq, mut max, mut worst) = (0.0, 0.0, 0.0f64, None);
    for i in 0..w * h {
        let class = if edges[i] {
            PixelClass::MaskedEdge
        } else if !img.covered[i] {
            PixelClass::Background
        } else if reference.margins[i] < DISCONTINUITY_BAND {
            PixelClass::MaskedDiscontinuity
        } else {
            PixelClass::Compared
        };
        classes.push(class);
        if class != PixelClass::Compared {
            continue;
        }
        compared += 1;
        let r = img.rgb[i].to_array();
        let g = &rgba[i * 4..i * 4 + 3];
        if g.iter().any(|x| !x.is_finite()) {
            non_finite += 1;
            errors[i] = f64::INFINITY;
            continue;
        }
        let diffs = [0, 1, 2].map(|c| (g[c] as f64 - r[c]).abs());
        let e = diffs.iter().copied().fold(0.0, f64::max);
        // Judged in 1/255 of the value where it is above white: f32 keeps
        // about seven digits, so a channel of 40 is right to about 4e-6 *
        // 40, not to 1/255 of 1 (a highlight far past white is clamped
        // before anyone sees it anyway).
        let judged = [0, 1, 2]
            .map(|c| diffs[c] / r[c].abs().max(1.0))
            .iter()
            .copied()
            .fold(0.0, f64::max);
        errors[i] = judged;
        sum += e;
        sum_sq += diffs.iter().map(|d| d * d).sum::<f64>();
        if judged <= 1.0 / 255.0 {
            within1 += 1;
        }
        if judged <= 4.0 / 255.0 {
            within4 += 1;
        }
        if e > max || worst.is_none() {
            max = max.max(e);
            worst = Some(((i % w) as u32, (i / w) as u32));
        }
    }
    let finite = (compared - non_finite).max(1) as f64;
    let frac = |n: u64| {
        if compared == 0 {
            1.0
        } else {
            n as f64 / compared as f64
        }
    };
    let mse = sum_sq / (3.0 * finite);
    let masked_edge = classes
        .iter()
        .filter(|c| **c == PixelClass::MaskedEdge)
        .count() as u64;
    let masked_disc = classes
        .iter()
        .filter(|c| **c == PixelClass::MaskedDiscontinuity)
        .count() as u64;
    let report = AccuracyReport {
        compared_pixels: compared,
        within_1_255: frac(within1),
        within_4_255: frac(within4),
        max_abs_error: max,
        mean_abs_error: sum / finite,
        psnr_db: (mse > 0.0).then(|| 10.0 * (1.0 / mse).log10()),
        masked_pixels: masked_edge + masked_disc,
        masked_edge_pixels: masked_edge,
        masked_discontinuity_pixels: masked_disc,
        non_finite_pixels: non_finite,
        worst_pixel: worst,
        // Nothing compared is nothing met (`--size 2x2` can mask every pixel).
        meets_targets: compared > 0
            && non_finite == 0
            && frac(within1) >= TARGET_WITHIN_1
            && within4 == compared,
    };
    Ok(Accuracy {
        width,
        height,
        report,
        classes,
        errors,
    })
}

/// Pixels within one pixel of a coverage change or an occluding contour.
fn edge_band(reference: &Rendering, indices: &[u32], w: usize, h: usize) -> Vec<bool> {
    let tri = &reference.triangles;
    let shares_vertex = |a: u32, b: u32| {
        let (a, b) = (a as usize * 3, b as usize * 3);
        a == b
            || indices[a..a + 3]
                .iter()
                .any(|v| indices[b..b + 3].contains(v))
    };
    let boundary = |i: usize, j: usize| match (tri[i], tri[j]) {
        (None, None) => false,
        (Some(a), Some(b)) => !shares_vertex(a, b),
        _ => true,
    };
    let mut seed = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            for j in [(x + 1 < w).then(|| i + 1), (y + 1 < h).then(|| i + w)]
                .into_iter()
                .flatten()
            {
                if boundary(i, j) {
                    seed[i] = true;
                    seed[j] = true;
                }
            }
        }
    }
    let mut band = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            if seed[y * w + x] {
                for yy in y.saturating_sub(1)..(y + 2).min(h) {
                    for xx in x.saturating_sub(1)..(x + 2).min(w) {
                        band[yy * w + xx] = true;
                    }
                }
            }
        }
    }
    band
}

impl Accuracy {
    /// The heat map: compared pixels on the one error scale of
    /// [`crate::heat`] (black exact, blue within 1/255, red at 4/255, yellow
    /// from 8/255, white NaN); the pixels not compared in the colours of
    /// [`NOT_COMPARED`].
    pub fn heat_map_rgb8(&self) -> Vec<u8> {
        self.classes
            .iter()
            .zip(&self.errors)
            .flat_map(|(class, &e)| match class {
                PixelClass::Background => NOT_COMPARED[0].0,
                PixelClass::MaskedEdge => NOT_COMPARED[1].0,
                PixelClass::MaskedDiscontinuity => NOT_COMPARED[2].0,
                PixelClass::Compared => crate::heat::colour(e),
            })
            .collect()
    }

    /// The heat map with its legend band as PNG where `to` says; returns
    /// the path written.
    pub fn write_heat_map(
        &self,
        to: crate::output::Destination,
    ) -> Result<std::path::PathBuf, ReferenceError> {
        let rgb = self.heat_map_rgb8();
        let (w, h, rgb) = crate::heat::with_legend(self.width, self.height, &rgb, &NOT_COMPARED)
            .map_err(ReferenceError::Legend)?;
        let picture = crate::output::Picture::rgb8(w, h, &rgb);
        Ok(crate::output::save_to(to, &picture)?)
    }
}

/// The colours of the pixels a heat map does not compare, with what the
/// legend calls them: no model there, a silhouette edge, a threshold.
pub const NOT_COMPARED: [([u8; 3], &str); 3] = [
    ([24, 24, 24], "background"),
    ([0, 128, 128], "masked edge"),
    ([150, 0, 150], "masked threshold"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Light, OrbitCamera};
    use crate::model::{Mesh, Vertex};
    use crate::reference::{render, Params, Problem, ReferenceScene};
    use glam::{DMat4, DVec3};

    /// Two separate quads, the right one in front: an occluding contour in the
    /// middle of the image.
    fn scene(problem: Problem) -> ReferenceScene {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        for (x0, x1, z) in [(-0.8, 0.2, 0.0), (0.0, 0.8, 0.3)] {
            let base = vertices.len() as u32;
            for (x, y) in [(x0, -0.6), (x1, -0.6), (x1, 0.6), (x0, 0.6)] {
                vertices.push(Vertex {
                    position: [x, y, z],
                    normal: [0.0, 0.0, 1.0],
                    color: [0.5, 0.5, 0.5],
                    ..Vertex::default()
                });
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        ReferenceScene {
            problem,
            mesh: Mesh {
                name: "quads".into(),
                vertices,
                indices,
                model_matrix: DMat4::IDENTITY,
            },
            normal_map: None,
            camera: OrbitCamera {
                elevation_deg: 0.0,
                ..OrbitCamera::default()
            },
            light: Light::default(),
            size: (48, 32),
            background: DVec3::ZERO,
            params: Params::default(),
            model_warnings: Vec::new(),
        }
    }

    fn as_rgba(r: &Rendering) -> Vec<f32> {
        r.image
            .rgb
            .iter()
            .flat_map(|c| [c.x as f32, c.y as f32, c.z as f32, 1.0])
            .collect()
    }

    #[test]
    fn identical_images_meet_the_targets_and_contours_are_masked() {
        let s = scene(Problem::PhongB);
        let r = render(&s).unwrap();
        let a = measure(&r, &s.mesh.indices, 48, 32, &as_rgba(&r)).unwrap();
        let rep = &a.report;
        assert!(rep.meets_targets);
        assert_eq!((rep.within_1_255, rep.within_4_255), (1.0, 1.0));
        assert!(rep.max_abs_error < 1e-6 && rep.psnr_db.unwrap_or(f64::INFINITY) > 100.0);
        assert!(rep.masked_edge_pixels > 0 && rep.compared_pixels > 0);
        // The occluding contour between the quads is masked, the quads' interior
        // diagonals are not.
        let row = 16 * 48;
        let contour = (0..48).filter(|&x| a.classes[row + x] == PixelClass::MaskedEdge);
        assert!(contour.count() >= 6, "both outer edges and the contour");
        let background = a
            .classes
            .iter()
            .filter(|c| **c == PixelClass::Background)
            .count() as u64;
        assert_eq!(
            rep.compared_pixels + rep.masked_pixels + background,
            48 * 32
        );
    }

    /// The pixels of `r` that a GPU picture equal to it is compared on.
    fn compared(r: &Rendering, s: &ReferenceScene) -> Vec<usize> {
        measure(r, &s.mesh.indices, 48, 32, &as_rgba(r))
            .unwrap()
            .classes
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == PixelClass::Compared)
            .map(|(i, _)| i)
            .collect()
    }

    #[test]
    fn nothing_compared_is_no_target_met() {
        // A picture with no covered pixel (a model out of view, a tiny size).
        let s = scene(Problem::PhongB);
        let mut r = render(&s).unwrap();
        r.image.covered.iter_mut().for_each(|c| *c = false);
        let a = measure(&r, &s.mesh.indices, 48, 32, &as_rgba(&r)).unwrap();
        assert_eq!(a.report.compared_pixels, 0, "{:?}", a.classes);
        assert!(!a.report.meets_targets);
    }

    #[test]
    fn errors_are_counted_against_the_thresholds() {
        let s = scene(Problem::PhongB);
        let r = render(&s).unwrap();
        let mut gpu = as_rgba(&r);
        let compared = compared(&r, &s);
        let n = compared.len() as f64;
        // One pixel off by 2/255, one by 9/255, one NaN.
        gpu[compared[0] * 4] += 2.0 / 255.0;
        gpu[compared[1] * 4 + 1] -= 9.0 / 255.0;
        gpu[compared[2] * 4 + 2] = f32::NAN;
        let a = measure(&r, &s.mesh.indices, 48, 32, &gpu).unwrap();
        let rep = &a.report;
        assert!(!rep.meets_targets);
        assert_eq!(rep.non_finite_pixels, 1);
        assert!((rep.within_1_255 - (n - 3.0) / n).abs() < 1e-12);
        assert!((rep.within_4_255 - (n - 2.0) / n).abs() < 1e-12);
        assert!((rep.max_abs_error - 9.0 / 255.0).abs() < 1e-6);
        let at = compared[1];
        assert_eq!(rep.worst_pixel, Some(((at % 48) as u32, (at / 48) as u32)));
        let heat = a.heat_map_rgb8();
        assert_eq!(
            &heat[compared[2] * 3..compared[2] * 3 + 3],
            &[255, 255, 255]
        );
        assert_eq!(heat[compared[1] * 3 + 1], 255, "beyond 8/255 is yellow");
        assert!(measure(&r, &s.mesh.indices, 47, 32, &gpu).is_err());
    }

    #[test]
    fn far_above_white_the_error_is_relative() {
        let s = scene(Problem::PhongB);
        let mut r = render(&s).unwrap();
        let compared = compared(&r, &s);
        // A channel of 40 off by 0.1 (1/400 of it, 25/255 of white) and one
        // of 0.5 off by 2/255.
        let (bright, dim) = (compared[0], compared[1]);
        r.image.rgb[bright].x = 40.0;
        r.image.rgb[dim].x = 0.5;
        let mut gpu = as_rgba(&r);
        gpu[bright * 4] = 40.1;
        gpu[dim * 4] = 0.5 + 2.0 / 255.0;
        let rep = measure(&r, &s.mesh.indices, 48, 32, &gpu).unwrap().report;
        let n = compared.len() as f64;
        // Only the dim pixel is beyond 1/255; both are within 4/255.
        assert!((rep.within_1_255 - (n - 1.0) / n).abs() < 1e-12, "{rep:?}");
        assert_eq!(rep.within_4_255, 1.0);
        // The absolute error is still what it is.
        assert!((rep.max_abs_error - 0.1).abs() < 1e-5);
    }

    #[test]
    fn toon_thresholds_are_masked_as_discontinuities() {
        // A light just above the quads puts N.L through 0.66 and 0.33.
        let mut s = scene(Problem::Toon);
        s.light.position = [0.0, 0.0, 0.5];
        // Fine enough that some pixel centres fall within the band of a threshold.
        s.size = (768, 512);
        let r = render(&s).unwrap();
        let a = measure(&r, &s.mesh.indices, 768, 512, &as_rgba(&r)).unwrap();
        assert!(a.report.masked_discontinuity_pixels > 0, "{:?}", a.report);
        assert!(a.report.masked_discontinuity_pixels < a.report.compared_pixels / 50);
        for (i, c) in a.classes.iter().enumerate() {
            if *c == PixelClass::MaskedDiscontinuity {
                assert!(r.margins[i] < DISCONTINUITY_BAND);
            }
        }
    }
}
