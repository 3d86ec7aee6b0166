//! What accuracy costs in time: shading choices measured for GPU time and for
//! error against the f64 reference, on the same scene.
//!
//! In: a [`Renderer`] and a [`TradeoffsConfig`] (image size, draws per choice,
//! the folders of scenes, shaders and variant shaders). Out: [`Tradeoffs`], one
//! [`Measurement`] per choice: over many submissions of the same recorded draw
//! (`Renderer::time_draws`), the median of the GPU timestamps around the draw
//! and of the whole frame's submission-to-fence time, or, for the reference
//! itself, its CPU wall-clock time; and the error against the exact model
//! (`reference::accuracy`). Written as a markdown table and an error against
//! time plot. Refuses: scenes or pairs that cannot be found or do not
//! compile, sizes the runner or the reference refuse, zero draws.
//!
//! The choices and what each is compared with:
//! - Phong per vertex, per pixel, and per pixel without renormalising the
//!   normal, on the coarse sphere of `phong_a`: all against the per-pixel model;
//! - Cook-Torrance with arccos/cos, as the equations are written, and with dot
//!   products only, on `cooktorrance`: both against the model in f64;
//! - MSAA 1x and 4x on `phong_b`: silhouette pixels against the reference drawn
//!   at [`SUPERSAMPLE`] times the size and box-filtered down;
//! - the uv-torus of `uv` at several grid resolutions, against the reference on
//!   a much finer grid (the analytic torus to well under a pixel);
//! - `phong_b` at several render sizes, and the f64 reference's own time there.
//!
//! Here the configuration and the measured figures; `choices` draws and times
//! each choice, `error` measures it against the reference, `report` writes the
//! table and the plot.

mod choices;
mod error;
mod report;

pub use choices::{cook_torrance, msaa, phong, resolution, torus_grid};
pub use error::ErrorFigures;
pub use report::{PlotAxes, PLOT_SIZE};

use crate::bundled::Folder;
use crate::compiler::discover::DiscoverError;
use crate::compiler::CompileOptions;
use crate::reference::{self, ReferenceError};
use crate::render::{RenderError, Renderer};
use crate::scene::SceneError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The supersampling factor per side of the reference that MSAA is measured
/// against: 4 x 4 samples per pixel, finer than the 4 samples of MSAA 4x.
pub const SUPERSAMPLE: u32 = 4;

/// Runs of the f64 reference per size, for its median time: the first run also
/// starts rayon's threads.
const REFERENCE_RUNS: usize = 3;

#[derive(Debug, thiserror::Error)]
pub enum TradeoffsError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Discover(#[from] DiscoverError),
    #[error("cannot read variant shader {path}: {source}", path = path.display())]
    Variant {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Compile(#[from] crate::compiler::CompileFailure),
    #[error(transparent)]
    Reference(#[from] ReferenceError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("the number of draws must be at least 1")]
    NoDraws,
    #[error(
        "size {width}x{height}: each side must be 1..={max} and the image at most {pixels} \
         pixels, because the MSAA reference is drawn at {SUPERSAMPLE} times the width and height",
        max = reference::MAX_SIZE / SUPERSAMPLE,
        pixels = reference::MAX_PIXELS / (SUPERSAMPLE as u64 * SUPERSAMPLE as u64)
    )]
    Size { width: u32, height: u32 },
    #[error(
        "grid {0}: a uv-torus grid must be 1..={max} quads per side",
        max = crate::model::builtin::MAX_GRID
    )]
    Grid(u32),
    #[error(
        "resolution {0}: a side of the resolution sweep must be 1..={max}, and its \
         square at most {pixels} pixels",
        max = reference::MAX_SIZE,
        pixels = reference::MAX_PIXELS
    )]
    Resolution(u32),
    #[error("writing {path}: {reason}", path = path.display())]
    Write { path: PathBuf, reason: String },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

