//! The GPU side of the window: the runner's [`Renderer`] draws each frame exactly
//! as `shadelab render` would, and the frame loop copies the picture into a
//! swapchain image and presents it.
//!
//! In: the viewer's config and state, the window. Out: presented frames, the
//! last frame for screenshots (written by the same `RenderOutput::write_png`), the
//! reload diagnostics, the validation messages at close. Refuses: a device that
//! cannot present to the window.
//!
//! Each frame goes through the runner's [`Renderer::record_live`]: the same
//! pipeline, binding and RGBA32F target as `shadelab render`, kept from frame to
//! frame, and the picture is blitted into the swapchain image on the GPU in the
//! same submission. The blit converts to the swapchain's 8-bit UNORM the way the
//! PNG writer does (clamped to [0, 1], no sRGB encoding), so the window shows the
//! very numbers `render` writes; a screenshot reads the float target back and goes
//! through `RenderOutput::write_png`. The frame's own Vulkan objects and the
//! blit, submit and fence wait are in `frame`.

use super::PairLoadError;
use crate::output::Destination;
use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::window::Window;

use super::frame::{
    record_copy_to_swapchain, restart_recording, submit_and_wait, vk_err, FrameSync,
};
use super::swapchain::{self, Presented, Surface, Swapchain, DEVICE_EXTENSIONS};
use super::{ViewerConfig, ViewerError, ViewerState};
use crate::compiler::{self, diagnostic, CompiledPair};
use crate::gpu::device::Device;
use crate::model::{self, Mesh, ModelOptions};
use crate::normal_map::{self, NormalMap};
use crate::render::{self, LiveTarget, RenderSettings, Renderer, RendererOptions};

pub struct WindowGpu {
    // Drop order: the swapchain, then the surface made for it (both in `Drop`),
    // then the fields in order: what draws into the window (sync, the live
    // target) before the renderer (which owns the device and instance), the
    // window last. After a frame past the limit the swapchain, the surface and
    // the window are leaked instead (see `Drop`).
    swapchain: Option<Swapchain>,
    /// The window size the swapchain was built for: a new size rebuilds it.
    built_for: (u32, u32),
    recreate: bool,
    sync: FrameSync,
    /// The runner's target and bound resources, kept between frames.
    live: Option<LiveTarget>,
    /// Dropped by hand in `Drop`, after the swapchain, or never when the device
    /// was abandoned.
    surface: ManuallyDrop<Surface>,
    /// The last pair that compiled: it keeps drawing while the file is broken.
    pair: Option<CompiledPair>,
    /// Whether `pair` has finished a frame.
    pair_drew: bool,
    /// The pair that last finished a frame, while `pair` (a later compile of
    /// the same pair) has not: what is drawn again when `pair` never finishes.
    last_good: Option<CompiledPair>,
    mesh: Mesh,
    normal_map: NormalMap,
    /// Whether the last frame drawn showed a pair (else only the background).
    last_drew_pair: bool,
    /// The window size the picture was last said to be drawn smaller for.
    clamped_for: Option<(u32, u32)>,
    last_times: Option<FrameTimes>,
    renderer: Renderer,
    started: Instant,
    background: [f32; 3],
    msaa: u32,
    vsync: bool,
    // Held so the window outlives the surface made from it.
    _window: Arc<Window>,
}

impl WindowGpu {
    pub fn new(
        config: &ViewerConfig,
        state: &ViewerState,
        window: Arc<Window>,
    ) -> Result<Self, ViewerError> {
        let surface_exts = swapchain::instance_extensions(window.as_ref())?
            .iter()
            // SAFETY: ash-window returns pointers to its static, NUL-terminated
            // extension-name constants.
            .map(|p| unsafe { CStr::from_ptr(*p) })
            .collect();
        let renderer = Renderer::new(RendererOptions {
            validation: config.validation,
            device_index: config.device,
            instance_extensions: surface_exts,
            device_extensions: DEVICE_EXTENSIONS.to_vec(),
            fence_timeout: config.fence_timeout,
            ..RendererOptions::default()
        })?;
        let device = renderer.device().clone();
        let instance = &device.instance;
        // SAFETY: the window outlives the surface (this struct holds it and drops
        // it last); the instance was made with the surface extensions.
        let surface = unsafe { Surface::new(&instance.entry, &instance.raw, window.as_ref()) }?;
        if !surface.supports(device.physical, device.queue_family) {
            return Err(swapchain::SwapchainError::NoPresent.into());
        }
        let mesh = load_model(state.models.current())?;
        let normal_map = load_map(state.normal_maps.current())?;
        let sync = FrameSync::new(&device)?;
        Ok(WindowGpu {
            swapchain: None,
            built_for: (0, 0),
            recreate: true,
            sync,
            live: None,
            surface: ManuallyDrop::new(surface),
            pair: None,
            pair_drew: false,
            last_good: None,
            mesh,
            normal_map,
            last_drew_pair: false,
            clamped_for: None,
            last_times: None,
            renderer,
            started: Instant::now(),
            background: config.background,
            msaa: config.msaa,
            vsync: config.vsync,
            _window: window,
        })
    }

