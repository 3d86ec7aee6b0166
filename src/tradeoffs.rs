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

use crate::compiler::discover::{find_pair, DiscoverError};
use crate::compiler::{compile_pair, CompileOptions, CompiledPair, ShaderSource, Stage};
use crate::model::Mesh;
use crate::reference::accuracy::{self, AccuracyReport};
use crate::reference::{self, ReferenceError, ReferenceScene, Rendering};
use crate::render::{RenderError, RenderOutput, Renderer};
use crate::scene::{Scene, SceneError};
use glam::DVec3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    pub scenes: PathBuf,
    pub shader_dir: PathBuf,
    /// Where `fsPhong_b_unnormalized.txt` and `fsCookTorrance_acos.txt` are.
    pub variants: PathBuf,
    /// How every pair and variant is compiled (as `check` compiles).
    pub compile: CompileOptions,
}

impl TradeoffsConfig {
    /// Refuses zero draws and sizes whose supersampled reference would be refused.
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
            scenes: root.join("scenes"),
            shader_dir: root.join("glsl"),
            variants: root.join("assets").join("variants"),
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

/// Per-vertex Phong, per-pixel Phong and per-pixel Phong without the fragment
/// stage's normalize, all against the per-pixel model on the coarse sphere.
pub fn phong(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "phong_a")?;
    scene.shader = "Phong_b".into();
    let exact = Exact::new(&scene)?;
    let setup = format!(
        "{} ({}), vs per-pixel Phong",
        scene_setup(&scene),
        exact.scene.mesh.name
    );
    let pairs = [
        ("Phong_a (per vertex)", pair(config, "Phong_a", None)?),
        ("Phong_b (per pixel)", pair(config, "Phong_b", None)?),
        (
            "Phong_b without FS normalize",
            pair(config, "Phong_b", Some("fsPhong_b_unnormalized.txt"))?,
        ),
    ];
    pairs
        .iter()
        .map(|(choice, p)| {
            let (timing, out) = timed(renderer, config, &scene, p, &exact.scene.mesh, 1)?;
            Ok(Measurement {
                group: Group::Phong,
                choice: choice.to_string(),
                setup: setup.clone(),
                timing,
                error: Some(exact.error(&out)?),
            })
        })
        .collect()
}

/// Cook-Torrance with arccos/cos and with dot products, against the model in f64.
pub fn cook_torrance(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let scene = scene(config, "cooktorrance")?;
    let exact = Exact::new(&scene)?;
    let setup = format!("{}, vs the model in f64", scene_setup(&scene));
    let pairs = [
        (
            "CookTorrance as written (arccos/cos)",
            pair(config, "CookTorrance", Some("fsCookTorrance_acos.txt"))?,
        ),
        (
            "CookTorrance dot products",
            pair(config, "CookTorrance", None)?,
        ),
    ];
    pairs
        .iter()
        .map(|(choice, p)| {
            let (timing, out) = timed(renderer, config, &scene, p, &exact.scene.mesh, 1)?;
            Ok(Measurement {
                group: Group::CookTorrance,
                choice: choice.to_string(),
                setup: setup.clone(),
                timing,
                error: Some(exact.error(&out)?),
            })
        })
        .collect()
}

/// MSAA 1x and 4x: the error on silhouette pixels (partly covered in the
/// supersampled reference) against the reference box-filtered down.
pub fn msaa(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let scene = scene(config, "phong_b")?;
    let base = ReferenceScene::from_scene(&scene)?;
    let filtered = supersampled(&base, SUPERSAMPLE)?;
    let p = pair(config, "Phong_b", None)?;
    let setup = format!(
        "{}, silhouette pixels vs the reference at {SUPERSAMPLE}x{SUPERSAMPLE} samples per pixel",
        scene_setup(&scene)
    );
    [1, 4]
        .into_iter()
        .map(|samples| {
            let (timing, out) = timed(renderer, config, &scene, &p, &base.mesh, samples)?;
            Ok(Measurement {
                group: Group::Msaa,
                choice: format!("MSAA {samples}x"),
                setup: setup.clone(),
                timing,
                error: Some(filtered.silhouette_error(&out)),
            })
        })
        .collect()
}

/// The uv-torus at each grid of the config, against the reference on
/// `reference_grid`.
pub fn torus_grid(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "uv")?;
    scene.grid = Some(config.reference_grid);
    let exact = Exact::new(&scene)?;
    let p = pair(config, "UV", None)?;
    let setup = format!(
        "{}, inside pixels vs the reference on a {g}x{g} grid",
        scene_setup(&scene),
        g = config.reference_grid
    );
    config
        .grids
        .iter()
        .map(|&grid| {
            scene.grid = Some(grid);
            let mesh = ReferenceScene::from_scene(&scene)?.mesh;
            let (timing, out) = timed(renderer, config, &scene, &p, &mesh, 1)?;
            Ok(Measurement {
                group: Group::TorusGrid,
                choice: format!("uv-torus {grid}x{grid}"),
                setup: setup.clone(),
                timing,
                error: Some(exact.interior_error(&out)),
            })
        })
        .collect()
}

