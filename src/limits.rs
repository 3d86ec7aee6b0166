//! The limits every command shares, in one place: the largest image side, the
//! most pixels the f64 reference is asked for, the longest time limit, and the
//! largest file of each kind an input may be. The CLI's parsers, scene files,
//! the reference, the loaders ([`crate::input`]) all check against these.

use std::time::Duration;

/// The largest image width or height (lavapipe and desktop GPUs allow 16384;
/// the runner refuses less where a device's own limit is lower).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// The most pixels the f64 reference renders (an f64 image of this size is
/// 1.6 GB with its fragments).
pub const MAX_REFERENCE_PIXELS: u64 = 1 << 26;

/// The longest time limit a draw or frame may be given, in seconds.
pub const MAX_TIMEOUT_S: f64 = 3600.0;

/// The largest shader file (vsNAME.txt, fsNAME.txt): a student's is a few
/// KB; past this, checking alone would take seconds.
pub const MAX_SHADER_BYTES: u64 = 1 << 20;

/// The largest `.shader_test` file (piglit's largest is 326 KB, most of it
/// vertex data).
pub const MAX_SHADER_TEST_BYTES: u64 = 4 << 20;

/// The largest OBJ model file (the bunny is 3 MB; a million triangles is
/// about 60 MB).
pub const MAX_MODEL_BYTES: u64 = 256 << 20;

/// The largest material library (`mtllib`) an OBJ may name.
pub const MAX_MATERIAL_BYTES: u64 = 16 << 20;

/// The largest normal-map PNG file, and its largest side (read from the
/// PNG's header before anything is decoded: an 8192 x 8192 map is 256 MB as
/// the texture; a 16384 x 16384 PNG can be a few hundred KB on disk).
pub const MAX_NORMAL_MAP_BYTES: u64 = 64 << 20;
pub const MAX_NORMAL_MAP_SIDE: u32 = 8192;

/// The largest image `compare` reads (a 16384 x 16384 EXR is up to 4 GB).
pub const MAX_COMPARED_IMAGE_BYTES: u64 = 4 << 30;

/// The largest settings file: a scene, a rubric, a viewer script (TOML or
/// text a person writes).
pub const MAX_SETTINGS_BYTES: u64 = 1 << 20;

/// Whether `side` is an allowed image width or height.
pub fn image_side_ok(side: u32) -> bool {
    (1..=MAX_IMAGE_SIDE).contains(&side)
}

/// `seconds` as a time limit, when it is more than 0 and at most
/// [`MAX_TIMEOUT_S`].
pub fn timeout(seconds: f64) -> Option<Duration> {
    (seconds > 0.0 && seconds <= MAX_TIMEOUT_S).then(|| Duration::from_secs_f64(seconds))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_and_timeouts_have_one_range() {
        assert!(!image_side_ok(0));
        assert!(image_side_ok(1) && image_side_ok(MAX_IMAGE_SIDE));
        assert!(!image_side_ok(MAX_IMAGE_SIDE + 1));
        assert_eq!(timeout(0.0), None);
        assert_eq!(timeout(f64::NAN), None);
        assert_eq!(timeout(3601.0), None);
        assert_eq!(timeout(2.0), Some(Duration::from_secs(2)));
    }
}