    /// Compiles the current pair. On success (returning the compile time) the
    /// new pipeline draws from the next frame on and warnings are printed; on
    /// failure the diagnostics come back as text (for the terminal) and the last
    /// good pair keeps drawing.
    pub fn load_pair(
        &mut self,
        config: &ViewerConfig,
        state: &mut ViewerState,
    ) -> Result<Duration, PairLoadError> {
        let name = state.pairs.current().clone();
        // A pair just switched to: what drew before is another pair's.
        if state.status == super::PairStatus::Pending {
            self.last_good = None;
        }
        let sources = compiler::discover::find_pair(&config.shader_dir, &name).map_err(|e| {
            state.set_failure(e.to_string());
            PairLoadError::Discover(e)
        })?;
        match compiler::compile_pair(&sources, &config.compile) {
            Ok(compiled) => {
                let iface = &compiled.pair.interface;
                let has = |name: &str| {
                    iface
                        .uniform_block
                        .iter()
                        .flat_map(|b| &b.members)
                        .any(|m| m.name == name && m.source == crate::compiler::UniformSource::User)
                };
                for name in config.overrides.keys().filter(|n| !has(n)) {
                    eprintln!(
                        "warning: {} has no user parameter `{name}`; its value is not used",
                        sources.name
                    );
                }
                eprint!("{}", compiled.warnings_report());
                state.set_interface(iface);
                let previous = self.pair.replace(compiled.pair);
                if std::mem::take(&mut self.pair_drew) {
                    self.last_good = previous;
                }
                Ok(compiled.timings.total)
            }
            Err(failure) => {
                let first = failure
                    .diagnostics
                    .iter()
                    .find(|d| d.is_error())
                    .map(short)
                    .unwrap_or_else(|| "compile failed".into());
                // A pair just switched to has no good pipeline of its own: draw
                // nothing rather than the previous pair under the new name.
                if state.status == super::PairStatus::Pending {
                    self.pair = None;
                    self.pair_drew = false;
                }
                state.set_failure(first);
                Err(PairLoadError::Compile(failure))
            }
        }
    }

    /// Loads the picked model; on failure the previous one keeps drawing.
    pub fn load_model(&mut self, state: &ViewerState) -> Result<(), ViewerError> {
        self.mesh = load_model(state.models.current())?;
        self.forget_scene();
        Ok(())
    }

    /// Loads the picked normal map; on failure the previous one keeps drawing.
    pub fn load_normal_map(&mut self, state: &ViewerState) -> Result<(), ViewerError> {
        self.normal_map = load_map(state.normal_maps.current())?;
        self.forget_scene();
        Ok(())
    }

    /// The next frame uploads the mesh and normal map again; the last frame has
    /// finished (`draw_frame` waits for it), so its buffers may go.
    fn forget_scene(&mut self) {
        if let Some(live) = &mut self.live {
            live.forget_scene();
        }
    }

    /// How long the last frame waited for its pipeline (milliseconds): the
    /// driver's compile after a reload, near zero otherwise.
    pub fn last_pipeline_ms(&self) -> Option<f64> {
        self.last_times.map(|t| t.pipeline_ms)
    }

    /// The parts of the last frame drawn.
    pub fn last_times(&self) -> Option<FrameTimes> {
        self.last_times
    }

    /// Writes the last frame drawn as PNG: the float target read back and
    /// written by the runner's writer, as `render` does.
    pub fn screenshot(&mut self, path: &Path) -> Result<(), ViewerError> {
        self.last_frame()?.write_png(Destination::Named(path))?;
        Ok(())
    }

