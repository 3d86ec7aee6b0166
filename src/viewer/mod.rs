//! The interactive viewer (`shadelab view`): a window that draws a shader pair on
//! a model through the runner, reloads the pair when its files change, and lets
//! the user cycle pairs, models and normal maps and tweak user parameters.
//!
//! In: a [`ViewerConfig`] (checked by the CLI). Out: frames in a window,
//! screenshots, diagnostics in the terminal. Refuses: nothing at run time that the
//! user can fix by editing: a pair that stops compiling keeps the last good
//! pipeline drawing and shows the failure in the title.
//!
//! This file is the app state: what is picked, the camera and light, the user
//! parameters, the title. It is pure logic; the window (`window`), the swapchain
//! (`swapchain`), live reload (`reload`), input (`controls`) and scripted input
//! (`script`) sit around it.

pub mod controls;
mod present;
pub use present::FrameTimes;
pub mod reload;
pub mod script;
pub mod swapchain;
pub mod window;

use crate::camera::{Light, OrbitCamera};
use crate::compiler::{CompilerKind, PairInterface, UniformSource};
use crate::interface::{GlslType, ScalarKind};
use controls::Action;
use glam::DVec3;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Everything the viewer needs, checked (the CLI builds it from flags).
#[derive(Debug, Clone)]
pub struct ViewerConfig {
    /// Where the pairs are cycled from (`--shader-dir`, default `glsl/`).
    pub shader_dir: PathBuf,
    /// The pair to open, a name of a pair in `shader_dir`.
    pub pair: String,
    /// Model names the user can cycle with M; `model` is picked first.
    pub models: Vec<String>,
    pub model: String,
    pub normal_maps: Vec<String>,
    pub normal_map: String,
    /// `--set NAME=VALUE` values, by name.
    pub overrides: BTreeMap<String, Vec<f64>>,
    pub camera: OrbitCamera,
    pub light: Light,
    pub background: [f32; 3],
    /// 1 or 4 samples per pixel.
    pub msaa: u32,
    /// Initial inner size of the window in pixels.
    pub size: (u32, u32),
    /// Draw this many frames, then close (`--frames`).
    pub frames: Option<u64>,
    /// Write the last frame drawn here when the viewer ends after `--frames`.
    pub screenshot: Option<PathBuf>,
    /// Where S / F12 screenshots go; numbered by frame.
    pub screenshot_dir: PathBuf,
    pub script: Vec<script::Command>,
    /// Validation layers on; any message fails the run.
    pub validation: bool,
    pub vsync: bool,
    pub device: Option<usize>,
    /// Print `reload latency: X ms` when a reloaded pipeline is first drawn.
    pub report_latency: bool,
    /// How long a frame may take before the device is given up (`--timeout`).
    pub fence_timeout: Duration,
    /// How pairs are compiled (which compilers, the cache).
    pub compile: crate::compiler::CompileOptions,
}

impl ViewerConfig {
    fn initial_state(&self) -> ViewerState {
        let pairs = pairs_in(&self.shader_dir);
        ViewerState::new(
            Choice::new(pairs, self.pair.clone()),
            Choice::new(self.models.clone(), self.model.clone()),
            Choice::new(self.normal_maps.clone(), self.normal_map.clone()),
            self.camera,
            self.light,
            self.overrides.clone(),
        )
    }

    /// The vertex and fragment file of pair `name` in the shader folder, as
    /// `compiler::discover` names them (the course's `vsNAME.txt` when the pair
    /// is gone, so its return is still noticed).
    fn pair_files(&self, name: &str) -> [PathBuf; 2] {
        crate::compiler::discover::pairs_in(&self.shader_dir)
            .ok()
            .and_then(|pairs| pairs.into_iter().find(|p| p.name == name))
            .map(|p| [p.vertex, p.fragment])
            .unwrap_or_else(|| {
                [
                    self.shader_dir.join(format!("vs{name}.txt")),
                    self.shader_dir.join(format!("fs{name}.txt")),
                ]
            })
    }
}

/// The name an S / F12 screenshot of `pair` on `model` is saved under:
/// `PAIR-MODEL`, written as `PAIR-MODEL.png`, or `-1`, `-2`, ... when taken, so
/// no file is ever replaced (the policy of the default command's PNG,
/// `crate::output::write_new`).
pub fn screenshot_stem(pair: &str, model: &str) -> String {
    let model = Path::new(model)
        .file_stem()
        .map_or_else(|| model.to_string(), |s| s.to_string_lossy().into_owned());
    format!("{pair}-{model}")
}