/// `phong_b` at each size of the sweep on the GPU, and the f64 reference's time
/// for the same picture.
pub fn resolution(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
) -> Result<Vec<Measurement>, TradeoffsError> {
    let mut scene = scene(config, "phong_b")?;
    let p = pair(config, "Phong_b", None)?;
    let mut out = Vec::new();
    for &side in &config.resolutions {
        scene.size = (side, side);
        let refscene = ReferenceScene::from_scene(&scene)?;
        let mut reference_ms = Vec::with_capacity(REFERENCE_RUNS);
        let mut rendering = None;
        for _ in 0..REFERENCE_RUNS {
            let started = Instant::now();
            rendering = Some(reference::render(&refscene)?);
            reference_ms.push(started.elapsed().as_secs_f64() * 1e3);
        }
        let exact = Exact {
            scene: refscene,
            rendering: rendering.expect("REFERENCE_RUNS > 0"),
        };
        let (timing, rendered) = timed(renderer, config, &scene, &p, &exact.scene.mesh, 1)?;
        out.push(Measurement {
            group: Group::Resolution,
            choice: format!("Phong_b at {side}x{side}"),
            setup: format!("{}, vs the reference", scene_setup(&scene)),
            timing,
            error: Some(exact.error(&rendered)?),
        });
        out.push(Measurement {
            group: Group::Reference,
            choice: format!("f64 reference at {side}x{side}"),
            setup: format!(
                "{}, rayon over rows on {} threads",
                scene_setup(&scene),
                rayon::current_num_threads()
            ),
            timing: Timing::Cpu(Spread::of(reference_ms).expect("REFERENCE_RUNS > 0")),
            error: None,
        });
    }
    Ok(out)
}

/// A scene from the config's folder at the config's size.
fn scene(config: &TradeoffsConfig, name: &str) -> Result<Scene, TradeoffsError> {
    let mut scene = Scene::find(name, &config.scenes)?;
    scene.size = config.size;
    Ok(scene)
}

fn scene_setup(scene: &Scene) -> String {
    format!("scene {} at {}x{}", scene.name, scene.size.0, scene.size.1)
}

/// The pair `name` from the shader folder, its fragment stage replaced by the
/// variant file `fragment` when given.
fn pair(
    config: &TradeoffsConfig,
    name: &str,
    fragment: Option<&str>,
) -> Result<CompiledPair, TradeoffsError> {
    let mut sources = find_pair(&config.shader_dir, name)?;
    if let Some(file) = fragment {
        let path = config.variants.join(file);
        let bytes = std::fs::read(&path).map_err(|source| TradeoffsError::Variant {
            path: path.clone(),
            source,
        })?;
        sources.name = file
            .trim_start_matches("fs")
            .trim_end_matches(".txt")
            .to_string();
        sources.fragment = ShaderSource {
            path,
            bytes,
            stage: Stage::Fragment,
        };
    }
    Ok(compile_pair(&sources, &config.compile)?.pair)
}

/// Draws `pair` on `mesh` with the scene's settings, `config.draws` times.
fn timed(
    renderer: &mut Renderer,
    config: &TradeoffsConfig,
    scene: &Scene,
    pair: &CompiledPair,
    mesh: &Mesh,
    msaa: u32,
) -> Result<(Timing, RenderOutput), TradeoffsError> {
    config.check()?;
    let settings = crate::render::RenderSettings {
        msaa,
        ..scene.render_settings()
    };
    let normal_map = scene.load_normal_map()?;
    let (out, times) =
        renderer.time_draws(pair, mesh, normal_map.as_ref(), &settings, config.draws)?;
    let timing = Timing::Gpu {
        timestamps: Spread::of(times.gpu_ms),
        frame: Spread::of(times.submit_ms).expect("at least one submission"),
    };
    Ok((timing, out))
}

/// A scene's reference picture, to compare renders with.
struct Exact {
    scene: ReferenceScene,
    rendering: Rendering,
}

impl Exact {
    fn new(scene: &Scene) -> Result<Exact, TradeoffsError> {
        let scene = ReferenceScene::from_scene(scene)?;
        let rendering = reference::render(&scene)?;
        Ok(Exact { scene, rendering })
    }

