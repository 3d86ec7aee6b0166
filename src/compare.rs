//! Image comparison: the verdict at the end of the pipeline, for `shadelab compare`
//! and for the golden-image tests.
//!
//! In: two images (8- or 16-bit PNG, EXR, or RGBA pixels in memory) and a
//! [`Tolerance`]. Out: a [`Comparison`] (per-channel mean and max absolute error,
//! the pixels over the tolerance) and a difference image. Refuses: unreadable files
//! and images of different sizes. Values are compared in [0, 1] units: an 8-bit
//! channel value c counts as c / 255. A NaN matches only a NaN; against a number it
//! is an infinite error.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How close two images must be. Kept as data beside each golden image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// A pixel is over the tolerance when any channel differs by more than this, in
    /// [0, 1] units (2/255: two steps of an 8-bit channel).
    pub per_channel: f32,
    /// The images match when at most this fraction of pixels is over (0: none).
    pub max_fraction_over: f32,
    /// Whether alpha counts toward the verdict. By default only colour does:
    /// the f64 reference writes coverage in alpha and a render writes 1, so
    /// `reference --float` and `render --float` of the same scene would
    /// differ everywhere outside the model.
    #[serde(default)]
    pub alpha: bool,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            per_channel: 2.0 / 255.0,
            max_fraction_over: 0.0,
            alpha: false,
        }
    }
}

/// An RGBA image with f32 channels, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// width * height * 4 values.
    pub rgba: Vec<f32>,
}

/// Why two images could not be compared, or a golden check did not pass.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{path}: cannot read the image: {message}", path = path.display())]
    Read { path: PathBuf, message: String },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error("{a_name} is {}x{}, {b_name} is {}x{}: images of different sizes cannot be compared", a.0, a.1, b.0, b.1)]
    SizeMismatch {
        a_name: String,
        a: (u32, u32),
        b_name: String,
        b: (u32, u32),
    },
    #[error("{width}x{height} RGBA needs {expected} values, got {got}")]
    BufferSize {
        width: u32,
        height: u32,
        expected: usize,
        got: usize,
    },
    #[error("{expected}: no golden image yet; the rendered image is in {actual} (review it, then copy it to the golden's name, or run with SHADELAB_UPDATE_GOLDENS=1)",
        expected = expected.display(), actual = actual.display())]
    GoldenMissing { expected: PathBuf, actual: PathBuf },
    #[error("{expected}: the image differs: {summary}; see {actual} and {diff}",
        expected = expected.display(), actual = actual.display(), diff = diff.display())]
    GoldenMismatch {
        expected: PathBuf,
        actual: PathBuf,
        diff: PathBuf,
        summary: String,
        comparison: Box<Comparison>,
    },
}

impl Image {
    /// Wraps RGBA f32 values.
    pub fn from_rgba32f(width: u32, height: u32, rgba: Vec<f32>) -> Result<Image, CompareError> {
        check_len(width, height, rgba.len())?;
        Ok(Image {
            width,
            height,
            rgba,
        })
    }

    /// Converts RGBA8 values (c -> c / 255).
    pub fn from_rgba8(width: u32, height: u32, rgba8: &[u8]) -> Result<Image, CompareError> {
        check_len(width, height, rgba8.len())?;
        Ok(Image {
            width,
            height,
            rgba: rgba8.iter().map(|&c| c as f32 / 255.0).collect(),
        })
    }

