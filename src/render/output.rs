//! A rendered picture in host memory: unclamped float RGBA with its NaN and
//! infinity counts, and the PNG / EXR files written from it (through
//! `crate::output`, so they are written whole and never raced).

use super::*;
use crate::output::{Destination, Picture};

/// One rendered picture.
#[derive(Debug, Clone)]
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// Row-major RGBA, row 0 at the top, unclamped, as the shader wrote it.
    pub rgba: Vec<f32>,
    pub timings: RenderTimings,
    /// What was bound, one line each, for `--verbose` and `--json`.
    pub bound: Vec<String>,
    pub nan_pixels: usize,
    pub inf_pixels: usize,
    pub first_bad_pixel: Option<(u32, u32)>,
}

impl RenderOutput {
    /// The RGBA value at (x, y), y = 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The 8-bit RGB the PNG holds: clamped to [0, 1], no sRGB encoding, NaN as 0.
    pub fn rgb8(&self) -> Vec<u8> {
        self.rgba
            .chunks_exact(4)
            .flat_map(|p| [to_u8(p[0]), to_u8(p[1]), to_u8(p[2])])
            .collect()
    }
}

fn to_u8(x: f32) -> u8 {
    if x.is_nan() {
        0
    } else {
        (x.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

/// The rows of `pixels` (each `row` floats) in the opposite order.
fn upright(mut pixels: Vec<f32>, row: usize) -> Vec<f32> {
    let rows = pixels.len() / row.max(1);
    for r in 0..rows / 2 {
        let (top, bottom) = pixels.split_at_mut((rows - 1 - r) * row);
        top[r * row..(r + 1) * row].swap_with_slice(&mut bottom[..row]);
    }
    pixels
}

/// The pixels of a finished readback, upright (row 0 at the top), with
/// their NaN and infinity counts.
pub(super) fn read_pixels(
    readback: Readback,
    width: u32,
    height: u32,
    bound: Vec<String>,
) -> RenderOutput {
    // The framebuffer holds GL's bottom row first (`resources::record_draw`).
    let rgba = upright(readback.into_pixels(), width as usize * 4);
    let bad = count_non_finite(&rgba, width);
    RenderOutput {
        width,
        height,
        rgba,
        timings: RenderTimings::default(),
        bound,
        nan_pixels: bad.nan_pixels,
        inf_pixels: bad.inf_pixels,
        first_bad_pixel: bad.first_bad_pixel,
    }
}

impl RenderOutput {
    /// The picture as the PNG holds it (see [`RenderOutput::rgb8`]), where
    /// `to` says; returns the path written.
    pub fn write_png(&self, to: Destination) -> Result<PathBuf, RenderError> {
        let rgb = self.rgb8();
        let picture = Picture::rgb8(self.width, self.height, &rgb);
        Ok(crate::output::save_to(to, &picture)?)
    }

    /// The picture as RGBA32F OpenEXR, unclamped.
    pub fn write_exr(&self, path: &Path) -> Result<(), RenderError> {
        let picture = Picture::Rgba32F {
            width: self.width,
            height: self.height,
            data: &self.rgba,
        };
        Ok(crate::output::save(path, &picture)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bottom_row_read_first_is_turned_upright() {
        let rows: Vec<f32> = (0..3).flat_map(|r| [r as f32; 8]).collect();
        let up = upright(rows, 8);
        assert_eq!((up[0], up[8], up[16]), (2.0, 1.0, 0.0));
        assert_eq!(upright(vec![1.0; 8], 8), vec![1.0; 8]);
        assert!(upright(Vec::new(), 8).is_empty());
    }

    #[test]
    fn png_values_are_clamped_without_srgb() {
        let out = RenderOutput {
            width: 2,
            height: 1,
            rgba: vec![0.5, -1.0, 7.0, 1.0, f32::NAN, 0.2, 1.0, 0.0],
            timings: RenderTimings::default(),
            bound: vec![],
            nan_pixels: 1,
            inf_pixels: 0,
            first_bad_pixel: Some((1, 0)),
        };
        assert_eq!(out.rgb8(), vec![128, 0, 255, 0, 51, 255]);
    }
}
