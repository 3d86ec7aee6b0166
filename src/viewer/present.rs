//! The GPU side of the window: the runner's [`Renderer`] draws each frame exactly
//! as `shadelab render` would, and the frame loop copies the picture into a
//! swapchain image and presents it.
//!
//! In: the viewer's config and state, the window. Out: presented frames, the
//! last frame for screenshots (written by the same `render::write_png`), the
//! reload diagnostics, the validation messages at close. Refuses: a device that
//! cannot present to the window.
//!
//! Each frame goes through `Renderer::render` (offscreen RGBA32F target, draw,
//! readback) and the read-back pixels are copied into the swapchain image, so the
//! window shows the very numbers `render` writes to a PNG (clamped, no sRGB
//! encoding), and the screenshot is that frame's readback. On lavapipe every
//! image lives in host memory, so the extra copy costs little next to the draw.

use std::ffi::CStr;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ash::vk;
use winit::window::Window;

use super::swapchain::{self, Presented, Surface, Swapchain, DEVICE_EXTENSIONS};
use super::{ViewerConfig, ViewerError, ViewerState};
use crate::compiler::{self, diagnostic, CompiledPair};
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::device::Device;
use crate::gpu::image::{record_copy_from_buffer, record_transition, LayoutState};
use crate::model::{self, Mesh, ModelOptions};
use crate::render::{self, RenderOutput, RenderSettings, Renderer, RendererOptions};
use crate::texture::{self, NormalMap};

/// One frame in flight: the runner's draw already waits for its own fence, so
/// more would only queue copies.
struct FrameSync {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    acquired: vk::Semaphore,
    device: Arc<Device>,
}

pub struct WindowGpu {
    // Field order is drop order: what draws into the window (swapchain, staging,
    // sync) before the surface, all of them before the renderer (which owns the
    // device and instance), the window last.
    swapchain: Option<Swapchain>,
    /// The window size the swapchain was built for: a new size rebuilds it.
    built_for: (u32, u32),
    recreate: bool,
    staging: Option<Buffer>,
    sync: FrameSync,
    surface: Surface,
    /// The last pair that compiled: it keeps drawing while the file is broken.
    pair: Option<CompiledPair>,
    mesh: Mesh,
    normal_map: NormalMap,
    /// The last frame drawn, for screenshots.
    last: Option<RenderOutput>,
    renderer: Renderer,
    started: Instant,
    background: [f32; 3],
    msaa: u32,
    vsync: bool,
    // Held so the window outlives the surface made from it.
    _window: Arc<Window>,
}

fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> ViewerError {
    move |result| ViewerError::Vulkan(format!("{call} failed: {result}"))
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
            staging: None,
            sync,
            surface,
            pair: None,
            mesh,
            normal_map,
            last: None,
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
    ) -> Result<Duration, String> {
        let name = state.pairs.current().clone();
        let sources = compiler::discover::find_pair(&config.shader_dir, &name).map_err(|e| {
            let message = e.to_string();
            state.set_failure(message.clone());
            message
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
                        "warning: --set {name}: {} has no such user parameter",
                        sources.name
                    );
                }
                if !compiled.warnings.is_empty() {
                    let texts =
                        compiler::driver::source_texts([&sources.vertex, &sources.fragment]);
                    eprint!("{}", diagnostic::render_human(&compiled.warnings, &texts));
                }
                state.set_interface(iface);
                self.pair = Some(compiled.pair);
                Ok(compiled.timings.total)
            }
            Err(failure) => {
                let texts = compiler::driver::source_texts([&sources.vertex, &sources.fragment]);
                let report = diagnostic::render_human(&failure.diagnostics, &texts);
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
                }
                state.set_failure(first);
                Err(report)
            }
        }
    }

    /// Loads the picked model; on failure the previous one keeps drawing.
    pub fn load_model(&mut self, state: &ViewerState) -> Result<(), ViewerError> {
        self.mesh = load_model(state.models.current())?;
        Ok(())
    }

    /// Loads the picked normal map; on failure the previous one keeps drawing.
    pub fn load_normal_map(&mut self, state: &ViewerState) -> Result<(), ViewerError> {
        self.normal_map = load_map(state.normal_maps.current())?;
        Ok(())
    }

    /// How long the last frame waited for its pipeline (milliseconds): the
    /// driver's compile after a reload, near zero otherwise.
    pub fn last_pipeline_ms(&self) -> Option<f64> {
        self.last.as_ref().map(|o| o.timings.pipeline_ms)
    }

    /// The runner's timings of the last frame drawn.
    pub fn last_timings(&self) -> Option<&crate::render::RenderTimings> {
        self.last.as_ref().map(|o| &o.timings)
    }

    /// Writes the last frame drawn as PNG, through the runner's writer.
    pub fn screenshot(&mut self, path: &Path) -> Result<(), ViewerError> {
        let last = self.last.as_ref().ok_or(ViewerError::NothingDrawn)?;
        Ok(render::write_png(path, last)?)
    }

    /// Draws and presents one frame; `Ok(false)` when nothing could be drawn
    /// (a minimised window, a swapchain being rebuilt).
    pub fn draw_frame(
        &mut self,
        state: &ViewerState,
        size: (u32, u32),
    ) -> Result<bool, ViewerError> {
        let device = self.renderer.device().clone();
        let fence = [self.sync.fence];
        // SAFETY: the fence belongs to this device; waiting has no precondition.
        unsafe { device.raw.wait_for_fences(&fence, true, u64::MAX) }
            .map_err(vk_err("vkWaitForFences"))?;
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
        let Some(chain) = self.swapchain.as_ref() else {
            return Ok(false);
        };
        let extent = chain.extent;
        let format = chain.format;

        let frame = match &self.pair {
            Some(pair) => {
                let settings = RenderSettings {
                    size: (extent.width, extent.height),
                    background: self.background,
                    msaa: self.msaa,
                    camera: state.camera,
                    light: state.light,
                    params: state.user_values(),
                    time: self.started.elapsed().as_secs_f64(),
                    ..RenderSettings::default()
                };
                Some(
                    self.renderer
                        .render(pair, &self.mesh, Some(&self.normal_map), &settings)?,
                )
            }
            None => None,
        };
        let bytes = extent.width as u64 * extent.height as u64 * 4;
        if self.staging.as_ref().is_none_or(|b| b.desc.size != bytes) {
            self.staging = Some(Buffer::new(
                &device,
                BufferDesc::cpu_to_gpu("window staging", bytes, vk::BufferUsageFlags::TRANSFER_SRC),
            )?);
        }
        let staging = self.staging.as_mut().expect("made above");
        fill_staging(
            staging.mapped_mut(),
            frame.as_ref(),
            self.background,
            format,
        );

        let Some((index, suboptimal)) = chain.acquire(self.sync.acquired)? else {
            self.recreate = true;
            return Ok(false);
        };
        let image = chain.images[index as usize];
        let cmd = self.sync.cmd;
        let raw = &device.raw;
        // SAFETY: the fence wait above means the command buffer is no longer in
        // use; the pool allows resetting single buffers.
        unsafe {
            raw.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vk_err("vkResetCommandBuffer"))?;
            raw.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(vk_err("vkBeginCommandBuffer"))?;
        }
        barrier(
            raw,
            cmd,
            image,
            (
                vk::ImageLayout::UNDEFINED,
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::NONE,
            ),
            (
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
        );
        // SAFETY: `cmd` is recording; the image was just moved to TRANSFER_DST and
        // the buffer holds width * height texels of its format.
        unsafe {
            record_copy_from_buffer(raw, cmd, staging.raw, image, extent.width, extent.height)
        };
        barrier(
            raw,
            cmd,
            image,
            (
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (
                vk::ImageLayout::PRESENT_SRC_KHR,
                vk::PipelineStageFlags2::NONE,
                vk::AccessFlags2::NONE,
            ),
        );
        // SAFETY: recording started above.
        unsafe { raw.end_command_buffer(cmd) }.map_err(vk_err("vkEndCommandBuffer"))?;

        let wait = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.sync.acquired)
            .stage_mask(vk::PipelineStageFlags2::COPY)];
        let signal = [vk::SemaphoreSubmitInfo::default()
            .semaphore(chain.rendered(index))
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default()
            .wait_semaphore_infos(&wait)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signal)];
        // SAFETY: the fence is signalled (waited above) and is reset only here,
        // right before the submit that signals it again.
        unsafe {
            raw.reset_fences(&fence).map_err(vk_err("vkResetFences"))?;
            raw.queue_submit2(device.queue, &submit, self.sync.fence)
                .map_err(vk_err("vkQueueSubmit2"))?;
        }
        if chain.present(device.queue, index)? == Presented::Recreate || suboptimal {
            self.recreate = true;
        }
        if frame.is_some() {
            self.last = frame;
        }
        Ok(true)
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
    model::load(name, &ModelOptions::default()).map_err(|e| ViewerError::Scene(e.to_string()))
}

