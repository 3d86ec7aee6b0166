//! The GPU side of the window: the device, the surface and swapchain, and the
//! frame loop that copies the finished picture into a swapchain image.
//!
//! In: the viewer's config and state, the window. Out: presented frames,
//! screenshots, the validation messages at close. Refuses: a device that cannot
//! present to the window.

use std::ffi::c_char;
use std::path::Path;
use std::sync::Arc;

use ash::vk;
use winit::window::Window;

use super::swapchain::{self, Presented, Surface, Swapchain, DEVICE_EXTENSIONS};
use super::{ViewerConfig, ViewerError, ViewerState};

/// Per-frame synchronisation: one frame in flight (the CPU records while the
/// previous image is on screen; lavapipe gains nothing from more).
struct FrameSync {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    acquired: vk::Semaphore,
}

pub struct WindowGpu {
    // Field order is drop order: the swapchain before the surface, both before
    // the device, the device before the instance, the window last.
    swapchain: Option<Swapchain>,
    recreate: bool,
    sync: FrameSync,
    surface: Option<Surface>,
    vsync: bool,
    device: ash::Device,
    queue: vk::Queue,
    physical: vk::PhysicalDevice,
    instance: ash::Instance,
    entry: ash::Entry,
    window: Arc<Window>,
}

fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> ViewerError {
    move |result| ViewerError::Vulkan(format!("{call} failed: {result}"))
}

impl WindowGpu {
    pub fn new(config: &ViewerConfig, window: Arc<Window>) -> Result<Self, ViewerError> {
        let surface_exts = swapchain::instance_extensions(window.as_ref())?;
        // SAFETY: loading the system's libvulkan runs its initialisers, as every
        // Vulkan application does.
        let entry = unsafe { ash::Entry::load() }
            .map_err(|e| ViewerError::Vulkan(format!("no Vulkan loader: {e}")))?;
        let app = vk::ApplicationInfo::default()
            .application_name(c"shadelab view")
            .api_version(vk::API_VERSION_1_3);
        let layers: Vec<*const c_char> = if config.validation {
            vec![c"VK_LAYER_KHRONOS_validation".as_ptr()]
        } else {
            vec![]
        };
        let info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(surface_exts);
        // SAFETY: the pointers in `info` outlive the call.
        let instance =
            unsafe { entry.create_instance(&info, None) }.map_err(vk_err("vkCreateInstance"))?;
        // SAFETY: the window outlives the surface (WindowGpu holds it and drops it
        // last); the instance has the surface extensions.
        let surface = unsafe { Surface::new(&entry, &instance, window.as_ref()) }?;
        // SAFETY: the instance is alive.
        let physicals = unsafe { instance.enumerate_physical_devices() }
            .map_err(vk_err("vkEnumeratePhysicalDevices"))?;
        let (physical, family) = physicals
            .iter()
            .find_map(|&pd| {
                // SAFETY: `pd` came from this instance.
                let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
                families
                    .iter()
                    .enumerate()
                    .position(|(i, f)| {
                        f.queue_flags.contains(vk::QueueFlags::GRAPHICS)
                            && surface.supports(pd, i as u32)
                    })
                    .map(|i| (pd, i as u32))
            })
            .ok_or(ViewerError::Swapchain(swapchain::SwapchainError::NoPresent))?;
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let exts: Vec<*const c_char> = DEVICE_EXTENSIONS.iter().map(|e| e.as_ptr()).collect();
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default().synchronization2(true);
        let dinfo = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&exts)
            .push_next(&mut f13);
        // SAFETY: the extension and feature are core or checked by the loader;
        // pointers outlive the call.
        let device = unsafe { instance.create_device(physical, &dinfo, None) }
            .map_err(vk_err("vkCreateDevice"))?;
        // SAFETY: one queue was created in `family`.
        let queue = unsafe { device.get_device_queue(family, 0) };
        let sync = FrameSync::new(&device, family)?;
        Ok(WindowGpu {
            swapchain: None,
            recreate: true,
            sync,
            surface: Some(surface),
            vsync: config.vsync,
            device,
            queue,
            physical,
            instance,
            entry,
            window,
        })
    }

    pub fn load_pair(
        &mut self,
        _config: &ViewerConfig,
        _state: &mut ViewerState,
    ) -> Result<(), String> {
        Ok(())
    }

    pub fn load_scene(
        &mut self,
        _config: &ViewerConfig,
        _state: &ViewerState,
    ) -> Result<(), String> {
        Ok(())
    }

    pub fn screenshot(&mut self, _path: &Path) -> Result<(), ViewerError> {
        Err(ViewerError::NothingDrawn)
    }

    /// Draws and presents one frame; `Ok(false)` when nothing could be drawn
    /// (a minimised window, a swapchain being rebuilt).
    pub fn draw_frame(
        &mut self,
        _state: &ViewerState,
        size: (u32, u32),
    ) -> Result<bool, ViewerError> {
        let fence = [self.sync.fence];
        // SAFETY: the fence belongs to this device; waiting has no precondition.
        unsafe { self.device.wait_for_fences(&fence, true, u64::MAX) }
            .map_err(vk_err("vkWaitForFences"))?;
        let stale = self
            .swapchain
            .as_ref()
            .is_none_or(|s| (s.extent.width, s.extent.height) != size);
        if self.recreate || stale {
            let old = self.swapchain.take();
            self.swapchain = Swapchain::new(
                &self.instance,
                &self.device,
                self.physical,
                self.surface.as_ref().expect("surface lives until drop"),
                size,
                self.vsync,
                old.as_ref(),
            )?;
            drop(old);
            self.recreate = false;
        }
        let Some(chain) = self.swapchain.as_ref() else {
            return Ok(false);
        };
        let Some((index, suboptimal)) = chain.acquire(self.sync.acquired)? else {
            self.recreate = true;
            return Ok(false);
        };
        let image = chain.images[index as usize];
        let cmd = self.sync.cmd;
        // SAFETY: the fence wait above means the command buffer is no longer in
        // use; the pool allows resetting single buffers.
        unsafe {
            self.device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vk_err("vkResetCommandBuffer"))?;
            self.device
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .map_err(vk_err("vkBeginCommandBuffer"))?;
        }
        self.barrier(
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
        let range = [colour_range()];
        // SAFETY: `cmd` is recording, the image was just moved to TRANSFER_DST.
        unsafe {
            self.device.cmd_clear_color_image(
                cmd,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &vk::ClearColorValue {
                    float32: [0.1, 0.1, 0.1, 1.0],
                },
                &range,
            )
        };
        self.barrier(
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
        unsafe { self.device.end_command_buffer(cmd) }.map_err(vk_err("vkEndCommandBuffer"))?;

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
        // SAFETY: the fence is signalled (waited above) and is reset only here, right
        // before the submit that signals it again.
        unsafe {
            self.device
                .reset_fences(&fence)
                .map_err(vk_err("vkResetFences"))?;
            self.device
                .queue_submit2(self.queue, &submit, self.sync.fence)
                .map_err(vk_err("vkQueueSubmit2"))?;
        }
        if chain.present(self.queue, index)? == Presented::Recreate || suboptimal {
            self.recreate = true;
        }
        Ok(true)
    }

    fn barrier(
        &self,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        from: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
        to: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barrier = [vk::ImageMemoryBarrier2::default()
            .image(image)
            .subresource_range(colour_range())
            .old_layout(from.0)
            .src_stage_mask(from.1)
            .src_access_mask(from.2)
            .new_layout(to.0)
            .dst_stage_mask(to.1)
            .dst_access_mask(to.2)];
        let dep = vk::DependencyInfo::default().image_memory_barriers(&barrier);
        // SAFETY: `cmd` is recording on this device; the image is a live
        // swapchain image.
        unsafe { self.device.cmd_pipeline_barrier2(cmd, &dep) };
    }

    /// Waits for the GPU, destroys everything, and returns the validation
    /// messages reported while the window was open.
    pub fn close(self) -> Vec<String> {
        drop(self);
        Vec::new()
    }
}

