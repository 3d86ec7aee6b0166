//! Probes on the framebuffer, as piglit's `piglit_probe_*` make them.
//!
//! In: the picture read back (float RGBA, bottom row first, as GL's window
//! and glReadPixels order it) and a
//! [`Probe`]. Out: `Ok` or the first pixel that is off, with the expected and
//! observed colours and its place in GL window coordinates (origin at the
//! bottom left). The framebuffer is RGBA8, as piglit's default: each channel
//! is clamped to [0, 1] and rounded to 8 bits ([`Framebuffer::from_float`]),
//! as a UNORM8 attachment stores it. A channel passes when it is within
//! `tolerance` of the expected value; piglit's tolerance for 8 bits per
//! channel is 3/256 ([`piglit_tolerance`], `piglit_set_tolerance_for_bits`).
//! Refuses: a probe outside the framebuffer ([`outside`]: the plan refuses
//! it before anything is drawn; a probe here fails too).

use super::commands::{Probe, Region};

/// `piglit_set_tolerance_for_bits(8, 8, 8, 8)`: 3 / 2^8 per channel.
pub fn piglit_tolerance() -> [f64; 4] {
    [3.0 / 256.0; 4]
}

/// The picture as piglit's RGBA8 framebuffer holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Framebuffer {
    pub width: u32,
    pub height: u32,
    /// `k / 255` per channel, the bottom row (GL's y = 0) first.
    pub rgba: Vec<f32>,
}

/// How an RGBA8 attachment stores a float: clamped, rounded to the nearest
/// of 256 levels; NaN is stored as 0.
pub fn unorm8(v: f32) -> f32 {
    if v.is_nan() {
        return 0.0;
    }
    (v.clamp(0.0, 1.0) * 255.0).round() / 255.0
}

impl Framebuffer {
    pub fn from_float(width: u32, height: u32, rgba: &[f32]) -> Framebuffer {
        Framebuffer {
            width,
            height,
            rgba: rgba.iter().map(|v| unorm8(*v)).collect(),
        }
    }

    /// The pixel at GL window coordinates (x right, y up).
    fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }
}

/// The first pixel a probe finds off.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeFailure {
    pub x: i64,
    pub y: i64,
    pub expected: Vec<f64>,
    pub observed: Vec<f64>,
}

impl std::fmt::Display for ProbeFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let list = |v: &[f64]| {
            v.iter()
                .map(|c| format!("{c:.6}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        write!(
            f,
            "probe at ({}, {}): expected {}, observed {}",
            self.x,
            self.y,
            list(&self.expected),
            list(&self.observed)
        )
    }
}

/// The rectangle a probe covers, in window coordinates.
fn rect_of(region: &Region, width: u32, height: u32) -> [i64; 4] {
    let (w, h) = (width as i64, height as i64);
    match region {
        Region::All => [0, 0, w, h],
        Region::Pixel(x, y) => [*x, *y, 1, 1],
        // shader_runner: x = c[0] * width, truncated, kept inside the window.
        Region::Relative(fx, fy) => {
            let x = ((fx * width as f64) as i64).min(w - 1);
            let y = ((fy * height as f64) as i64).min(h - 1);
            [x, y, 1, 1]
        }
        Region::Rect(r) => *r,
    }
}

/// Why a probe's region is not inside a `width` x `height` framebuffer, if
/// it is not: such a probe checks nothing (the plan refuses it, naming its
/// line).
pub fn outside(region: &Region, width: u32, height: u32) -> Option<String> {
    let [x, y, w, h] = rect_of(region, width, height);
    let inside =
        x >= 0 && y >= 0 && w >= 1 && h >= 1 && x + w <= width as i64 && y + h <= height as i64;
    (!inside).then(|| match region {
        Region::Rect(_) => format!(
            "probe rect ({x}, {y}, {w}, {h}) is not inside the {width}x{height} framebuffer"
        ),
        _ => format!("probe at ({x}, {y}) is outside the {width}x{height} framebuffer"),
    })
}