fn load_map(name: &str) -> Result<NormalMap, ViewerError> {
    texture::load_normal_map(name).map_err(|e| ViewerError::Scene(e.to_string()))
}

/// Writes the frame into the staging bytes in the swapchain's channel order,
/// with the rule the PNG writer uses (clamp to [0, 1], no sRGB, NaN as 0); the
/// background when nothing has compiled yet.
fn fill_staging(
    dst: &mut [u8],
    frame: Option<&RenderOutput>,
    background: [f32; 3],
    format: vk::Format,
) {
    let bgra = format == vk::Format::B8G8R8A8_UNORM;
    let order = |r: u8, g: u8, b: u8| if bgra { [b, g, r, 255] } else { [r, g, b, 255] };
    match frame {
        Some(f) => {
            for (px, rgb) in dst.chunks_exact_mut(4).zip(f.rgb8().chunks_exact(3)) {
                px.copy_from_slice(&order(rgb[0], rgb[1], rgb[2]));
            }
        }
        None => {
            let c = background.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
            for px in dst.chunks_exact_mut(4) {
                px.copy_from_slice(&order(c[0], c[1], c[2]));
            }
        }
    }
}

/// A whole-colour-image transition of a swapchain image.
fn barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    from: LayoutState,
    to: LayoutState,
) {
    let colour = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1);
    // SAFETY: `cmd` is recording on this device; the image is a live swapchain
    // image, kept until the frame's fence has signalled.
    unsafe { record_transition(device, cmd, image, colour, from, to) };
}

impl FrameSync {
    fn new(device: &Arc<Device>) -> Result<Self, ViewerError> {
        let raw = &device.raw;
        // SAFETY: plain object creation on a live device; the fence starts
        // signalled so the first frame's wait returns at once.
        unsafe {
            let pool = raw
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(device.queue_family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .map_err(vk_err("vkCreateCommandPool"))?;
            let cmd = raw
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(pool)
                        .command_buffer_count(1),
                )
                .map_err(vk_err("vkAllocateCommandBuffers"))?[0];
            let fence = raw
                .create_fence(
                    &vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED),
                    None,
                )
                .map_err(vk_err("vkCreateFence"))?;
            let acquired = raw
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                .map_err(vk_err("vkCreateSemaphore"))?;
            device.set_name(cmd, "window copy");
            device.set_name(fence, "window frame fence");
            device.set_name(acquired, "swapchain image acquired");
            Ok(FrameSync {
                pool,
                cmd,
                fence,
                acquired,
                device: device.clone(),
            })
        }
    }
}

impl Drop for FrameSync {
    fn drop(&mut self) {
        let raw = &self.device.raw;
        // SAFETY: waiting idle first, so the command buffer, fence and semaphore
        // are no longer in use.
        unsafe {
            let _ = raw.device_wait_idle();
            raw.destroy_semaphore(self.acquired, None);
            raw.destroy_fence(self.fence, None);
            raw.destroy_command_pool(self.pool, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderTimings;

    fn frame(rgba: Vec<f32>) -> RenderOutput {
        RenderOutput {
            width: (rgba.len() / 4) as u32,
            height: 1,
            rgba,
            timings: RenderTimings::default(),
            bound: vec![],
            nan_pixels: 0,
            inf_pixels: 0,
            first_bad_pixel: None,
        }
    }

    #[test]
    fn the_window_gets_the_bytes_the_png_gets_in_the_swapchain_order() {
        let f = frame(vec![0.5, -1.0, 7.0, 0.3, f32::NAN, 0.2, 1.0, 1.0]);
        let png = f.rgb8();
        let mut bgra = vec![0u8; 8];
        fill_staging(&mut bgra, Some(&f), [0.0; 3], vk::Format::B8G8R8A8_UNORM);
        assert_eq!(
            bgra,
            [png[2], png[1], png[0], 255, png[5], png[4], png[3], 255]
        );
        let mut rgba = vec![0u8; 8];
        fill_staging(&mut rgba, Some(&f), [0.0; 3], vk::Format::R8G8B8A8_UNORM);
        assert_eq!(
            rgba,
            [png[0], png[1], png[2], 255, png[3], png[4], png[5], 255]
        );
    }

    #[test]
    fn before_anything_compiled_the_window_shows_the_background() {
        let mut px = vec![0u8; 8];
        fill_staging(&mut px, None, [1.0, 0.5, 0.0], vk::Format::R8G8B8A8_UNORM);
        assert_eq!(px, [255, 128, 0, 255, 255, 128, 0, 255]);
    }
}