    fn error(&self, out: &RenderOutput) -> Result<ErrorFigures, TradeoffsError> {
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
    fn interior_error(&self, out: &RenderOutput) -> ErrorFigures {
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
struct Supersampled {
    width: u32,
    rgb: Vec<DVec3>,
    /// Fraction of the samples covered by the model.
    coverage: Vec<f64>,
}

fn supersampled(base: &ReferenceScene, factor: u32) -> Result<Supersampled, TradeoffsError> {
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
    fn silhouette_error(&self, out: &RenderOutput) -> ErrorFigures {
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

/// The plot's axes: decades of time (x) and of mean error (y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotAxes {
    /// log10 of ms at the left and right edges.
    pub time_decades: (i32, i32),
    /// log10 of the mean error at the bottom and top edges.
    pub error_decades: (i32, i32),
}

/// Plotted errors below this are drawn on the bottom edge (the reference's 0).
const ERROR_FLOOR: f64 = 1e-6;

impl Tradeoffs {
    /// The decades the plot spans, from the measurements.
    pub fn plot_axes(&self) -> PlotAxes {
        let times: Vec<f64> = self
            .measurements
            .iter()
            .map(|m| m.timing.plotted_ms())
            .filter(|t| *t > 0.0)
            .collect();
        let errors: Vec<f64> = self
            .measurements
            .iter()
            .map(|m| m.error.map_or(ERROR_FLOOR, |e| e.mean.max(ERROR_FLOOR)))
            .filter(|e| e.is_finite())
            .collect();
        let span = |v: &[f64], default: (i32, i32)| {
            if v.is_empty() {
                return default;
            }
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
            (lo, hi.max(lo + 1))
        };
        PlotAxes {
            time_decades: span(&times, (-2, 4)),
            error_decades: span(&errors, (-6, 0)),
        }
    }

    /// The markdown table with a legend for the plot.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Device: {}\n", self.device);
        let _ = writeln!(
            s,
            "| group | choice | GPU timestamps, median (ms) | frame or CPU time, median (ms) | error mean | error max | within 1/255 | compared pixels | setup |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---|");
        let spread = |x: &Spread| {
            format!(
                "{:.3} ({:.3}..{:.3}, {} runs)",
                x.median_ms, x.min_ms, x.max_ms, x.runs
            )
        };
        for m in &self.measurements {
            let (stamps, frame) = match &m.timing {
                Timing::Gpu { timestamps, frame } => (
                    timestamps.as_ref().map_or("n/a".into(), spread),
                    format!("frame {}", spread(frame)),
                ),
                Timing::Cpu(x) => ("-".into(), format!("CPU {}", spread(x))),
            };
            let (mean, max, within, n) = match m.error {
                Some(e) => (
                    format!("{:.2e}", e.mean),
                    format!("{:.2e}", e.max),
                    format!("{:.2} %", e.within_1_255 * 100.0),
                    e.compared_pixels.to_string(),
                ),
                None => ("0 (exact)".into(), "0".into(), "100 %".into(), "-".into()),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {stamps} | {frame} | {mean} | {max} | {within} | {n} | {} |",
                m.group.describe(),
                m.choice,
                m.setup
            );
        }
        let axes = self.plot_axes();
        let _ = writeln!(
            s,
            "\nPlot: x is the frame (or CPU) time on a log scale from 10^{} to 10^{} ms, y the mean error on a \
             log scale from 10^{} to 10^{}; tick marks at each decade. Errors below {ERROR_FLOOR:e} \
             (the reference itself) sit on the bottom edge. Colours:",
            axes.time_decades.0, axes.time_decades.1, axes.error_decades.0, axes.error_decades.1
        );
        for g in Group::ALL {
            if self.measurements.iter().any(|m| m.group == g) {
                let _ = writeln!(s, "- {}: {}", g.colour_name(), g.describe());
            }
        }
        s
    }

    /// Error against time as a scatter plot, without text (the legend is in the
    /// markdown): log-log axes with a tick per decade, one filled square per
    /// choice, coloured by group.
    pub fn plot(&self) -> image::RgbImage {
        const W: u32 = 800;
        const H: u32 = 500;
        const MARGIN: u32 = 40;
        let mut img = image::RgbImage::from_pixel(W, H, image::Rgb([255, 255, 255]));
        let axes = self.plot_axes();
        let (x0, x1) = (MARGIN as f64, (W - MARGIN) as f64);
        let (y0, y1) = ((H - MARGIN) as f64, MARGIN as f64);
        let map = |v: f64, (lo, hi): (i32, i32), a: f64, b: f64| {
            a + (v.log10() - lo as f64) / (hi - lo) as f64 * (b - a)
        };
        let black = image::Rgb([0, 0, 0]);
        let grey = image::Rgb([225, 225, 225]);
        for d in axes.time_decades.0..=axes.time_decades.1 {
            let x = map(10f64.powi(d), axes.time_decades, x0, x1).round() as u32;
            for y in MARGIN..=H - MARGIN {
                img.put_pixel(x, y, grey);
            }
            for y in H - MARGIN..H - MARGIN + 6 {
                img.put_pixel(x, y, black);
            }
        }
        for d in axes.error_decades.0..=axes.error_decades.1 {
            let y = map(10f64.powi(d), axes.error_decades, y0, y1).round() as u32;
            for x in MARGIN..=W - MARGIN {
                img.put_pixel(x, y, grey);
            }
            for x in MARGIN - 6..MARGIN {
                img.put_pixel(x, y, black);
            }
        }
        for x in MARGIN..=W - MARGIN {
            img.put_pixel(x, H - MARGIN, black);
        }
        for y in MARGIN..=H - MARGIN {
            img.put_pixel(MARGIN, y, black);
        }
        for m in &self.measurements {
            let t = m.timing.plotted_ms();
            let e = m.error.map_or(ERROR_FLOOR, |e| e.mean.max(ERROR_FLOOR));
            if !(t > 0.0 && e.is_finite()) {
                continue;
            }
            let x = map(t, axes.time_decades, x0, x1).round() as i64;
            let y = map(e, axes.error_decades, y0, y1).round() as i64;
            let colour = image::Rgb(m.group.colour());
            for dy in -4..=4 {
                for dx in -4..=4 {
                    let (px, py) = (x + dx, y + dy);
                    if px >= 0 && py >= 0 && (px as u32) < W && (py as u32) < H {
                        img.put_pixel(px as u32, py as u32, colour);
                    }
                }
            }
        }
        img
    }

    /// Writes `dir/tradeoffs.md` and `dir/tradeoffs.png`; returns their paths.
    pub fn write(&self, dir: &Path) -> Result<(PathBuf, PathBuf), TradeoffsError> {
        std::fs::create_dir_all(dir).map_err(|e| TradeoffsError::Write {
            path: dir.to_path_buf(),
            reason: e.to_string(),
        })?;
        let md = dir.join("tradeoffs.md");
        let png = dir.join("tradeoffs.png");
        crate::output::save_bytes(&md, self.to_markdown().as_bytes())?;
        let plot = self.plot();
        let picture = crate::output::Picture::Rgb8 {
            width: plot.width(),
            height: plot.height(),
            data: plot.as_raw(),
        };
        crate::output::save(&png, &picture)?;
        Ok((md, png))
    }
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

    #[test]
    fn error_figures_count_pixels_within_one_step() {
        let e = ErrorFigures::of_errors(&[0.0, 0.5 / 255.0, 2.0 / 255.0, 0.1]);
        assert_eq!(e.compared_pixels, 4);
        assert_eq!(e.within_1_255, 0.5);
        assert_eq!(e.max, 0.1);
        assert!((e.mean - (2.5 / 255.0 + 0.1) / 4.0).abs() < 1e-15);
    }

    fn sample() -> Tradeoffs {
        let m = |group, t: f64, e: Option<f64>| Measurement {
            group,
            choice: format!("{group:?}"),
            setup: String::new(),
            timing: if group == Group::Reference {
                Timing::Cpu(Spread::of(vec![t]).unwrap())
            } else {
                Timing::Gpu {
                    timestamps: Spread::of(vec![t / 10.0]),
                    frame: Spread::of(vec![t]).unwrap(),
                }
            },
            error: e.map(|mean| ErrorFigures {
                compared_pixels: 10,
                mean,
                max: mean * 2.0,
                within_1_255: 0.5,
            }),
        };
        Tradeoffs {
            device: "test device".into(),
            measurements: vec![
                m(Group::Phong, 0.5, Some(1e-2)),
                m(Group::Msaa, 30.0, Some(2e-4)),
                m(Group::Reference, 800.0, None),
            ],
        }
    }

    #[test]
    fn the_plot_spans_whole_decades_around_every_point() {
        let axes = sample().plot_axes();
        assert_eq!(axes.time_decades, (-1, 3));
        assert_eq!(axes.error_decades, (-6, -2));
    }

    #[test]
    fn the_plot_draws_each_point_in_its_group_colour() {
        let t = sample();
        let img = t.plot();
        for g in [Group::Phong, Group::Msaa, Group::Reference] {
            let c = image::Rgb(g.colour());
            assert!(img.pixels().any(|p| *p == c), "{g:?}");
        }
        assert!(!img
            .pixels()
            .any(|p| *p == image::Rgb(Group::TorusGrid.colour())));
    }

    #[test]
    fn the_table_has_a_row_per_choice_and_names_the_device() {
        let md = sample().to_markdown();
        assert!(md.starts_with("Device: test device"));
        assert_eq!(md.lines().filter(|l| l.starts_with("| ")).count(), 1 + 3);
        assert!(md.contains("0 (exact)") && md.contains("CPU 800.000"));
        assert!(md.contains("- grey: f64 reference (CPU)"));
    }
}
