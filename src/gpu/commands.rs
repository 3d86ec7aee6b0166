//! One command buffer, its pool and the fence its submission signals.
//!
//! In: recorded commands. Out: a submission waited for with a time limit. Refuses
//! to wait forever: when the fence does not signal in time (a shader in an endless
//! loop), the device is marked lost and [`GpuError::Timeout`] is returned; the
//! caller must then leak what the submission used (see `gpu` ownership notes).
//! A buffer begun with [`Commands::begin_reusable`] may be submitted again after
//! its first submission finished, to time the same recorded work many times.

use ash::vk;
use std::sync::Arc;
use std::time::Duration;

use super::device::Device;
use super::{vk_check, GpuError};

pub struct Commands {
    pub cmd: vk::CommandBuffer,
    pool: vk::CommandPool,
    fence: vk::Fence,
    reusable: bool,
    device: Arc<Device>,
}

impl Commands {
    /// A pool with one primary command buffer, already in the recording state.
    pub fn begin(device: &Arc<Device>, name: &str) -> Result<Self, GpuError> {
        Self::begin_with(device, name, false)
    }

    /// As [`Commands::begin`], for a buffer that [`Commands::resubmit_and_wait`]
    /// may submit again.
    pub fn begin_reusable(device: &Arc<Device>, name: &str) -> Result<Self, GpuError> {
        Self::begin_with(device, name, true)
    }

    fn begin_with(device: &Arc<Device>, name: &str, reusable: bool) -> Result<Self, GpuError> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: the queue family exists on this device.
        let pool = vk_check(
            unsafe { device.raw.create_command_pool(&pool_info, None) },
            "vkCreateCommandPool",
            name.to_string(),
        )?;
        let mut commands = Commands {
            cmd: vk::CommandBuffer::null(),
            pool,
            fence: vk::Fence::null(),
            reusable,
            device: device.clone(),
        };
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is alive; one buffer is asked for.
        commands.cmd = vk_check(
            unsafe { device.raw.allocate_command_buffers(&alloc) },
            "vkAllocateCommandBuffers",
            name.to_string(),
        )?[0];
        // SAFETY: the device is alive.
        commands.fence = vk_check(
            unsafe {
                device
                    .raw
                    .create_fence(&vk::FenceCreateInfo::default(), None)
            },
            "vkCreateFence",
            name.to_string(),
        )?;
        device.set_name(commands.cmd, name);
        device.set_name(commands.fence, &format!("{name} fence"));
        // A one-time buffer lets the driver drop the recording once it has run.
        let flags = if reusable {
            vk::CommandBufferUsageFlags::empty()
        } else {
            vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT
        };
        let begin = vk::CommandBufferBeginInfo::default().flags(flags);
        // SAFETY: the buffer was just allocated and is in the initial state.
        vk_check(
            unsafe { device.raw.begin_command_buffer(commands.cmd, &begin) },
            "vkBeginCommandBuffer",
            name.to_string(),
        )?;
        Ok(commands)
    }

    /// Ends recording, submits and waits at most `limit`.
    pub fn submit_and_wait(&self, limit: Duration) -> Result<(), GpuError> {
        let device = &self.device;
        // SAFETY: the buffer is in the recording state (from `begin`).
        vk_check(
            unsafe { device.raw.end_command_buffer(self.cmd) },
            "vkEndCommandBuffer",
            "the frame's commands",
        )?;
        self.submit_recorded(limit)
    }

    /// Submits the buffer again, as recorded, and waits at most `limit`. Only for
    /// a buffer from [`Commands::begin_reusable`] whose [`Commands::submit_and_wait`]
    /// returned `Ok`.
    pub fn resubmit_and_wait(&self, limit: Duration) -> Result<(), GpuError> {
        assert!(self.reusable, "resubmitting a one-time command buffer");
        // SAFETY: the fence was signalled by the finished earlier submission and is
        // not in use by any pending one.
        vk_check(
            unsafe { self.device.raw.reset_fences(&[self.fence]) },
            "vkResetFences",
            "the frame's commands",
        )?;
        self.submit_recorded(limit)
    }

    fn submit_recorded(&self, limit: Duration) -> Result<(), GpuError> {
        let device = &self.device;
        let cmds = [self.cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // SAFETY: the buffer is executable, the fence unsignalled, and the queue is
        // used only from this thread.
        vk_check(
            unsafe { device.raw.queue_submit(device.queue, &submit, self.fence) },
            "vkQueueSubmit",
            "the frame's commands",
        )?;
        wait_fence(device, self.fence, limit, "the frame's commands")
    }
}

/// Waits at most `limit` for `fence`. On a timeout or any other failure the
/// device is marked lost: the submission may still be running, so nothing it
/// uses may be destroyed.
pub fn wait_fence(
    device: &Device,
    fence: vk::Fence,
    limit: Duration,
    what: &str,
) -> Result<(), GpuError> {
    let nanos = u64::try_from(limit.as_nanos()).unwrap_or(u64::MAX);
    // SAFETY: the fence belongs to this device; waiting has no other precondition.
    match unsafe { device.raw.wait_for_fences(&[fence], true, nanos) } {
        Ok(()) => Ok(()),
        Err(vk::Result::TIMEOUT) => {
            device.mark_lost();
            Err(GpuError::Timeout(limit, None))
        }
        Err(vk::Result::ERROR_DEVICE_LOST) => {
            device.mark_lost();
            Err(GpuError::DeviceLost)
        }
        Err(result) => {
            device.mark_lost();
            Err(GpuError::Vk {
                call: "vkWaitForFences",
                what: what.into(),
                result,
            })
        }
    }
}

impl Drop for Commands {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: the submission (if any) was waited for; freeing the pool frees its
            // command buffer; null handles are allowed.
            unsafe {
                raw.destroy_fence(self.fence, None);
                raw.destroy_command_pool(self.pool, None);
            }
        });
    }
}
