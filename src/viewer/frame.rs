//! The Vulkan side of one window frame: the command buffer, fence and
//! semaphore it uses ([`FrameSync`]), recording the copy of the picture (or a
//! clear to the background) into the acquired swapchain image, and the submit
//! that waits for the frame's fence under the time limit.
//!
//! In: the device, the frame's command buffer and swapchain image, the picture
//! the runner recorded. Out: recorded commands, a finished (or timed-out) frame.
//! Refuses: nothing; a failed Vulkan call, or a frame that does not finish
//! within the limit, is returned as a [`ViewerError`].

use std::sync::Arc;
use std::time::Duration;

use ash::vk;

use super::ViewerError;
use crate::gpu::commands::wait_fence;
use crate::gpu::device::Device;
use crate::gpu::image::{record_blit, record_transition, LayoutState};
use crate::render::{self, LiveFrame};

/// One frame in flight, waited for before it is presented: on a CPU driver
/// the draw and the next frame's recording compete for the same cores anyway,
/// and a finished frame is what the latency measure and screenshots need.
pub(super) struct FrameSync {
    pool: vk::CommandPool,
    pub(super) cmd: vk::CommandBuffer,
    fence: vk::Fence,
    pub(super) acquired: vk::Semaphore,
    device: Arc<Device>,
}

/// The error of a failed Vulkan `call`, for `map_err`.
pub(super) fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> ViewerError {
    // The one mapper every Vulkan call goes through (`gpu::vk_check`): a lost
    // device is recognised here as on the runner's path.
    move |result| ViewerError::Gpu(crate::gpu::vk_error(result, call, "the window"))
}

/// Resets the frame's command buffer and begins recording it, for one submit.
///
/// # Safety
/// `cmd` is not in use (its last submission's fence has signalled) and comes
/// from a pool that allows resetting it.
pub(super) unsafe fn restart_recording(
    raw: &ash::Device,
    cmd: vk::CommandBuffer,
) -> Result<(), ViewerError> {
    // SAFETY: the caller guarantees the command buffer is idle and resettable.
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
    Ok(())
}

/// Records the picture's blit into the swapchain image (or a clear to the
/// background when nothing was drawn), leaving the image ready to present.
///
/// # Safety
/// `cmd` is recording outside rendering, and `drawn`'s picture is in
/// TRANSFER_SRC_OPTIMAL by the draw recorded before this.
pub(super) unsafe fn record_copy_to_swapchain(
    raw: &ash::Device,
    cmd: vk::CommandBuffer,
    drawn: Option<&LiveFrame>,
    image: vk::Image,
    extent: vk::Extent2D,
    background: [f32; 3],
) {
    let to_dst = (
        (
            vk::ImageLayout::UNDEFINED,
            vk::PipelineStageFlags2::ALL_TRANSFER,
            vk::AccessFlags2::NONE,
        ),
        (
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::PipelineStageFlags2::ALL_TRANSFER,
            vk::AccessFlags2::TRANSFER_WRITE,
        ),
    );
    barrier(raw, cmd, image, to_dst.0, to_dst.1);
    match drawn {
        // SAFETY: `cmd` is recording outside rendering; the picture was moved
        // to TRANSFER_SRC by the draw the caller recorded (at its own extent) and
        // the swapchain image to TRANSFER_DST just now (at the swapchain's).
        Some(frame) => unsafe { record_blit(raw, cmd, frame.image, frame.extent, image, extent) },
        // SAFETY: as above, for the swapchain image alone.
        None => unsafe { record_clear(raw, cmd, image, background) },
    }
    barrier(
        raw,
        cmd,
        image,
        to_dst.1,
        (
            vk::ImageLayout::PRESENT_SRC_KHR,
            vk::PipelineStageFlags2::NONE,
            vk::AccessFlags2::NONE,
        ),
    );
}

/// Submits the frame's commands (after the image was acquired, signalling
/// `rendered` for the present) and waits for its fence. The fence first: a draw
/// that never ends (an endless loop in the shader) fails here after the time
/// limit, as in `render`, instead of hanging the window; vkQueuePresentKHR
/// itself would wait without one.
pub(super) fn submit_and_wait(
    device: &Device,
    sync: &FrameSync,
    rendered: vk::Semaphore,
    limit: Duration,
) -> Result<(), ViewerError> {
    let wait = [vk::SemaphoreSubmitInfo::default()
        .semaphore(sync.acquired)
        .stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)];
    let signal = [vk::SemaphoreSubmitInfo::default()
        .semaphore(rendered)
        .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
    let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(sync.cmd)];
    let submit = [vk::SubmitInfo2::default()
        .wait_semaphore_infos(&wait)
        .command_buffer_infos(&cmds)
        .signal_semaphore_infos(&signal)];
    let fence = [sync.fence];
    // SAFETY: the fence is signalled (waited for at the end of the previous
    // frame) and is reset only here, right before the submit that signals it.
    unsafe {
        device
            .raw
            .reset_fences(&fence)
            .map_err(vk_err("vkResetFences"))?;
        device
            .raw
            .queue_submit2(device.queue, &submit, sync.fence)
            .map_err(vk_err("vkQueueSubmit2"))?;
    }
    wait_fence(device, sync.fence, limit, "the window's frame")
        .map_err(render::RenderError::from)?;
    Ok(())
}

/// Records a clear of a swapchain image to the background (nothing compiled yet).
///
/// # Safety
/// `cmd` is recording outside rendering and `image` is in TRANSFER_DST_OPTIMAL.
unsafe fn record_clear(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    background: [f32; 3],
) {
    let colour = vk::ClearColorValue {
        float32: [background[0], background[1], background[2], 1.0],
    };
    let range = [vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1)];
    // SAFETY: the caller guarantees the layout.
    unsafe {
        device.cmd_clear_color_image(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &colour,
            &range,
        )
    };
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
    pub(super) fn new(device: &Arc<Device>) -> Result<Self, ViewerError> {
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
        if self.device.is_lost() {
            // A frame that never finished may still be using them.
            return;
        }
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