    /// Reads a PNG (any bit depth and colour type) or an EXR; missing channels are
    /// filled as the `image` crate does (grey to RGB, alpha 1).
    pub fn load(path: &Path) -> Result<Image, CompareError> {
        let read_error = |message: String| CompareError::Read {
            path: path.to_path_buf(),
            message,
        };
        crate::input::check(path, crate::input::Kind::ComparedImage)
            .map_err(|e| read_error(e.to_string()))?;
        let mut reader = image::ImageReader::open(path)
            .map_err(|e| read_error(e.to_string()))?
            .with_guessed_format()
            .map_err(|e| read_error(e.to_string()))?;
        if reader.format().is_none() {
            return Err(read_error("not a PNG or EXR image".to_string()));
        }
        // Each side at most the largest render, read from the header first.
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(crate::limits::MAX_IMAGE_SIDE);
        limits.max_image_height = Some(crate::limits::MAX_IMAGE_SIDE);
        limits.max_alloc = Some(crate::limits::MAX_COMPARED_IMAGE_BYTES);
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| read_error(e.to_string()))?;
        let rgba = decoded.into_rgba32f();
        Ok(Image {
            width: rgba.width(),
            height: rgba.height(),
            rgba: rgba.into_raw(),
        })
    }

    /// The values clamped to [0, 1] and rounded to 8 bits (NaN becomes 0).
    pub fn to_rgba8(&self) -> Vec<u8> {
        self.rgba
            .iter()
            .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect()
    }

    /// Writes an 8-bit RGBA PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), CompareError> {
        let rgba = self.to_rgba8();
        let picture = crate::output::Picture::Rgba8 {
            width: self.width,
            height: self.height,
            data: &rgba,
        };
        Ok(crate::output::save(path, &picture)?)
    }
}

fn check_len(width: u32, height: u32, got: usize) -> Result<(), CompareError> {
    let expected = width as usize * height as usize * 4;
    if got == expected {
        Ok(())
    } else {
        Err(CompareError::BufferSize {
            width,
            height,
            expected,
            got,
        })
    }
}

impl Tolerance {
    /// How many of R, G, B, A the verdict reads.
    fn judged_channels(&self) -> usize {
        if self.alpha {
            4
        } else {
            3
        }
    }
}

/// The result of comparing two images of the same size.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    /// Mean absolute error per channel (R, G, B, A), [0, 1] units; infinite when a
    /// NaN meets a number.
    pub mean_abs: [f32; 4],
    /// Largest absolute error per channel.
    pub max_abs: [f32; 4],
    /// Pixels where some channel differs by more than the tolerance.
    pub pixels_over: usize,
    pub fraction_over: f32,
    pub tolerance: Tolerance,
    /// `fraction_over <= tolerance.max_fraction_over`.
    pub within: bool,
}

impl Comparison {
    /// One line for people: the verdict and the numbers.
    pub fn summary(&self) -> String {
        let f = |v: [f32; 4]| v.map(|x| format!("{:.2}", x * 255.0)).join(" ");
        format!(
            "{}: {} of {} pixels ({:.3}%) differ by more than {:.2}/255 (allowed {:.3}%); mean |error| RGBA {} /255, max {} /255",
            if self.within { "within tolerance" } else { "outside tolerance" },
            self.pixels_over,
            self.width as usize * self.height as usize,
            self.fraction_over * 100.0,
            self.tolerance.per_channel * 255.0,
            self.tolerance.max_fraction_over * 100.0,
            f(self.mean_abs),
            f(self.max_abs),
        ) + if self.tolerance.alpha {
            ""
        } else {
            "; alpha not judged (--alpha judges it)"
        }
    }
}

/// The absolute difference of two channel values; NaN only matches NaN.
fn channel_error(a: f32, b: f32) -> f32 {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => 0.0,
        (false, false) => (a - b).abs(),
        _ => f32::INFINITY,
    }
}

fn same_size(a: &Image, b: &Image, a_name: &str, b_name: &str) -> Result<(), CompareError> {
    if (a.width, a.height) == (b.width, b.height) {
        Ok(())
    } else {
        Err(CompareError::SizeMismatch {
            a_name: a_name.to_string(),
            a: (a.width, a.height),
            b_name: b_name.to_string(),
            b: (b.width, b.height),
        })
    }
}