    /// Writes the last frame drawn as a new PNG `dir/STEM.png` (or `STEM-1.png`,
    /// ...) that replaces no file; returns its name.
    pub fn screenshot_new(&mut self, dir: &Path, stem: &str) -> Result<PathBuf, ViewerError> {
        Ok(self
            .last_frame()?
            .write_png(Destination::Picked { dir, stem })?)
    }

    fn last_frame(&mut self) -> Result<render::RenderOutput, ViewerError> {
        let live = match &self.live {
            Some(live) if self.last_drew_pair => live,
            _ => return Err(ViewerError::NothingDrawn),
        };
        Ok(self.renderer.read_live(live)?)
    }

    /// The size the picture is drawn at for a window of `window`: the window's,
    /// unless the device or the memory limit allow less (a window stretched
    /// past 16384 pixels, or one whose float target would not fit); then the
    /// largest that fits at the window's aspect, scaled up by the blit, and
    /// said once on the terminal.
    fn picture_size(
        renderer: &Renderer,
        clamped_for: &mut Option<(u32, u32)>,
        window: (u32, u32),
        msaa: u32,
    ) -> (u32, u32) {
        let fitted = renderer.fit_size(window, msaa);
        if fitted != window && *clamped_for != Some(window) {
            eprintln!(
                "note: the window is {}x{}; the picture is drawn at {}x{}, the largest this \
                 device and the memory limit allow, and scaled up",
                window.0, window.1, fitted.0, fitted.1
            );
            *clamped_for = Some(window);
        }
        fitted
    }

    /// Rebuilds the swapchain when the window's size changed or the last
    /// present asked for it.
    fn fit_swapchain(&mut self, device: &Device, size: (u32, u32)) -> Result<(), ViewerError> {
        if self.recreate || self.built_for != size {
            let old = self.swapchain.take();
            self.swapchain = Swapchain::new(
                &device.instance.raw,
                &device.raw,
                device.physical,
                &self.surface,
                size,
                self.vsync,
                old.as_ref(),
            )?;
            drop(old);
            self.built_for = size;
            self.recreate = false;
        }
        Ok(())
    }

    /// Draws and presents one frame and waits for it; `Ok(false)` when nothing
    /// could be drawn (a minimised window, a swapchain being rebuilt).
    pub fn draw_frame(
        &mut self,
        state: &ViewerState,
        size: (u32, u32),
    ) -> Result<bool, ViewerError> {
        let device = self.renderer.device().clone();
        self.fit_swapchain(&device, size)?;
        let Some(chain) = self.swapchain.as_ref() else {
            return Ok(false);
        };
        let extent = chain.extent;
        let Some((index, suboptimal)) = chain.acquire(self.sync.acquired)? else {
            self.recreate = true;
            return Ok(false);
        };
        let image = chain.images[index as usize];
        let cmd = self.sync.cmd;
        let raw = &device.raw;
        let start = Instant::now();
        // SAFETY: the previous frame's fence was waited for before it returned, so
        // the command buffer is no longer in use; the pool allows resetting it.
        unsafe { restart_recording(raw, cmd) }?;
        let drawn = match &self.pair {
            Some(pair) => {
                let window = (extent.width, extent.height);
                let picture =
                    Self::picture_size(&self.renderer, &mut self.clamped_for, window, self.msaa);
                let settings = RenderSettings {
                    size: picture,
                    background: self.background,
                    msaa: self.msaa,
                    camera: state.camera,
                    light: state.light,
                    params: state.user_values(),
                    time: self.started.elapsed().as_secs_f64(),
                    ..RenderSettings::default()
                };
                Some(self.renderer.record_live(
                    &mut self.live,
                    cmd,
                    pair,
                    &self.mesh,
                    Some(&self.normal_map),
                    &settings,
                )?)
            }
            None => None,
        };
        // SAFETY: `cmd` is recording outside rendering; the draw recorded above
        // (if any) left its picture in TRANSFER_SRC.
        unsafe {
            record_copy_to_swapchain(raw, cmd, drawn.as_ref(), image, extent, self.background)
        };
        // SAFETY: recording started above.
        unsafe { raw.end_command_buffer(cmd) }.map_err(vk_err("vkEndCommandBuffer"))?;
        let record_ms = ms(start.elapsed());

        let submitted = Instant::now();
        submit_and_wait(
            &device,
            &self.sync,
            chain.rendered(index),
            self.renderer.fence_timeout(),
        )?;
        let drawn_ms = ms(submitted.elapsed());
        let presented = chain.present(device.queue, index)?;
        if presented == Presented::Recreate || suboptimal {
            self.recreate = true;
        }
        self.last_drew_pair = drawn.is_some();
        if drawn.is_some() && !self.pair_drew {
            self.pair_drew = true;
            self.last_good = None;
        }
        self.last_times = Some(FrameTimes {
            pipeline_ms: drawn.map_or(0.0, |f| f.pipeline_ms),
            record_ms,
            drawn_ms,
            present_ms: ms(submitted.elapsed()) - drawn_ms,
        });
        Ok(true)
    }

