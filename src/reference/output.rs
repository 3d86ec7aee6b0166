//! The reference renderer's image: an f64 RGB buffer with its coverage mask, and
//! how it is written.
//!
//! In: the shaded pixels. Out: the raw f64 buffer in memory, a PNG (each channel
//! clamped to [0, 1] and rounded to 8 bits, as the runner's PNG), and an OpenEXR
//! file in f32 RGBA (unclamped; alpha is the coverage). Refuses: paths that cannot
//! be written, with the path in the message.

use super::ReferenceError;
use crate::output;
use glam::DVec3;
use std::path::{Path, PathBuf};

/// An unclamped f64 image, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatImage {
    pub width: u32,
    pub height: u32,
    /// width * height colours, row-major.
    pub rgb: Vec<DVec3>,
    /// Whether a triangle covers the pixel (false: the background).
    pub covered: Vec<bool>,
}

impl FloatImage {
    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.rgb[(y * self.width + x) as usize]
    }

    pub fn is_covered(&self, x: u32, y: u32) -> bool {
        self.covered[(y * self.width + x) as usize]
    }

    /// Pixels with a NaN channel, and pixels with an infinite one.
    pub fn non_finite_counts(&self) -> (usize, usize) {
        let nan = self.rgb.iter().filter(|c| c.is_nan()).count();
        let inf = self
            .rgb
            .iter()
            .filter(|c| !c.is_nan() && !c.is_finite())
            .count();
        (nan, inf)
    }

    /// 8-bit RGB, each channel clamped to [0, 1] and rounded (NaN becomes 0).
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.rgb
            .iter()
            .flat_map(|c| c.to_array())
            .map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect()
    }

    /// The clamped picture as PNG where `to` says; returns the path written.
    pub fn write_png(&self, to: output::Destination) -> Result<PathBuf, ReferenceError> {
        let rgb = self.to_rgb8();
        let picture = output::Picture::rgb8(self.width, self.height, &rgb);
        Ok(output::save_to(to, &picture)?)
    }

    /// The unclamped picture as f32 RGBA OpenEXR, alpha = coverage.
    pub fn write_exr(&self, path: &Path) -> Result<(), ReferenceError> {
        let data: Vec<f32> = self
            .rgb
            .iter()
            .zip(&self.covered)
            .flat_map(|(c, &cov)| [c.x as f32, c.y as f32, c.z as f32, cov as u8 as f32])
            .collect();
        let picture = output::Picture::Rgba32F {
            width: self.width,
            height: self.height,
            data: &data,
        };
        Ok(output::save(path, &picture)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image() -> FloatImage {
        FloatImage {
            width: 2,
            height: 1,
            rgb: vec![DVec3::new(-0.5, 0.5, 1.5), DVec3::new(0.25, 1.0, 0.0)],
            covered: vec![true, false],
        }
    }

    #[test]
    fn png_is_clamped_and_exr_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let img = image();
        assert_eq!(img.to_rgb8(), vec![0, 128, 255, 64, 255, 0]);
        let png = dir.path().join("a.png");
        let exr = dir.path().join("a.exr");
        img.write_png(output::Destination::Named(&png)).unwrap();
        img.write_exr(&exr).unwrap();
        let back = image::open(&png).unwrap().to_rgb8();
        assert_eq!(back.as_raw(), &img.to_rgb8());
        let back = image::open(&exr).unwrap().to_rgba32f();
        let p = back.get_pixel(0, 0).0;
        assert_eq!(p, [-0.5, 0.5, 1.5, 1.0]);
        assert_eq!(back.get_pixel(1, 0).0[3], 0.0);
    }

    #[test]
    fn unwritable_path_names_the_path() {
        let err = image()
            .write_png(output::Destination::Named(Path::new(
                "/nonexistent-dir/x.png",
            )))
            .unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir/x.png"), "{err}");
    }
}
