//! The rubric: what counts as a pass and what each problem is worth.
//!
//! In: a TOML file (`--rubric FILE`) or nothing. Out: a checked [`Rubric`].
//! Refuses: unknown keys, unknown problem names, tolerances out of range, sizes
//! outside 16..=1024 (with the file and the key in the message).
//!
//! ```toml
//! size = [128, 128]          # pixels per view
//! [tolerance]
//! within_255 = 2.0           # a pixel is close when within 2/255 of the fit
//! fraction = 0.99            # of compared pixels that must be close
//! max_255 = 8.0              # and none may be further than 8/255
//! steps_fraction = 0.97      # Toon: fraction close to the fitted levels
//! [points]
//! default = 1.0              # every problem but Simple, which is 0 unless named
//! Phong_b = 2.0
//! ```

use crate::reference::Problem;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// How close the picture must be to the fitted model.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerance {
    pub within_255: f64,
    pub fraction: f64,
    pub max_255: f64,
    /// For Toon, whose levels are steps: the fraction of compared pixels that
    /// must be close (a pixel on a step's edge may fall either side).
    pub steps_fraction: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            within_255: 2.0,
            fraction: 0.99,
            max_255: 8.0,
            steps_fraction: 0.97,
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RubricFile {
    size: Option<[u32; 2]>,
    #[serde(default)]
    tolerance: Tolerance,
    #[serde(default)]
    points: BTreeMap<String, f64>,
}

/// A checked rubric.
#[derive(Debug, Clone)]
pub struct Rubric {
    pub size: (u32, u32),
    pub tolerance: Tolerance,
    points: BTreeMap<&'static str, f64>,
    default_points: f64,
}

impl Default for Rubric {
    fn default() -> Self {
        Rubric {
            size: (128, 128),
            tolerance: Tolerance::default(),
            // `shadelab init` hands the Simple pair out complete: an untouched
            // starting folder earns nothing.
            points: BTreeMap::from([(Problem::Simple.name(), 0.0)]),
            default_points: 1.0,
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct RubricError {
    pub path: std::path::PathBuf,
    pub message: String,
}

impl Rubric {
    /// The points a problem is worth.
    pub fn points(&self, p: Problem) -> f64 {
        self.points
            .get(p.name())
            .copied()
            .unwrap_or(self.default_points)
    }

    pub fn load(path: &Path) -> Result<Rubric, RubricError> {
        let err = |message: String| RubricError {
            path: path.to_path_buf(),
            message,
        };
        let text = crate::input::read_text(path, crate::input::Kind::Settings)
            .map_err(|e| err(format!("cannot be read: {e}")))?;
        Rubric::parse(&text).map_err(err)
    }

    pub fn parse(text: &str) -> Result<Rubric, String> {
        let file: RubricFile =
            toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        let mut rubric = Rubric::default();
        if let Some([w, h]) = file.size {
            if !(16..=1024).contains(&w) || !(16..=1024).contains(&h) {
                return Err(format!("size = [{w}, {h}]: each side must be 16..=1024"));
            }
            rubric.size = (w, h);
        }
        let t = file.tolerance;
        if !(t.within_255 > 0.0
            && t.max_255 >= t.within_255
            && (0.0..=1.0).contains(&t.fraction)
            && (0.0..=1.0).contains(&t.steps_fraction))
        {
            return Err(
                "[tolerance]: needs within_255 > 0, max_255 >= within_255, and fraction and steps_fraction in 0..=1"
                    .into(),
            );
        }
        rubric.tolerance = t;
        for (name, value) in file.points {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!(
                    "[points] {name} = {value}: points must be a number >= 0"
                ));
            }
            if name == "default" {
                rubric.default_points = value;
                continue;
            }
            let p = Problem::from_name(&name).map_err(|e| format!("[points] {name}: {e}"))?;
            rubric.points.insert(p.name(), value);
        }
        Ok(rubric)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rubric_sets_points_size_and_tolerance() {
        let r = Rubric::parse(
            "size = [64, 48]\n[tolerance]\nfraction = 0.9\n[points]\ndefault = 2\nphong_b = 5\n",
        )
        .unwrap();
        assert_eq!(r.size, (64, 48));
        assert_eq!(r.tolerance.fraction, 0.9);
        assert_eq!(r.points(Problem::PhongB), 5.0);
        assert_eq!(r.points(Problem::Toon), 2.0);
        assert_eq!(r.points(Problem::Simple), 0.0, "handed out complete");
        assert_eq!(Rubric::default().points(Problem::Simple), 0.0);
        assert_eq!(Rubric::default().points(Problem::Toon), 1.0);
    }

    #[test]
    fn unknown_keys_and_problems_are_refused_by_name() {
        assert!(Rubric::parse("colour = 1").unwrap_err().contains("colour"));
        assert!(Rubric::parse("[points]\nPhong_c = 1")
            .unwrap_err()
            .contains("Phong_c"));
        assert!(Rubric::parse("size = [2, 2]")
            .unwrap_err()
            .contains("16..=1024"));
    }
}