/// Compares `actual` with `expected`.
pub fn compare_images(
    expected: &Image,
    actual: &Image,
    tol: &Tolerance,
) -> Result<Comparison, CompareError> {
    same_size(expected, actual, "the expected image", "the actual image")?;
    let mut sum = [0f64; 4];
    let mut max = [0f32; 4];
    let mut over = 0usize;
    for (pa, pb) in expected
        .rgba
        .chunks_exact(4)
        .zip(actual.rgba.chunks_exact(4))
    {
        let mut pixel_over = false;
        for c in 0..4 {
            let e = channel_error(pa[c], pb[c]);
            sum[c] += e as f64;
            max[c] = max[c].max(e);
            pixel_over |= c < tol.judged_channels() && e > tol.per_channel;
        }
        over += pixel_over as usize;
    }
    let pixels = (expected.width as usize * expected.height as usize).max(1);
    let fraction_over = over as f32 / pixels as f32;
    Ok(Comparison {
        width: expected.width,
        height: expected.height,
        mean_abs: sum.map(|s| (s / pixels as f64) as f32),
        max_abs: max,
        pixels_over: over,
        fraction_over,
        tolerance: *tol,
        within: fraction_over <= tol.max_fraction_over,
    })
}

/// A picture of where two images differ: pixels within the tolerance are the
/// expected image in dim grey (for orientation), pixels over it a heat colour from
/// red (just over) through yellow to white (an error of 1 or more, or NaN).
pub fn difference_image(
    expected: &Image,
    actual: &Image,
    tol: &Tolerance,
) -> Result<Image, CompareError> {
    same_size(expected, actual, "the expected image", "the actual image")?;
    let mut rgba = Vec::with_capacity(expected.rgba.len());
    for (pa, pb) in expected
        .rgba
        .chunks_exact(4)
        .zip(actual.rgba.chunks_exact(4))
    {
        let e = (0..tol.judged_channels())
            .map(|c| channel_error(pa[c], pb[c]))
            .fold(0.0f32, f32::max);
        if e > tol.per_channel {
            // Heat ramp over [tolerance, 1]: red rises first, then green, then blue.
            let span = (1.0 - tol.per_channel).max(f32::EPSILON);
            let h = ((e - tol.per_channel) / span).clamp(0.0, 1.0);
            let h = if e.is_infinite() { 1.0 } else { h };
            rgba.extend([
                0.5 + 0.5 * (3.0 * h).min(1.0),
                (3.0 * h - 1.0).clamp(0.0, 1.0),
                (3.0 * h - 2.0).clamp(0.0, 1.0),
                1.0,
            ]);
        } else {
            let luma = 0.2126 * pa[0] + 0.7152 * pa[1] + 0.0722 * pa[2];
            let grey = if luma.is_finite() {
                0.25 * luma.clamp(0.0, 1.0)
            } else {
                0.0
            };
            rgba.extend([grey, grey, grey, 1.0]);
        }
    }
    Ok(Image {
        width: expected.width,
        height: expected.height,
        rgba,
    })
}

/// `NAME-actual.png` and `NAME-diff.png` beside `expected` (`NAME.png`).
pub fn golden_outputs(expected: &Path) -> (PathBuf, PathBuf) {
    let stem = expected
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "golden".to_string());
    let dir = expected.parent().unwrap_or(Path::new(""));
    (
        dir.join(format!("{stem}-actual.png")),
        dir.join(format!("{stem}-diff.png")),
    )
}

/// Checks a rendered RGBA8 image against the golden PNG at `expected`. On a
/// mismatch writes `NAME-actual.png` and `NAME-diff.png` next to it and fails with
/// the numbers; on success removes stale ones. With the environment variable
/// `SHADELAB_UPDATE_GOLDENS=1` a missing or different golden is (re)written instead
/// and the result is `Ok` with the comparison against what was there before (or
/// against itself, when nothing was).
pub fn check_golden(
    expected: &Path,
    actual_rgba8: &[u8],
    width: u32,
    height: u32,
    tol: &Tolerance,
) -> Result<Comparison, CompareError> {
    let update = std::env::var_os("SHADELAB_UPDATE_GOLDENS").is_some_and(|v| v == "1");
    check_golden_or_update(expected, actual_rgba8, width, height, tol, update)
}

