//! The error of a render against the exact model: over every pixel, over the
//! interior (away from silhouettes), and at silhouettes against a supersampled
//! reference.

use super::*;
use crate::reference::accuracy::{self, AccuracyReport};
use crate::reference::{ReferenceScene, Rendering};
use crate::render::RenderOutput;
use crate::scene::Scene;
use glam::DVec3;

/// Error figures over the pixels compared: the largest channel difference per
/// pixel, in full-scale units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorFigures {
    pub compared_pixels: u64,
    pub mean: f64,
    pub max: f64,
    /// Fraction of compared pixels within 1/255.
    pub within_1_255: f64,
}

impl ErrorFigures {
    fn of_report(r: &AccuracyReport) -> ErrorFigures {
        ErrorFigures {
            compared_pixels: r.compared_pixels,
            mean: r.mean_abs_error,
            max: r.max_abs_error,
            within_1_255: r.within_1_255,
        }
    }

    /// Figures from per-pixel errors (non-finite ones count as infinitely wrong).
    fn of_errors(errors: &[f64]) -> ErrorFigures {
        let n = errors.len();
        let within = errors.iter().filter(|e| **e <= 1.0 / 255.0).count();
        ErrorFigures {
            compared_pixels: n as u64,
            mean: errors.iter().sum::<f64>() / n.max(1) as f64,
            max: errors.iter().copied().fold(0.0, f64::max),
            within_1_255: if n == 0 {
                1.0
            } else {
                within as f64 / n as f64
            },
        }
    }
}

/// A scene's reference picture, to compare renders with.
pub(super) struct Exact {
    pub(super) scene: ReferenceScene,
    pub(super) rendering: Rendering,
}

impl Exact {
    pub(super) fn new(scene: &Scene) -> Result<Exact, TradeoffsError> {
        let scene = ReferenceScene::from_scene(scene)?;
        let rendering = reference::render(&scene)?;
        Ok(Exact { scene, rendering })
    }

    pub(super) fn error(&self, out: &RenderOutput) -> Result<ErrorFigures, TradeoffsError> {
        let a = accuracy::measure(
            &self.rendering,
            &self.scene.mesh.indices,
            out.width,
            out.height,
            &out.rgba,
        )?;
        Ok(ErrorFigures::of_report(&a.report))
    }
}

impl Exact {
    /// The error on every pixel whose 3 x 3 neighbourhood the reference covers,
    /// away from its discontinuities. Unlike `accuracy::measure` this does not
    /// mask the seams between triangles that share no vertex: on a reference
    /// finer than the pixels every pixel would be such a seam. A coarser mesh's
    /// silhouette inside the reference's is error.
    pub(super) fn interior_error(&self, out: &RenderOutput) -> ErrorFigures {
        let img = &self.rendering.image;
        let (w, h) = (img.width as usize, img.height as usize);
        let inside = |x: usize, y: usize| {
            (y.saturating_sub(1)..(y + 2).min(h))
                .all(|yy| (x.saturating_sub(1)..(x + 2).min(w)).all(|xx| img.covered[yy * w + xx]))
        };
        let mut errors = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if !inside(x, y) || self.rendering.margins[i] < accuracy::DISCONTINUITY_BAND {
                    continue;
                }
                let px = out.pixel(x as u32, y as u32);
                errors.push(channel_error(&px, img.rgb[i]));
            }
        }
        ErrorFigures::of_errors(&errors)
    }
}

/// The largest channel difference; infinite where the render is not finite.
fn channel_error(px: &[f32; 4], reference: DVec3) -> f64 {
    let r = reference.to_array();
    (0..3)
        .map(|c| {
            let d = (px[c] as f64 - r[c]).abs();
            if d.is_finite() {
                d
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// The reference drawn at `factor` times the size and box-filtered down.
pub(super) struct Supersampled {
    width: u32,
    rgb: Vec<DVec3>,
    /// Fraction of the samples covered by the model.
    coverage: Vec<f64>,
}

pub(super) fn supersampled(
    base: &ReferenceScene,
    factor: u32,
) -> Result<Supersampled, TradeoffsError> {
    let (w, h) = base.size;
    let mut big = base.clone();
    big.size = (w * factor, h * factor);
    let r = reference::render(&big)?;
    let (bw, f) = ((w * factor) as usize, factor as usize);
    let per_pixel = (f * f) as f64;
    let mut rgb = Vec::with_capacity((w * h) as usize);
    let mut coverage = Vec::with_capacity((w * h) as usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let (mut sum, mut covered) = (DVec3::ZERO, 0usize);
            for sy in y * f..(y + 1) * f {
                for sx in x * f..(x + 1) * f {
                    let i = sy * bw + sx;
                    sum += r.image.rgb[i];
                    covered += usize::from(r.image.covered[i]);
                }
            }
            rgb.push(sum / per_pixel);
            coverage.push(covered as f64 / per_pixel);
        }
    }
    Ok(Supersampled {
        width: w,
        rgb,
        coverage,
    })
}

impl Supersampled {
    /// The error of `out` on the pixels that the model covers only partly.
    pub(super) fn silhouette_error(&self, out: &RenderOutput) -> ErrorFigures {
        let errors: Vec<f64> = self
            .coverage
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0.0 && **c < 1.0)
            .map(|(i, _)| {
                let px = out.pixel(i as u32 % self.width, i as u32 / self.width);
                channel_error(&px, self.rgb[i])
            })
            .collect();
        ErrorFigures::of_errors(&errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_figures_count_pixels_within_one_step() {
        let e = ErrorFigures::of_errors(&[0.0, 0.5 / 255.0, 2.0 / 255.0, 0.1]);
        assert_eq!(e.compared_pixels, 4);
        assert_eq!(e.within_1_255, 0.5);
        assert_eq!(e.max, 0.1);
        assert!((e.mean - (2.5 / 255.0 + 0.1) / 4.0).abs() < 1e-15);
    }
}