/// What to measure and where the inputs are.
#[derive(Debug, Clone)]
pub struct TradeoffsConfig {
    /// The image size of every choice except the resolution sweep.
    pub size: (u32, u32),
    /// Submissions of each recorded draw; the median of their GPU times is kept.
    pub draws: usize,
    /// uv-torus grid resolutions (quads per side).
    pub grids: Vec<u32>,
    /// The grid of the reference the uv-torus grids are compared with.
    pub reference_grid: u32,
    /// Square render sizes of the resolution sweep.
    pub resolutions: Vec<u32>,
    pub scenes: Folder,
    pub shader_dir: Folder,
    /// Where `fsPhong_b_unnormalized.txt` and `fsCookTorrance_acos.txt` are.
    pub variants: Folder,
    /// How every pair and variant is compiled (as `check` compiles).
    pub compile: CompileOptions,
}

impl TradeoffsConfig {
    /// Refuses zero draws, sizes whose supersampled reference would be refused,
    /// grids the uv-torus does not take and sweep sides the reference refuses.
    pub fn check(&self) -> Result<(), TradeoffsError> {
        if self.draws == 0 {
            return Err(TradeoffsError::NoDraws);
        }
        let (width, height) = self.size;
        let (w, h) = (
            width as u64 * SUPERSAMPLE as u64,
            height as u64 * SUPERSAMPLE as u64,
        );
        if width == 0
            || height == 0
            || w > reference::MAX_SIZE as u64
            || h > reference::MAX_SIZE as u64
            || w * h > reference::MAX_PIXELS
        {
            return Err(TradeoffsError::Size { width, height });
        }
        let grid_ok = |g: u32| (1..=crate::model::builtin::MAX_GRID).contains(&g);
        if let Some(&g) = self
            .grids
            .iter()
            .chain([&self.reference_grid])
            .find(|g| !grid_ok(**g))
        {
            return Err(TradeoffsError::Grid(g));
        }
        let side_ok = |s: u32| {
            crate::limits::image_side_ok(s) && s as u64 * s as u64 <= reference::MAX_PIXELS
        };
        if let Some(&side) = self.resolutions.iter().find(|s| !side_ok(**s)) {
            return Err(TradeoffsError::Resolution(side));
        }
        Ok(())
    }

    /// The defaults, with the inputs under `root` (`scenes/`, `glsl/`,
    /// `assets/variants/`).
    pub fn new(root: &Path) -> Self {
        TradeoffsConfig {
            size: (512, 512),
            draws: 50,
            grids: vec![8, 16, 32, 64, 128, 256, 512],
            reference_grid: 1024,
            resolutions: vec![128, 256, 512, 1024],
            scenes: Folder::Named(root.join("scenes")),
            shader_dir: Folder::Named(root.join("glsl")),
            variants: Folder::Named(root.join("assets").join("variants")),
            compile: CompileOptions::standard(),
        }
    }
}

/// The family a choice belongs to (one colour in the plot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    Phong,
    CookTorrance,
    Msaa,
    TorusGrid,
    Resolution,
    Reference,
}

impl Group {
    pub const ALL: [Group; 6] = [
        Group::Phong,
        Group::CookTorrance,
        Group::Msaa,
        Group::TorusGrid,
        Group::Resolution,
        Group::Reference,
    ];

    pub fn describe(self) -> &'static str {
        match self {
            Group::Phong => "Phong per vertex / per pixel",
            Group::CookTorrance => "Cook-Torrance arccos vs dot",
            Group::Msaa => "MSAA (silhouette pixels)",
            Group::TorusGrid => "uv-torus grid",
            Group::Resolution => "render resolution",
            Group::Reference => "f64 reference (CPU)",
        }
    }

    /// The plot colour.
    pub fn colour(self) -> [u8; 3] {
        match self {
            Group::Phong => [214, 39, 40],
            Group::CookTorrance => [31, 119, 180],
            Group::Msaa => [44, 160, 44],
            Group::TorusGrid => [255, 127, 14],
            Group::Resolution => [148, 103, 189],
            Group::Reference => [90, 90, 90],
        }
    }

    pub fn colour_name(self) -> &'static str {
        match self {
            Group::Phong => "red",
            Group::CookTorrance => "blue",
            Group::Msaa => "green",
            Group::TorusGrid => "orange",
            Group::Resolution => "purple",
            Group::Reference => "grey",
        }
    }
}