/// [`check_golden`] with the update decision made by the caller.
fn check_golden_or_update(
    expected: &Path,
    actual_rgba8: &[u8],
    width: u32,
    height: u32,
    tol: &Tolerance,
    update: bool,
) -> Result<Comparison, CompareError> {
    let actual = Image::from_rgba8(width, height, actual_rgba8)?;
    let (actual_path, diff_path) = golden_outputs(expected);
    if !expected.exists() {
        if update {
            actual.save_png(expected)?;
            return compare_images(&actual, &actual, tol);
        }
        actual.save_png(&actual_path)?;
        return Err(CompareError::GoldenMissing {
            expected: expected.to_path_buf(),
            actual: actual_path,
        });
    }
    let golden = Image::load(expected)?;
    let golden_name = format!("the golden image {}", expected.display());
    if let Err(e) = same_size(&golden, &actual, &golden_name, "the rendered image") {
        if update {
            actual.save_png(expected)?;
            return compare_images(&actual, &actual, tol);
        }
        actual.save_png(&actual_path)?;
        return Err(e);
    }
    let comparison = compare_images(&golden, &actual, tol)?;
    if comparison.within {
        for stale in [&actual_path, &diff_path] {
            // A leftover from an earlier failure would suggest a failure now.
            let _ = std::fs::remove_file(stale);
        }
        return Ok(comparison);
    }
    if update {
        actual.save_png(expected)?;
        return Ok(comparison);
    }
    actual.save_png(&actual_path)?;
    difference_image(&golden, &actual, tol)?.save_png(&diff_path)?;
    Err(CompareError::GoldenMismatch {
        expected: expected.to_path_buf(),
        actual: actual_path,
        diff: diff_path,
        summary: comparison.summary(),
        comparison: Box::new(comparison),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A w x h image where pixel (x, y) is `f(x, y)`.
    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 4]) -> Image {
        let rgba = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .flat_map(|(x, y)| f(x, y))
            .collect();
        Image::from_rgba32f(w, h, rgba).unwrap()
    }

    #[test]
    fn identical_images_match_with_zero_error() {
        let a = image(8, 4, |x, y| [x as f32 / 8.0, y as f32 / 4.0, 0.5, 1.0]);
        let c = compare_images(&a, &a.clone(), &Tolerance::default()).unwrap();
        assert!(c.within);
        assert_eq!(c.pixels_over, 0);
        assert_eq!(c.mean_abs, [0.0; 4]);
        assert_eq!(c.max_abs, [0.0; 4]);
    }

    #[test]
    fn errors_are_measured_per_channel() {
        let a = image(10, 10, |_, _| [0.5, 0.5, 0.5, 1.0]);
        // One pixel off by 0.1 in green, every pixel off by 1/255 in red.
        let b = image(10, 10, |x, y| {
            let g = if (x, y) == (3, 7) { 0.6 } else { 0.5 };
            [0.5 + 1.0 / 255.0, g, 0.5, 1.0]
        });
        let c = compare_images(&a, &b, &Tolerance::default()).unwrap();
        assert!((c.max_abs[0] - 1.0 / 255.0).abs() < 1e-6);
        assert!((c.mean_abs[0] - 1.0 / 255.0).abs() < 1e-6);
        assert!((c.max_abs[1] - 0.1).abs() < 1e-6);
        assert!((c.mean_abs[1] - 0.001).abs() < 1e-6);
        assert_eq!((c.max_abs[2], c.max_abs[3]), (0.0, 0.0));
        // Only the green pixel is over 2/255; with none allowed that fails...
        assert_eq!(c.pixels_over, 1);
        assert!((c.fraction_over - 0.01).abs() < 1e-7);
        assert!(!c.within);
        // ...and with 1% allowed it passes; with a loose tolerance nothing is over.
        let some = Tolerance {
            max_fraction_over: 0.01,
            ..Tolerance::default()
        };
        assert!(compare_images(&a, &b, &some).unwrap().within);
        let loose = Tolerance {
            per_channel: 0.2,
            max_fraction_over: 0.0,
            alpha: false,
        };
        assert_eq!(compare_images(&a, &b, &loose).unwrap().pixels_over, 0);
    }

    #[test]
    fn alpha_counts_only_when_asked() {
        // A reference picture's coverage against a render's alpha of 1.
        let a = image(2, 1, |x, _| [0.25, 0.5, 0.75, x as f32]);
        let b = image(2, 1, |_, _| [0.25, 0.5, 0.75, 1.0]);
        let colour = compare_images(&a, &b, &Tolerance::default()).unwrap();
        assert!(colour.within && colour.pixels_over == 0);
        assert_eq!(colour.max_abs[3], 1.0, "alpha is still reported");
        let with_alpha = Tolerance {
            alpha: true,
            ..Tolerance::default()
        };
        assert_eq!(compare_images(&a, &b, &with_alpha).unwrap().pixels_over, 1);
        let d = difference_image(&a, &b, &Tolerance::default()).unwrap();
        assert!(d.rgba[0] < 0.3, "no pixel is marked over");
    }

    #[test]
    fn nan_matches_only_nan() {
        let a = image(2, 1, |x, _| {
            [if x == 0 { f32::NAN } else { 0.0 }, 0.0, 0.0, 1.0]
        });
        let same = compare_images(&a, &a.clone(), &Tolerance::default()).unwrap();
        assert!(same.within);
        let b = image(2, 1, |_, _| [0.0, 0.0, 0.0, 1.0]);
        let c = compare_images(&a, &b, &Tolerance::default()).unwrap();
        assert_eq!(c.pixels_over, 1);
        assert!(c.max_abs[0].is_infinite());
    }

    #[test]
    fn different_sizes_are_refused() {
        let a = image(4, 4, |_, _| [0.0; 4]);
        let b = image(4, 5, |_, _| [0.0; 4]);
        let err = compare_images(&a, &b, &Tolerance::default()).unwrap_err();
        assert!(matches!(err, CompareError::SizeMismatch { .. }));
        assert!(err.to_string().contains("4x4") && err.to_string().contains("4x5"));
        assert!(matches!(
            Image::from_rgba8(2, 2, &[0; 15]),
            Err(CompareError::BufferSize { expected: 16, .. })
        ));
    }

    #[test]
    fn the_difference_image_marks_exactly_the_pixels_over() {
        let a = image(4, 1, |_, _| [0.5, 0.5, 0.5, 1.0]);
        let b = image(4, 1, |x, _| match x {
            0 => [0.5, 0.5, 0.5, 1.0],
            1 => [0.5 + 1.0 / 255.0, 0.5, 0.5, 1.0],
            2 => [0.6, 0.5, 0.5, 1.0],
            _ => [1.5, 0.5, 0.5, 1.0],
        });
        let d = difference_image(&a, &b, &Tolerance::default()).unwrap();
        let px = |x: usize| &d.rgba[4 * x..4 * x + 4];
        // Within tolerance: dim grey, equal channels.
        for x in [0, 1] {
            assert_eq!(px(x)[0], px(x)[1]);
            assert!(px(x)[0] < 0.3);
        }
        // Over: red dominates; the larger error is brighter and yellower.
        assert!(px(2)[0] > 0.5 && px(2)[0] > px(2)[2]);
        assert!(px(3)[1] > px(2)[1]);
        assert_eq!(px(3), [1.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn tolerances_round_trip_through_toml_and_json() {
        let tol = Tolerance {
            per_channel: 3.0 / 255.0,
            max_fraction_over: 0.001,
            alpha: true,
        };
        let text = toml::to_string(&tol).unwrap();
        assert_eq!(toml::from_str::<Tolerance>(&text).unwrap(), tol);
        let json = serde_json::to_string(&tol).unwrap();
        assert_eq!(serde_json::from_str::<Tolerance>(&json).unwrap(), tol);
        assert!(toml::from_str::<Tolerance>("per_channel = 0.1").is_err());
    }

    #[test]
    fn png_and_exr_files_read_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let a = image(3, 2, |x, y| [x as f32 / 2.0, y as f32, 0.25, 1.0]);
        let png = dir.path().join("a.png");
        a.save_png(&png).unwrap();
        let back = Image::load(&png).unwrap();
        assert!(
            compare_images(&a, &back, &Tolerance::default())
                .unwrap()
                .within
        );
        // EXR keeps values outside [0, 1] that PNG would clamp.
        let wide = image(2, 2, |x, _| [2.0 * x as f32, -1.0, 0.5, 1.0]);
        let exr = dir.path().join("wide.exr");
        image::save_buffer(
            &exr,
            bytemuck::cast_slice(&wide.rgba),
            2,
            2,
            image::ExtendedColorType::Rgba32F,
        )
        .unwrap();
        assert_eq!(Image::load(&exr).unwrap(), wide);
        let text = dir.path().join("not-an-image.png");
        std::fs::write(&text, "hello").unwrap();
        let err = Image::load(&text).unwrap_err().to_string();
        assert!(err.contains("not-an-image.png"), "{err}");
    }

    fn rgba8(w: u32, h: u32, value: u8) -> Vec<u8> {
        vec![value; (w * h * 4) as usize]
    }

    fn check(
        golden: &Path,
        rgba8: &[u8],
        w: u32,
        h: u32,
        tol: &Tolerance,
    ) -> Result<Comparison, CompareError> {
        check_golden_or_update(golden, rgba8, w, h, tol, false)
    }

    #[test]
    fn updating_writes_the_golden_instead_of_failing() {
        let dir = tempfile::tempdir().unwrap();
        let golden = dir.path().join("scene.png");
        let tol = Tolerance::default();
        check_golden_or_update(&golden, &rgba8(2, 2, 10), 2, 2, &tol, true).unwrap();
        assert!(check(&golden, &rgba8(2, 2, 10), 2, 2, &tol).unwrap().within);
        let before = check_golden_or_update(&golden, &rgba8(2, 2, 90), 2, 2, &tol, true).unwrap();
        assert!(!before.within);
        assert!(check(&golden, &rgba8(2, 2, 90), 2, 2, &tol).unwrap().within);
        let (actual, diff) = golden_outputs(&golden);
        assert!(!actual.exists() && !diff.exists());
    }

    #[test]
    fn check_golden_writes_actual_and_diff_beside_the_golden_on_failure() {
        let dir = tempfile::tempdir().unwrap();
        let golden = dir.path().join("scene.png");
        let tol = Tolerance::default();
        // No golden yet: the rendering is kept as scene-actual.png for review.
        let err = check(&golden, &rgba8(4, 4, 100), 4, 4, &tol).unwrap_err();
        assert!(matches!(err, CompareError::GoldenMissing { .. }), "{err}");
        let (actual, diff) = golden_outputs(&golden);
        assert_eq!(actual, dir.path().join("scene-actual.png"));
        assert_eq!(diff, dir.path().join("scene-diff.png"));
        assert!(actual.exists());
        std::fs::rename(&actual, &golden).unwrap();

        // Within tolerance (1/255 off): passes, writes nothing.
        let ok = check(&golden, &rgba8(4, 4, 101), 4, 4, &tol).unwrap();
        assert!(ok.within);
        assert!(!actual.exists() && !diff.exists());

        // Outside: both images written, and the message points at them.
        let err = check(&golden, &rgba8(4, 4, 120), 4, 4, &tol).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, CompareError::GoldenMismatch { .. }));
        assert!(
            text.contains("scene-actual.png") && text.contains("scene-diff.png"),
            "{text}"
        );
        assert!(text.contains("16 of 16 pixels"), "{text}");
        assert_eq!(
            Image::load(&actual).unwrap(),
            Image::from_rgba8(4, 4, &rgba8(4, 4, 120)).unwrap()
        );
        assert!(diff.exists());

        // Passing again removes the stale outputs.
        check(&golden, &rgba8(4, 4, 100), 4, 4, &tol).unwrap();
        assert!(!actual.exists() && !diff.exists());

        // A different size is an error naming both sizes and the golden.
        let err = check(&golden, &rgba8(2, 4, 100), 2, 4, &tol)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("4x4") && err.contains("2x4") && err.contains("scene.png"),
            "{err}"
        );
    }
}
