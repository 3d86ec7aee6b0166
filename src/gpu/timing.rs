//! GPU timestamps around the draw.
//!
//! In: a command buffer being recorded. Out: the time between the two timestamps
//! in milliseconds, or `None` when the queue has no timestamps (a device is
//! allowed to lack them; the draw still happens).

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use super::{vk_check, GpuError};

pub struct TimestampQueries {
    pub raw: vk::QueryPool,
    device: Arc<Device>,
}

impl TimestampQueries {
    /// `None` when the graphics queue does not support timestamps.
    pub fn new(device: &Arc<Device>) -> Result<Option<Self>, GpuError> {
        if device.limits.timestamp_valid_bits == 0 {
            return Ok(None);
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(2);
        // SAFETY: the queue family supports timestamps (valid bits > 0).
        let raw = vk_check(
            unsafe { device.raw.create_query_pool(&info, None) },
            "vkCreateQueryPool",
            "draw timestamps",
        )?;
        device.set_name(raw, "draw timestamps");
        Ok(Some(TimestampQueries {
            raw,
            device: device.clone(),
        }))
    }

    /// Records the reset; must come before `begin_rendering`.
    pub fn reset(&self, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording outside a render pass instance.
        unsafe { self.device.raw.cmd_reset_query_pool(cmd, self.raw, 0, 2) };
    }

    /// Records timestamp 0 (`first`) or 1.
    pub fn write(&self, cmd: vk::CommandBuffer, first: bool) {
        let (stage, index) = if first {
            (vk::PipelineStageFlags2::TOP_OF_PIPE, 0)
        } else {
            (vk::PipelineStageFlags2::ALL_GRAPHICS, 1)
        };
        // SAFETY: the query was reset earlier in this command buffer.
        unsafe {
            self.device
                .raw
                .cmd_write_timestamp2(cmd, stage, self.raw, index)
        };
    }

    /// The draw's GPU time after the fence signalled.
    pub fn elapsed_ms(&self) -> Option<f64> {
        let mut ticks = [0u64; 2];
        // SAFETY: the command buffer that wrote both queries has completed.
        let got = unsafe {
            self.device.raw.get_query_pool_results(
                self.raw,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64,
            )
        };
        got.ok()?;
        let bits = self.device.limits.timestamp_valid_bits;
        let mask = if bits >= 64 {
            u64::MAX
        } else {
            (1u64 << bits) - 1
        };
        let delta = (ticks[1] & mask).wrapping_sub(ticks[0] & mask) & mask;
        Some(delta as f64 * self.device.limits.timestamp_period / 1e6)
    }
}

impl Drop for TimestampQueries {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: the results were read (or the submission finished) before drop.
            unsafe { raw.destroy_query_pool(self.raw, None) };
        });
    }
}
