//! The interactive viewer (`shadelab view`): a window that draws a shader pair on
//! a model through the runner, reloads the pair when its files change, and lets
//! the user cycle pairs, models and normal maps and tweak user parameters.
//!
//! In: a [`ViewerConfig`] (checked by the CLI). Out: frames in a window,
//! screenshots, diagnostics in the terminal. Refuses: nothing at run time that the
//! user can fix by editing: a pair that stops compiling keeps the last good
//! pipeline drawing and shows the failure in the title, and one whose frame runs
//! past `--timeout` (an endless loop) costs its device and window, not the
//! viewer: a new window and device draw the last good pair again (`window`).
//!
//! This file is the app state: what is picked, the camera and light, the user
//! parameters, the title. It is pure logic; the window (`window`), the swapchain
//! (`swapchain`), live reload (`reload`), input (`controls`) and scripted input
//! (`script`) sit around it.

pub mod controls;
mod frame;
mod present;
pub use present::FrameTimes;
pub mod reload;
pub mod script;
mod state;
pub use state::{
    Choice, Effect, PairStatus, Parameter, ViewerState, DISTANCE_RANGE, MAX_ELEVATION_DEG,
};
pub mod swapchain;
pub mod window;

use crate::camera::{Light, OrbitCamera};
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

/// Where a frame that never finished probably loops: the file of the pair
/// saved last (`fsPhong_b.txt`) and the line of its first loop, if it has one.
/// A guess, so the title writes it `fsPhong_b.txt:9?`. `None` when neither file
/// exists.
pub fn loop_location(files: &[PathBuf; 2]) -> Option<(String, Option<usize>)> {
    let modified = |p: &&PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let file = files.iter().filter(|p| p.is_file()).max_by_key(modified)?;
    let name = file.file_name()?.to_string_lossy().into_owned();
    let line = crate::input::read_text(file, crate::input::Kind::Shader)
        .ok()
        .and_then(|source| first_loop_line(&source));
    Some((name, line))
}

/// The 1-based line of the first `for`, `while` or `do` in GLSL `source`,
/// outside comments.
pub fn first_loop_line(source: &str) -> Option<usize> {
    let mut in_block = false;
    for (index, line) in source.lines().enumerate() {
        // The line without its comments, a comment counting as a space.
        let mut code = String::new();
        let mut rest = line;
        while !rest.is_empty() {
            if in_block {
                let Some(end) = rest.find("*/") else { break };
                rest = &rest[end + 2..];
                in_block = false;
                code.push(' ');
            } else if let Some(at) = rest.find('/') {
                code.push_str(&rest[..at]);
                let after = &rest[at..];
                if after.starts_with("//") {
                    break;
                } else if let Some(inside) = after.strip_prefix("/*") {
                    in_block = true;
                    rest = inside;
                } else {
                    code.push('/');
                    rest = &after[1..];
                }
            } else {
                code.push_str(rest);
                break;
            }
        }
        let is_loop = code
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .any(|word| matches!(word, "for" | "while" | "do"));
        if is_loop {
            return Some(index + 1);
        }
    }
    None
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
    /// The runner refused or failed (no device, a size over the limits, no new
    /// device after an endless loop abandoned the last one).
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
mod tests;