/// Times of repeated runs, in ms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    pub runs: usize,
}

impl Spread {
    /// `None` for no times.
    pub fn of(mut times: Vec<f64>) -> Option<Spread> {
        if times.is_empty() {
            return None;
        }
        times.sort_by(f64::total_cmp);
        let n = times.len();
        let median = if n % 2 == 1 {
            times[n / 2]
        } else {
            (times[n / 2 - 1] + times[n / 2]) / 2.0
        };
        Some(Spread {
            median_ms: median,
            min_ms: times[0],
            max_ms: times[n - 1],
            runs: n,
        })
    }
}

/// The times of one choice.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Timing {
    Gpu {
        /// Between the timestamps around the draw; `None` without timestamps.
        timestamps: Option<Spread>,
        /// Submission until the fence: the whole frame.
        frame: Spread,
    },
    /// Wall clock of the f64 reference on the CPU.
    Cpu(Spread),
}

impl Timing {
    /// The time plotted: the whole frame on the GPU, or the CPU time. The
    /// timestamps are not used because on lavapipe they close before the
    /// fragments are shaded (see docs/tradeoffs.md).
    pub fn plotted_ms(&self) -> f64 {
        match self {
            Timing::Gpu { frame, .. } => frame.median_ms,
            Timing::Cpu(s) => s.median_ms,
        }
    }
}

/// One choice measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    pub group: Group,
    /// What was drawn, e.g. `Phong_b without FS normalize`.
    pub choice: String,
    /// The scene, the size and what the error is against.
    pub setup: String,
    pub timing: Timing,
    /// `None` for the reference itself.
    pub error: Option<ErrorFigures>,
}

/// Every choice measured on one device.
#[derive(Debug, Clone, Serialize)]
pub struct Tradeoffs {
    pub device: String,
    pub measurements: Vec<Measurement>,
}

/// Measures every choice.
pub fn measure(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Tradeoffs, TradeoffsError> {
    config.check()?;
    let mut measurements = phong(renderer, config)?;
    measurements.extend(cook_torrance(renderer, config)?);
    measurements.extend(msaa(renderer, config)?);
    measurements.extend(torus_grid(renderer, config)?);
    measurements.extend(resolution(renderer, config)?);
    Ok(Tradeoffs {
        device: renderer.device_name().to_string(),
        measurements,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(
            Spread::of(vec![4.0, 1.0, 3.0, 2.0]),
            Some(Spread {
                median_ms: 2.5,
                min_ms: 1.0,
                max_ms: 4.0,
                runs: 4
            })
        );
        assert_eq!(Spread::of(vec![]), None);
        assert_eq!(Spread::of(vec![5.0, 1.0, 9.0]).unwrap().median_ms, 5.0);
    }

    #[test]
    fn sizes_whose_supersampled_reference_is_too_big_are_refused() {
        let config = |size, draws| TradeoffsConfig {
            size,
            draws,
            ..TradeoffsConfig::new(Path::new("."))
        };
        assert!(config((512, 512), 1).check().is_ok());
        assert!(config((4096, 4096), 1).check().is_err());
        assert!(config((0, 16), 1).check().is_err());
        assert!(config((2048, 2048), 1).check().is_ok());
        assert!(matches!(
            config((16, 16), 0).check(),
            Err(TradeoffsError::NoDraws)
        ));
        let msg = config((5000, 10), 1).check().unwrap_err().to_string();
        assert!(
            msg.contains("size 5000x10") && msg.contains("4096"),
            "{msg}"
        );
    }
}
