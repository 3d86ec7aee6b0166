//! Reading the picture back to the CPU.
//!
//! In: the target's single-sampled RGBA32F image in TRANSFER_SRC layout. Out: the
//! pixels as f32 RGBA, row 0 at the top, exactly as the shader wrote them (NaN
//! and infinities included), with counts of the non-finite pixels.

use ash::vk;
use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use super::image::Image;
use super::GpuError;

/// A host-visible buffer the output image is copied into.
pub struct Readback {
    pub buffer: Buffer,
    width: u32,
    height: u32,
}

/// Pixels whose channels are not all finite.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NonFinite {
    pub nan_pixels: usize,
    pub inf_pixels: usize,
    pub first_bad_pixel: Option<(u32, u32)>,
}

/// Counts pixels with a NaN channel and (separately) pixels with an infinite one;
/// `first_bad_pixel` is the first of either in reading order.
pub fn count_non_finite(rgba: &[f32], width: u32) -> NonFinite {
    let mut out = NonFinite::default();
    for (i, px) in rgba.chunks_exact(4).enumerate() {
        let nan = px.iter().any(|c| c.is_nan());
        let inf = px.iter().any(|c| c.is_infinite());
        out.nan_pixels += nan as usize;
        out.inf_pixels += inf as usize;
        if (nan || inf) && out.first_bad_pixel.is_none() && width > 0 {
            out.first_bad_pixel = Some((i as u32 % width, i as u32 / width));
        }
    }
    out
}

impl Readback {
    pub fn new(device: &Arc<Device>, width: u32, height: u32) -> Result<Self, GpuError> {
        let size = width as u64 * height as u64 * 16;
        Ok(Readback {
            buffer: Buffer::new(device, BufferDesc::gpu_to_cpu("readback", size))?,
            width,
            height,
        })
    }

    /// Records the copy and the barrier that makes it visible to the host.
    pub fn record(&self, device: &Device, cmd: vk::CommandBuffer, image: &Image) {
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: self.width,
                height: self.height,
                depth: 1,
            })];
        let barrier = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        let dep = vk::DependencyInfo::default().memory_barriers(&barrier);
        // SAFETY: `cmd` is recording outside rendering; the image is in
        // TRANSFER_SRC_OPTIMAL and the buffer holds width * height * 16 bytes.
        unsafe {
            device.raw.cmd_copy_image_to_buffer(
                cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                self.buffer.raw,
                &region,
            );
            device.raw.cmd_pipeline_barrier2(cmd, &dep);
        }
    }

    /// The pixels, once the submission has completed.
    pub fn pixels(&self) -> Vec<f32> {
        let n = self.width as usize * self.height as usize * 4;
        // The mapping may not be 4-byte aligned for a slice cast; this copies.
        bytemuck::pod_collect_to_vec(&self.buffer.mapped()[..n * 4])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_and_inf_pixels_are_counted_with_the_first_place() {
        let mut px = vec![0.5f32; 4 * 6];
        px[4 * 4 + 1] = f32::NAN;
        px[4 * 5 + 3] = f32::INFINITY;
        px[4 * 5] = f32::NAN;
        let c = count_non_finite(&px, 3);
        assert_eq!(c.nan_pixels, 2);
        assert_eq!(c.inf_pixels, 1);
        assert_eq!(c.first_bad_pixel, Some((1, 1)));
        assert_eq!(count_non_finite(&[1.0; 8], 2), NonFinite::default());
    }
}