/// Runs a probe; `Err` is the first pixel off (in reading order from the
/// bottom row, as piglit scans).
pub fn run_probe(fb: &Framebuffer, probe: &Probe, tolerance: [f64; 4]) -> Result<(), ProbeFailure> {
    let [x0, y0, w, h] = rect_of(&probe.region, fb.width, fb.height);
    let n = probe.channels;
    let expected = probe.expected[..n].to_vec();
    if outside(&probe.region, fb.width, fb.height).is_some() {
        return Err(ProbeFailure {
            x: x0,
            y: y0,
            expected,
            observed: Vec::new(),
        });
    }
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let px = fb.pixel(x as u32, y as u32);
            let off = (0..n).any(|c| (px[c] as f64 - probe.expected[c]).abs() > tolerance[c]);
            if off {
                return Err(ProbeFailure {
                    x,
                    y,
                    expected,
                    observed: px[..n].iter().map(|v| *v as f64).collect(),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2x2: bottom row red, top row green (the bottom row stored first).
    fn fb() -> Framebuffer {
        let green = [0.0, 1.0, 0.0, 1.0];
        let red = [1.0, 0.0, 0.0, 1.0];
        let rgba: Vec<f32> = [red, red, green, green].concat();
        Framebuffer::from_float(2, 2, &rgba)
    }

    fn probe(region: Region, expected: [f64; 4]) -> Probe {
        Probe {
            region,
            channels: 4,
            expected,
        }
    }

    #[test]
    fn window_coordinates_start_at_the_bottom_left() {
        let t = piglit_tolerance();
        assert!(run_probe(&fb(), &probe(Region::Pixel(0, 0), [1.0, 0.0, 0.0, 1.0]), t).is_ok());
        assert!(run_probe(&fb(), &probe(Region::Pixel(1, 1), [0.0, 1.0, 0.0, 1.0]), t).is_ok());
        let e = run_probe(&fb(), &probe(Region::All, [1.0, 0.0, 0.0, 1.0]), t).unwrap_err();
        assert_eq!((e.x, e.y), (0, 1));
        assert_eq!(e.observed, [0.0, 1.0, 0.0, 1.0]);
        assert!(run_probe(
            &fb(),
            &probe(Region::Relative(0.9, 0.9), [0.0, 1.0, 0.0, 1.0]),
            t
        )
        .is_ok());
        assert!(run_probe(
            &fb(),
            &probe(Region::Rect([0, 0, 2, 1]), [1.0, 0.0, 0.0, 1.0]),
            t
        )
        .is_ok());
        assert!(run_probe(
            &fb(),
            &probe(Region::Rect([1, 1, 2, 1]), [0.0, 1.0, 0.0, 1.0]),
            t
        )
        .is_err());
    }

    #[test]
    fn the_tolerance_edge_is_3_of_256_after_rounding_to_8_bits() {
        // 0.5 is stored as 128/255 = 0.50196.
        let one = |v: f64| {
            let fb = Framebuffer::from_float(1, 1, &[0.5, 0.5, 0.5, 1.0]);
            run_probe(
                &fb,
                &probe(Region::All, [v, 0.5, 0.5, 1.0]),
                piglit_tolerance(),
            )
            .is_ok()
        };
        let stored = 128.0 / 255.0;
        assert!(one(stored + 3.0 / 256.0 - 1e-6));
        assert!(!one(stored + 3.0 / 256.0 + 1e-4));
        assert!(one(stored - 3.0 / 256.0 + 1e-6));
        assert!(!one(stored - 3.0 / 256.0 - 1e-4));
    }

    #[test]
    fn values_outside_0_1_are_clamped_as_rgba8_stores_them() {
        assert_eq!(unorm8(2.0), 1.0);
        assert_eq!(unorm8(-1.0), 0.0);
        assert_eq!(unorm8(f32::NAN), 0.0);
        assert_eq!(unorm8(0.5), 128.0 / 255.0);
    }
}
