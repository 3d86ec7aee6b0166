//! The limits every command shares, in one place: the largest image side, the
//! most pixels the f64 reference is asked for, the longest time limit. The CLI's
//! parsers, scene files, the reference and the normal-map loader all check
//! against these.

use std::time::Duration;

/// The largest image width or height (lavapipe and desktop GPUs allow 16384;
/// the runner refuses less where a device's own limit is lower).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// The most pixels the f64 reference renders (an f64 image of this size is
/// 1.6 GB with its fragments).
pub const MAX_REFERENCE_PIXELS: u64 = 1 << 26;

/// The longest time limit a draw or frame may be given, in seconds.
pub const MAX_TIMEOUT_S: f64 = 3600.0;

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