/// Why the current pair could not be loaded; the last good one keeps drawing.
#[derive(Debug, thiserror::Error)]
pub enum PairLoadError {
    #[error(transparent)]
    Discover(#[from] crate::compiler::discover::DiscoverError),
    #[error(transparent)]
    Compile(#[from] crate::compiler::CompileFailure),
}

impl PairLoadError {
    /// What the terminal shows, as every command prints it.
    pub fn printed(&self) -> String {
        match self {
            PairLoadError::Discover(e) => format!("error: {e}\n"),
            PairLoadError::Compile(failure) => failure.printed(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error("cannot open a window: {0}")]
    NoDisplay(String),
    #[error(transparent)]
    Swapchain(#[from] swapchain::SwapchainError),
    #[error(transparent)]
    Watch(#[from] reload::ReloadError),
    #[error("Vulkan: {0}")]
    Vulkan(String),
    /// The runner refused or failed (no device, a size over the limits, a lost
    /// device after an endless loop).
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// The model or normal map given on the command line does not load.
    #[error("{0}")]
    Scene(String),
    #[error("no frame has been drawn yet, so there is nothing to write")]
    NothingDrawn,
    #[error("script: {0}")]
    Script(String),
    #[error("the validation layer reported {} message(s):\n{}", .0.len(), .0.join("\n"))]
    Validation(Vec<String>),
}

/// What a viewer run did, for the CLI and the benchmark.
#[derive(Debug, Clone, Default)]
pub struct ViewerOutcome {
    pub frames: u64,
    /// Save-to-first-frame latency of each reload that compiled.
    pub reload_latencies: Vec<Duration>,
    /// Time between consecutive frames (with `report_latency` only).
    pub frame_times: Vec<Duration>,
    /// The parts of each of those frames.
    pub frame_parts: Vec<FrameTimes>,
}

/// Whether a window can probably be opened: on Linux and the BSDs when
/// `WAYLAND_DISPLAY` or `DISPLAY` names a display whose socket exists (a remote
/// `host:0` display is trusted); on Windows and macOS always (the desktop is the
/// display). The default command opens the viewer when this holds, else renders
/// a PNG.
pub fn display_available() -> bool {
    if cfg!(any(target_os = "windows", target_os = "macos")) {
        return true;
    }
    let set = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(wayland) = set("WAYLAND_DISPLAY") {
        let path = Path::new(&wayland);
        let socket = if path.is_absolute() {
            path.to_path_buf()
        } else {
            match set("XDG_RUNTIME_DIR") {
                Some(dir) => Path::new(&dir).join(path),
                None => path.to_path_buf(),
            }
        };
        if socket.exists() {
            return true;
        }
    }
    match set("DISPLAY").and_then(|d| d.into_string().ok()) {
        Some(display) => x11_display_reachable(&display),
        None => false,
    }
}

/// `:N` and `unix:N` are local sockets that must exist; anything with a host
/// name is a network display, tried by the window itself.
fn x11_display_reachable(display: &str) -> bool {
    let (host, rest) = display.rsplit_once(':').unwrap_or((display, ""));
    let number = rest.split('.').next().unwrap_or("");
    if number.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    if host.is_empty() || host == "unix" {
        Path::new(&format!("/tmp/.X11-unix/X{number}")).exists()
    } else {
        true
    }
}

/// The closest the camera may come (the model fills the unit sphere) and the
/// farthest it may go.
pub const DISTANCE_RANGE: (f64, f64) = (1.2, 100.0);
/// Elevation limit in degrees, for the camera and the light, so the orbit never
/// flips over the pole.
pub const MAX_ELEVATION_DEG: f64 = 89.0;

/// A list the user cycles through with a key, wrapping at both ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice<T> {
    items: Vec<T>,
    index: usize,
}

impl<T: PartialEq> Choice<T> {
    /// A choice of `items` with `current` picked; `current` is added first when
    /// the list lacks it (a file given on the command line outside the folder).
    pub fn new(mut items: Vec<T>, current: T) -> Self {
        let index = match items.iter().position(|i| *i == current) {
            Some(i) => i,
            None => {
                items.insert(0, current);
                0
            }
        };
        Choice { items, index }
    }

    pub fn current(&self) -> &T {
        &self.items[self.index]
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Moves `steps` along the list (negative goes back); returns whether the
    /// pick changed.
    pub fn cycle(&mut self, steps: i32) -> bool {
        let n = self.items.len() as i64;
        let next = (self.index as i64 + steps as i64).rem_euclid(n) as usize;
        let changed = next != self.index;
        self.index = next;
        changed
    }
}

/// A user parameter of the current pair and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub ty: GlslType,
    /// Scalar components, column-major, as the runner fills them.
    pub value: Vec<f64>,
    /// How far one `[` or `]` moves a float component: fixed for the
    /// parameter, so the two keys undo each other and values pass through 0.
    pub increment: f64,
}

impl Parameter {
    /// A parameter starting at `value`, stepped by about a tenth of its largest
    /// component, rounded to 1, 2 or 5 times a power of ten (0.1 from zero):
    /// a specular exponent of 64 moves by 5, a roughness of 0.3 by 0.02.
    pub fn new(name: &str, ty: GlslType, value: Vec<f64>) -> Parameter {
        let size = value.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Parameter {
            name: name.to_string(),
            ty,
            increment: nice_increment(size / 10.0),
            value,
        }
    }

    /// One `]` (+1) or `[` (-1) step: floats move by the fixed increment,
    /// integers move by one, bools toggle.
    pub fn step(&mut self, dir: i32) {
        let dir = dir.signum() as f64;
        let kind = self.ty.scalar_kind();
        let inc = self.increment;
        for v in &mut self.value {
            *v = match kind {
                ScalarKind::Float => {
                    // A value on the grid of multiples stays exactly on it, so
                    // no drift accumulates and zero is reached exactly (`+ 0.0`
                    // turns -0 into 0); one off the grid moves by `inc`.
                    let next = *v + dir * inc;
                    let k = (next / inc).round();
                    if (next / inc - k).abs() < 1e-6 {
                        k * inc + 0.0
                    } else {
                        next
                    }
                }
                ScalarKind::Int => *v + dir,
                ScalarKind::UInt => (*v + dir).max(0.0),
                ScalarKind::Bool => {
                    if *v != 0.0 {
                        0.0
                    } else {
                        1.0
                    }
                }
            };
        }
    }

    /// `name = value` for the title; vectors as `(a, b, c)`.
    pub fn display(&self) -> String {
        let fmt = |v: f64| match self.ty.scalar_kind() {
            ScalarKind::Float => format!("{}", (v * 1000.0).round() / 1000.0),
            ScalarKind::Bool => (v != 0.0).to_string(),
            _ => format!("{v}"),
        };
        let parts: Vec<String> = self.value.iter().map(|v| fmt(*v)).collect();
        if parts.len() == 1 {
            format!("{} = {}", self.name, parts[0])
        } else {
            format!("{} = ({})", self.name, parts.join(", "))
        }
    }
}

/// 1, 2 or 5 times a power of ten, the nearest at or below `x`; 0.1 for 0.
fn nice_increment(x: f64) -> f64 {
    if !(x.is_finite() && x > 1e-9) {
        return 0.1;
    }
    let decade = 10f64.powf(x.log10().floor());
    let m = x / decade;
    let nice = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    nice * decade
}

/// What the window must do after the state took an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Only the camera, light or a parameter value changed: draw the next frame.
    Redraw,
    /// Recompile the current pair (and watch its files when the pair changed).
    LoadPair,
    LoadModel,
    LoadNormalMap,
    Screenshot,
    PrintKeymap,
    Quit,
}

/// How the last compile of the current pair went.
#[derive(Debug, Clone, PartialEq)]
pub enum PairStatus {
    /// Not compiled yet.
    Pending,
    /// Drawing this compiler's SPIR-V.
    Good(CompilerKind),
    /// The last reload failed (first line of the diagnostics); still drawing the
    /// last good pipeline when there is one.
    Failed {
        message: String,
        drawing: Option<CompilerKind>,
    },
}

/// The app state: everything the title shows and the frames depend on, apart
/// from the GPU objects.
#[derive(Debug, Clone)]
pub struct ViewerState {
    pub pairs: Choice<String>,
    pub models: Choice<String>,
    pub normal_maps: Choice<String>,
    pub camera: OrbitCamera,
    pub light: Light,
    home: (OrbitCamera, Light),
    parameters: Vec<Parameter>,
    picked: Option<usize>,
    /// Values the user set (`--set` or `[`/`]`) by name, kept across reloads and
    /// pair switches, so nothing typed is lost.
    overrides: BTreeMap<String, Vec<f64>>,
    pub status: PairStatus,
    /// The time to draw and present the last frame.
    pub frame_time: Option<Duration>,
    /// The pair reads `time`, so its picture changes every frame.
    animated: bool,
}

impl ViewerState {
    pub fn new(
        pairs: Choice<String>,
        models: Choice<String>,
        normal_maps: Choice<String>,
        camera: OrbitCamera,
        light: Light,
        overrides: BTreeMap<String, Vec<f64>>,
    ) -> Self {
        ViewerState {
            pairs,
            models,
            normal_maps,
            camera,
            light,
            home: (camera, light),
            parameters: Vec::new(),
            picked: None,
            overrides,
            status: PairStatus::Pending,
            frame_time: None,
            animated: false,
        }
    }

    /// Applies a user action and says what the window must do about it.
    pub fn apply(&mut self, action: Action) -> Effect {
        match action {
            Action::Reload => Effect::LoadPair,
            Action::CyclePair(d) => changed(self.pairs.cycle(d), Effect::LoadPair),
            Action::CycleModel(d) => changed(self.models.cycle(d), Effect::LoadModel),
            Action::CycleNormalMap(d) => changed(self.normal_maps.cycle(d), Effect::LoadNormalMap),
            Action::CycleParameter(d) => {
                let n = self.parameters.len() as i64;
                if n > 0 {
                    let start = self.picked.map_or(if d > 0 { -1 } else { 0 }, |p| p as i64);
                    self.picked = Some((start + d as i64).rem_euclid(n) as usize);
                }
                Effect::Redraw
            }
            Action::StepParameter(d) => {
                if let Some(p) = self.picked.and_then(|i| self.parameters.get_mut(i)) {
                    p.step(d);
                    self.overrides.insert(p.name.clone(), p.value.clone());
                }
                Effect::Redraw
            }
            Action::ResetView => {
                (self.camera, self.light) = self.home;
                Effect::Redraw
            }
            Action::Screenshot => Effect::Screenshot,
            Action::PrintKeymap => Effect::PrintKeymap,
            Action::Orbit {
                azimuth_deg,
                elevation_deg,
            } => {
                self.camera.azimuth_deg = (self.camera.azimuth_deg + azimuth_deg) % 360.0;
                self.camera.elevation_deg = (self.camera.elevation_deg + elevation_deg)
                    .clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
                Effect::Redraw
            }
            Action::MoveLight {
                azimuth_deg,
                elevation_deg,
            } => {
                self.light = orbit_light(self.light, azimuth_deg, elevation_deg);
                Effect::Redraw
            }
            Action::Zoom(factor) => {
                self.camera.distance =
                    (self.camera.distance * factor).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
                Effect::Redraw
            }
            Action::Quit => Effect::Quit,
        }
    }

    /// After a good compile: the pair's user parameters, with the values the
    /// user set kept where the name still exists, else the shader's defaults.
    /// The picked parameter stays picked when the new pair has it too.
    pub fn set_interface(&mut self, interface: &PairInterface) {
        let picked_name = self.picked_parameter().map(|p| p.name.clone());
        self.parameters = interface
            .uniform_block
            .iter()
            .flat_map(|b| &b.members)
            .filter(|m| m.source == UniformSource::User && m.ty.columns() == 1)
            .map(|m| {
                let n = m.ty.components();
                let value = match self.overrides.get(&m.name) {
                    Some(v) if v.len() == n => v.clone(),
                    _ => m.default.clone().unwrap_or_else(|| vec![0.0; n]),
                };
                Parameter::new(&m.name, m.ty, value)
            })
            .collect();
        self.picked =
            picked_name.and_then(|name| self.parameters.iter().position(|p| p.name == name));
        self.animated = interface
            .uniform_block
            .iter()
            .flat_map(|b| &b.members)
            .any(|m| m.name == "time");
        self.status = PairStatus::Good(interface.compiler);
    }

    /// Whether the picture changes by itself (the pair reads `time`), so frames
    /// must keep coming even when nothing else changes.
    pub fn animated(&self) -> bool {
        self.animated
    }

    /// After a failed compile: the failure, and whether a last good pipeline
    /// still draws.
    pub fn set_failure(&mut self, message: String) {
        let drawing = match &self.status {
            PairStatus::Good(k) => Some(*k),
            PairStatus::Failed { drawing, .. } => *drawing,
            PairStatus::Pending => None,
        };
        self.status = PairStatus::Failed { message, drawing };
    }

    /// A new pair is being loaded: its parameters are not known until it compiles.
    pub fn forget_pipeline(&mut self) {
        self.status = PairStatus::Pending;
    }

    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    pub fn picked_parameter(&self) -> Option<&Parameter> {
        self.picked.and_then(|i| self.parameters.get(i))
    }

    /// The user values to draw with: every parameter's current value, and the
    /// overrides for names this pair may not have (the runner ignores those).
    pub fn user_values(&self) -> BTreeMap<String, Vec<f64>> {
        self.parameters
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect()
    }

    /// The window title: pair, compiler, model, normal map, picked parameter,
    /// frame time, and a failed reload.
    pub fn title(&self) -> String {
        let compiler = |k: &CompilerKind| match k {
            CompilerKind::Naga => "naga",
            CompilerKind::Glslang => "glslang",
        };
        let mut parts = vec![match &self.status {
            PairStatus::Pending => format!("{} (compiling)", self.pairs.current()),
            PairStatus::Good(k) => format!("{} [{}]", self.pairs.current(), compiler(k)),
            PairStatus::Failed {
                drawing: Some(k), ..
            } => format!("{} [{}, last good]", self.pairs.current(), compiler(k)),
            PairStatus::Failed { drawing: None, .. } => {
                format!("{} [nothing to draw]", self.pairs.current())
            }
        }];
        parts.push(self.models.current().clone());
        parts.push(format!("normal map {}", self.normal_maps.current()));
        if let Some(p) = self.picked_parameter() {
            parts.push(p.display());
        }
        if let Some(t) = self.frame_time {
            parts.push(format!("{:.1} ms", t.as_secs_f64() * 1e3));
        }
        // A failure comes first: window managers cut long titles at the end,
        // and the file:line:column is what the student needs to see.
        match &self.status {
            PairStatus::Failed { message, .. } => {
                format!("RELOAD FAILED: {message} | shadelab: {}", parts.join(" | "))
            }
            _ => format!("shadelab: {}", parts.join(" | ")),
        }
    }
}

fn changed(did: bool, effect: Effect) -> Effect {
    if did {
        effect
    } else {
        Effect::Redraw
    }
}

/// Turns the light around the world's Y axis and up or down, keeping its
/// distance from the model's centre (the origin).
fn orbit_light(light: Light, azimuth_deg: f64, elevation_deg: f64) -> Light {
    let p = light.position();
    let r = p.length();
    if r == 0.0 {
        return light;
    }
    let azimuth = p.x.atan2(p.z) + azimuth_deg.to_radians();
    let max = MAX_ELEVATION_DEG.to_radians();
    let elevation =
        ((p.y / r).clamp(-1.0, 1.0).asin() + elevation_deg.to_radians()).clamp(-max, max);
    let q = DVec3::new(
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
        elevation.cos() * azimuth.cos(),
    ) * r;
    Light {
        position: q.to_array(),
    }
}

/// The pairs TAB cycles: every complete pair in `dir`, as
/// `compiler::discover` finds them for every command.
pub fn pairs_in(dir: &Path) -> Vec<String> {
    crate::compiler::discover::pairs_in(dir)
        .map(|pairs| pairs.into_iter().map(|p| p.name).collect())
        .unwrap_or_default()
}

/// The models M cycles: the built-ins, then the OBJ files in `dir`.
pub fn models_in(dir: &Path) -> Vec<String> {
    let mut all: Vec<String> = crate::model::BUILTIN_MODELS
        .iter()
        .map(|s| s.to_string())
        .collect();
    let found: Vec<String> = file_names(dir, "obj")
        .filter(|n| !all.contains(n))
        .collect();
    all.extend(found);
    all
}

/// The normal maps N cycles: the built-ins, then the PNG files in `dir`, but
/// not the pictures shadelab writes there itself (`PAIR-MODEL.png`,
/// `PAIR-MODEL-1.png`, `SCENE-reference.png`, ...: a name that starts with a
/// pair of `pairs` and a dash).
pub fn normal_maps_in(dir: &Path, pairs: &[String]) -> Vec<String> {
    let ours = |name: &str| {
        let lower = name.to_lowercase();
        pairs
            .iter()
            .any(|p| lower.starts_with(&format!("{}-", p.to_lowercase())))
    };
    let mut all: Vec<String> = crate::normal_map::BUILTIN_NORMAL_MAPS
        .iter()
        .map(|s| s.to_string())
        .collect();
    all.extend(file_names(dir, "png").filter(|n| !ours(n)));
    all
}

fn file_names(dir: &Path, ext: &str) -> impl Iterator<Item = String> {
    files_with_extension(dir, ext)
        .into_iter()
        .filter_map(|p| p.file_name()?.to_str().map(str::to_owned))
}

/// The shader folder and pair name for `SHADER` as typed: a problem name
/// (case-insensitive) of a pair in `shader_dir`, or a path to either file of a
/// pair (`compiler::discover::find_pair`, which lists the pairs and suggests the
/// closest for an unknown name).
pub fn resolve_pair(shader_dir: &Path, shader: &str) -> Result<(PathBuf, String), String> {
    let pair =
        crate::compiler::discover::find_pair(shader_dir, shader).map_err(|e| e.to_string())?;
    let dir = match pair.vertex.path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, pair.name))
}

/// The files in `dir` whose extension is `ext` (case-insensitive), sorted.
pub fn files_with_extension(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext))
        })
        .collect();
    files.sort();
    files
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::{FragmentOutput, UniformBlock, UniformMember};

    fn state() -> ViewerState {
        ViewerState::new(
            Choice::new(vec!["Phong_a".into(), "Phong_b".into()], "Phong_b".into()),
            Choice::new(vec!["bunny.obj".into(), "cube".into()], "bunny.obj".into()),
            Choice::new(vec!["flat".into()], "flat".into()),
            OrbitCamera::default(),
            Light::default(),
            BTreeMap::new(),
        )
    }

    fn interface(members: &[(&str, GlslType, UniformSource, Option<Vec<f64>>)]) -> PairInterface {
        PairInterface {
            vertex_inputs: vec![],
            varyings: vec![],
            uniform_block: Some(UniformBlock {
                set: 0,
                binding: 0,
                size: 256,
                members: members
                    .iter()
                    .map(|(name, ty, source, default)| UniformMember {
                        name: name.to_string(),
                        ty: *ty,
                        offset: 0,
                        source: *source,
                        default: default.clone(),
                    })
                    .collect(),
            }),
            textures: vec![],
            fragment_output: FragmentOutput {
                name: "fragColor".into(),
                ty: GlslType::Vec4,
            },
            compiler: CompilerKind::Naga,
            fallback_reason: None,
        }
    }

    #[test]
    fn choice_wraps_both_ways_and_adds_a_missing_current() {
        let mut c = Choice::new(vec![1, 2, 3], 3);
        assert!(c.cycle(1));
        assert_eq!(*c.current(), 1);
        c.cycle(-2);
        assert_eq!(*c.current(), 2);
        let mut single = Choice::new(vec![], 7);
        assert_eq!((single.len(), *single.current()), (1, 7));
        assert!(!single.cycle(1), "one item: cycling changes nothing");
    }

    #[test]
    fn cycling_keys_ask_for_the_right_loads() {
        let mut s = state();
        assert_eq!(s.apply(Action::CyclePair(1)), Effect::LoadPair);
        assert_eq!(s.pairs.current(), "Phong_a");
        assert_eq!(s.apply(Action::CycleModel(-1)), Effect::LoadModel);
        assert_eq!(s.models.current(), "cube");
        assert_eq!(
            s.apply(Action::CycleNormalMap(1)),
            Effect::Redraw,
            "a single normal map has nothing to load"
        );
        assert_eq!(s.apply(Action::Reload), Effect::LoadPair);
    }

    #[test]
    fn orbit_clamps_elevation_zoom_clamps_distance_and_reset_restores() {
        let mut s = state();
        s.apply(Action::Orbit {
            azimuth_deg: 30.0,
            elevation_deg: 500.0,
        });
        assert_eq!(s.camera.elevation_deg, MAX_ELEVATION_DEG);
        assert_eq!(s.camera.azimuth_deg, 30.0);
        for _ in 0..100 {
            s.apply(Action::Zoom(0.5));
        }
        assert_eq!(s.camera.distance, DISTANCE_RANGE.0);
        s.apply(Action::MoveLight {
            azimuth_deg: 45.0,
            elevation_deg: 0.0,
        });
        assert_ne!(s.light, Light::default());
        s.apply(Action::ResetView);
        assert_eq!(
            (s.camera, s.light),
            (OrbitCamera::default(), Light::default())
        );
    }

    #[test]
    fn the_light_turns_around_the_model_at_its_distance() {
        let l = Light {
            position: [0.0, 0.0, 5.0],
        };
        let turned = orbit_light(l, 90.0, 0.0).position();
        assert!(
            (turned - DVec3::new(5.0, 0.0, 0.0)).length() < 1e-9,
            "{turned}"
        );
        let up = orbit_light(l, 0.0, 1000.0).position();
        assert!((up.length() - 5.0).abs() < 1e-9);
        assert!((up.y / 5.0 - MAX_ELEVATION_DEG.to_radians().sin()).abs() < 1e-9);
    }

    #[test]
    fn parameters_step_pick_and_survive_a_reload() {
        let mut s = state();
        let iface = interface(&[
            (
                "ModelViewProjection",
                GlslType::Mat4,
                UniformSource::Framework,
                None,
            ),
            (
                "shininess",
                GlslType::Float,
                UniformSource::User,
                Some(vec![64.0]),
            ),
            ("steps", GlslType::Int, UniformSource::User, Some(vec![3.0])),
            ("tint", GlslType::Vec3, UniformSource::User, None),
        ]);
        s.set_interface(&iface);
        let names: Vec<_> = s.parameters().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["shininess", "steps", "tint"]);
        assert!(!s.animated(), "no `time` uniform");
        assert_eq!(
            s.parameters()[2].value,
            vec![0.0; 3],
            "no initialiser: zero"
        );

        s.apply(Action::StepParameter(1));
        assert_eq!(s.parameters()[0].value, vec![64.0], "nothing picked yet");
        s.apply(Action::CycleParameter(1));
        assert_eq!(s.picked_parameter().unwrap().name, "shininess");
        s.apply(Action::StepParameter(1));
        assert!((s.picked_parameter().unwrap().value[0] - 69.0).abs() < 1e-9);
        assert!(s.title().contains("shininess = 69"), "{}", s.title());
        s.apply(Action::CycleParameter(1));
        s.apply(Action::StepParameter(-1));
        assert_eq!(s.picked_parameter().unwrap().value, vec![2.0]);

        s.set_interface(&iface);
        assert_eq!(s.picked_parameter().unwrap().name, "steps");
        assert!((s.user_values()["shininess"][0] - 69.0).abs() < 1e-9);
        assert_eq!(s.user_values()["steps"], vec![2.0]);
        assert!(!s.user_values().contains_key("ModelViewProjection"));
    }

    #[test]
    fn command_line_values_override_defaults_when_the_size_fits() {
        let mut s = state();
        s.overrides.insert("shininess".into(), vec![8.0]);
        s.overrides.insert("tint".into(), vec![1.0]);
        s.set_interface(&interface(&[
            (
                "shininess",
                GlslType::Float,
                UniformSource::User,
                Some(vec![64.0]),
            ),
            (
                "tint",
                GlslType::Vec3,
                UniformSource::User,
                Some(vec![0.5; 3]),
            ),
        ]));
        assert_eq!(s.user_values()["shininess"], vec![8.0]);
        assert_eq!(s.user_values()["tint"], vec![0.5; 3]);
    }

    #[test]
    fn parameter_steps_suit_their_type() {
        let mut p = Parameter::new("m", GlslType::Float, vec![0.0]);
        p.step(1);
        assert!((p.value[0] - 0.1).abs() < 1e-12);
        let mut neg = Parameter::new("k", GlslType::Float, vec![-2.0]);
        neg.step(1);
        assert!(
            (neg.value[0] + 1.8).abs() < 1e-12,
            "raising a negative goes up: {:?}",
            neg.value
        );
        let mut u = Parameter::new("n", GlslType::UInt, vec![0.0]);
        u.step(-1);
        assert_eq!(u.value, vec![0.0]);
        let mut b = Parameter::new("on", GlslType::Bool, vec![1.0]);
        b.step(1);
        assert_eq!(b.display(), "on = false");
    }

    #[test]
    fn the_step_keys_undo_each_other_and_pass_through_zero() {
        let mut p = Parameter::new("rho", GlslType::Float, vec![0.8]);
        assert!((p.increment - 0.05).abs() < 1e-12, "{}", p.increment);
        let start = p.value.clone();
        p.step(1);
        p.step(-1);
        assert_eq!(p.value, start, "] then [ is where it started");
        let mut off = Parameter::new("x", GlslType::Float, vec![0.37]);
        off.step(1);
        off.step(-1);
        assert!((off.value[0] - 0.37).abs() < 1e-12, "{:?}", off.value);
        let mut q = Parameter::new("a", GlslType::Float, vec![0.1]);
        q.step(-1);
        assert_eq!(q.value, vec![0.09]);
        for _ in 0..9 {
            q.step(-1);
        }
        assert_eq!(q.value, vec![0.0]);
        assert_eq!(q.display(), "a = 0", "never -0");
        q.step(-1);
        assert!(q.value[0] < 0.0, "through zero: {:?}", q.value);
        let shiny = Parameter::new("shininess", GlslType::Float, vec![64.0]);
        assert_eq!(shiny.increment, 5.0);
    }

    #[test]
    fn title_shows_pair_compiler_model_map_time_and_failure() {
        let mut s = state();
        assert!(s.title().contains("Phong_b (compiling)"));
        s.set_interface(&interface(&[(
            "time",
            GlslType::Float,
            UniformSource::Framework,
            None,
        )]));
        assert!(s.animated());
        s.frame_time = Some(Duration::from_micros(16_700));
        let t = s.title();
        for part in ["Phong_b [naga]", "bunny.obj", "normal map flat", "16.7 ms"] {
            assert!(t.contains(part), "{part} in {t}");
        }
        s.set_failure("fsPhong_b.txt:12:5: expected `;`".into());
        let t = s.title();
        assert!(
            t.contains("[naga, last good]") && t.contains("RELOAD FAILED: fsPhong_b.txt:12:5"),
            "{t}"
        );
        s.forget_pipeline();
        s.set_failure("broken".into());
        assert!(s.title().contains("[nothing to draw]"));
    }

    #[test]
    fn x11_display_names_are_checked_for_a_local_socket() {
        assert!(!x11_display_reachable(""));
        assert!(!x11_display_reachable(":"));
        assert!(!x11_display_reachable(":x"));
        assert!(!x11_display_reachable(":98765"), "no such socket");
        assert!(
            x11_display_reachable("remote.example:0.0"),
            "network displays are tried"
        );
    }

    #[test]
    fn screenshots_are_named_after_the_pair_and_the_model_file() {
        assert_eq!(
            screenshot_stem("Phong_b", "models/bunny.obj"),
            "Phong_b-bunny"
        );
        assert_eq!(screenshot_stem("UV", "uv-torus"), "UV-uv-torus");
    }

    #[test]
    fn pairs_are_found_only_when_both_files_exist() {
        let dir = tempfile::tempdir().unwrap();
        for f in [
            "vsB.txt",
            "fsB.txt",
            "vsa.txt",
            "fsa.txt",
            "vsLonely.txt",
            "notes.txt",
            "fsB.txt~",
            "vsC.txt.orig",
            "fsC.txt",
        ] {
            std::fs::write(dir.path().join(f), "").unwrap();
        }
        assert_eq!(pairs_in(dir.path()), ["a", "B"]);
        assert!(pairs_in(Path::new("/nonexistent")).is_empty());
        std::fs::write(dir.path().join("m.OBJ"), "").unwrap();
        assert_eq!(files_with_extension(dir.path(), "obj").len(), 1);
    }

    #[test]
    fn the_viewers_own_screenshots_are_not_offered_as_normal_maps() {
        let dir = tempfile::tempdir().unwrap();
        for f in [
            "bumps.png",
            "Phong_b-bunny.png",
            "phong_b-cube-2.png",
            "Toon-x.png",
        ] {
            std::fs::write(dir.path().join(f), "").unwrap();
        }
        let maps = normal_maps_in(dir.path(), &["Phong_b".to_string(), "Toon".to_string()]);
        assert_eq!(maps, ["flat", "bumpy", "bricks", "bumps.png"]);
    }
}