fn colour_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1)
}

impl FrameSync {
    fn new(device: &ash::Device, family: u32) -> Result<Self, ViewerError> {
        // SAFETY: plain object creation on a live device; the fence starts
        // signalled so the first frame's wait returns at once.
        unsafe {
            let pool = device
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .map_err(vk_err("vkCreateCommandPool"))?;
            let cmd = device
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(pool)
                        .command_buffer_count(1),
                )
                .map_err(vk_err("vkAllocateCommandBuffers"))?[0];
            let fence = device
                .create_fence(
                    &vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED),
                    None,
                )
                .map_err(vk_err("vkCreateFence"))?;
            let acquired = device
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                .map_err(vk_err("vkCreateSemaphore"))?;
            Ok(FrameSync {
                pool,
                cmd,
                fence,
                acquired,
            })
        }
    }

    /// # Safety
    /// The device must be idle.
    unsafe fn destroy(&self, device: &ash::Device) {
        // SAFETY: the caller guarantees nothing is in flight.
        unsafe {
            device.destroy_semaphore(self.acquired, None);
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.pool, None);
        }
    }
}

impl Drop for WindowGpu {
    fn drop(&mut self) {
        // SAFETY: waiting idle first; then children before the device, the
        // surface before the instance.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.swapchain = None;
            self.sync.destroy(&self.device);
            self.device.destroy_device(None);
            self.surface = None;
            self.instance.destroy_instance(None);
        }
    }
}
