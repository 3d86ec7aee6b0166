//! Sampled textures: the scene's normal map and placeholders for other samplers.
//!
//! In: an RGBA8 image (row 0 at the top, v = 0) and a command buffer being
//! recorded. Out: a [`SampledTexture`]: an R16G16B16A16_UNORM image (UNORM, not
//! sRGB: a normal map is data, not colour) in SHADER_READ_ONLY layout once the
//! commands run, and a linear, repeating sampler.
//!
//! Why 16 bits for 8-bit data: every 8-bit value k/255 is exactly (257 k)/65535, so
//! the texels are unchanged, but drivers that filter 8-bit formats in 8-bit fixed
//! point (lavapipe does) round the *filtered* value to 1/255. A normal map's
//! filtered normal feeds a specular power, which magnifies that rounding into
//! visible error; at 16 bits the filter is exact to about 1/65535. Linear filtering
//! of R16G16B16A16_UNORM is a required Vulkan format feature. The staging buffer lives in the texture
//! until it is dropped, after the frame's fence.

use ash::vk;
use std::sync::Arc;

use super::buffer::Buffer;
use super::device::Device;
use super::image::{layout, record_copy_from_buffer, Image, ImageDesc};
use super::{vk_check, GpuError};

pub struct SampledTexture {
    pub image: Image,
    pub sampler: vk::Sampler,
    // Read by the upload copy; kept until the frame's fence has signalled.
    _staging: Buffer,
    device: Arc<Device>,
}

impl SampledTexture {
    /// Creates the texture and records its upload into `cmd`.
    pub fn upload(
        device: &Arc<Device>,
        cmd: vk::CommandBuffer,
        name: &str,
        width: u32,
        height: u32,
        rgba8: &[u8],
    ) -> Result<Self, GpuError> {
        let expected = width as usize * height as usize * 4;
        if rgba8.len() != expected {
            return Err(GpuError::BadSize {
                width,
                height,
                reason: format!(
                    "texture '{name}' has {} bytes, expected {expected}",
                    rgba8.len()
                ),
            });
        }
        let rgba16: Vec<u16> = rgba8.iter().map(|&c| c as u16 * 257).collect();
        let staging = Buffer::with_data(
            device,
            format!("{name} staging"),
            vk::BufferUsageFlags::TRANSFER_SRC,
            bytemuck::cast_slice(&rgba16),
        )?;
        let image = Image::new(
            device,
            ImageDesc {
                name: name.to_string(),
                width,
                height,
                format: vk::Format::R16G16B16A16_UNORM,
                usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
                samples: vk::SampleCountFlags::TYPE_1,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::REPEAT)
            .address_mode_w(vk::SamplerAddressMode::REPEAT)
            .max_lod(0.0);
        // SAFETY: a plain sampler; no anisotropy or compare features are used.
        let sampler = vk_check(
            unsafe { device.raw.create_sampler(&sampler_info, None) },
            "vkCreateSampler",
            name.to_string(),
        )?;
        device.set_name(sampler, &format!("{name} sampler"));

        image.transition(cmd, layout::UNDEFINED, layout::TRANSFER_DST);
        // SAFETY: `cmd` is recording outside rendering; the staging buffer holds
        // exactly width * height * 8 bytes (four u16 channels), the image is in
        // TRANSFER_DST by then, and both live in the returned texture.
        unsafe { record_copy_from_buffer(&device.raw, cmd, staging.raw, image.raw, width, height) };
        image.transition(cmd, layout::TRANSFER_DST, layout::SHADER_READ);
        Ok(SampledTexture {
            image,
            sampler,
            _staging: staging,
            device: device.clone(),
        })
    }
}

impl Drop for SampledTexture {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: textures are dropped after the fence of the frame that sampled them.
            unsafe { raw.destroy_sampler(self.sampler, None) };
        });
    }
}