    /// Whether a frame ran past the limit (or the device was lost otherwise):
    /// nothing more can be drawn with this one.
    pub fn is_lost(&self) -> bool {
        self.renderer.device().is_lost()
    }

    /// The instance, whose validation messages are read at the end.
    pub fn instance(&self) -> Arc<crate::gpu::instance::Instance> {
        self.renderer.device().instance.clone()
    }

    /// After a frame that never finished: the pair to draw again on a new
    /// device, the last one that finished a frame before the current pair,
    /// which did not. `None` when there is none, or when the pair that never
    /// finished had finished frames before (a user parameter or `time` made it
    /// loop): drawing it again would only loop again.
    pub fn take_last_good(&mut self) -> Option<CompiledPair> {
        if self.pair_drew {
            return None;
        }
        self.last_good.take()
    }

    /// Draws `pair` from the next frame on, as the last pair that finished a
    /// frame (on a new device after the old one was abandoned).
    pub fn show(&mut self, pair: Option<CompiledPair>) {
        self.pair = pair;
        self.pair_drew = false;
        self.last_good = None;
    }

    /// Waits for the GPU, destroys everything, and returns the validation
    /// messages reported while the window was open.
    pub fn close(self) -> Vec<String> {
        // The instance outlives everything else here, so what the layer says
        // while the device and surface are destroyed is collected too.
        let instance = self.renderer.device().instance.clone();
        drop(self);
        instance.messages()
    }
}

impl Drop for WindowGpu {
    fn drop(&mut self) {
        if self.renderer.device().is_lost() {
            // A frame that never finished may still be drawing into the
            // swapchain; its images and semaphores must outlive this process,
            // and so must the surface it was made for (a surface is destroyed
            // only after its swapchains) and the window under that surface
            // (its owner hides it). The rest checks `is_lost` itself.
            std::mem::forget(self.swapchain.take());
            std::mem::forget(self._window.clone());
            return;
        }
        drop(self.swapchain.take());
        // SAFETY: dropped once, here, after the swapchain made from it; the
        // field is not used again.
        unsafe { ManuallyDrop::drop(&mut self.surface) };
    }
}

/// `file:line:col: message` for the title.
fn short(d: &diagnostic::Diagnostic) -> String {
    let file = d
        .file
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    match (d.line, d.column) {
        (Some(l), Some(c)) => format!("{file}:{l}:{c}: {}", d.message),
        _ => format!("{file}: {}", d.message),
    }
}

fn load_model(name: &str) -> Result<Mesh, ViewerError> {
    let loaded = model::load_with_warnings(name, &ModelOptions::default())
        .map_err(|e| ViewerError::Scene(e.to_string()))?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    Ok(loaded.mesh)
}

fn load_map(name: &str) -> Result<NormalMap, ViewerError> {
    normal_map::load_normal_map(name).map_err(|e| ViewerError::Scene(e.to_string()))
}

/// The parts of one frame, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameTimes {
    /// Getting the pipeline: the driver's compile after a reload, else ~0.
    pub pipeline_ms: f64,
    /// Uniforms, uploads after a change, and recording the draw and the blit.
    pub record_ms: f64,
    /// From the submission to the frame's fence: the draw and the blit.
    pub drawn_ms: f64,
    /// vkQueuePresentKHR: handing the image to the window system.
    pub present_ms: f64,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}
