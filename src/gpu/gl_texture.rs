//! Textures as OpenGL defines them: 1D or 2D images with a chain of mip
//! levels, colour (RGBA8) or depth, and samplers built from GL's texture
//! state (filters, wrap modes, border colour, depth comparison, LOD bias).
//!
//! In: the texels of each level as f32 (RGBA, or one depth value per texel,
//! row 0 first: GL's t = 0), a command buffer recording outside rendering.
//! Out: a [`GlTexture`] in SHADER_READ_ONLY layout once the commands run,
//! views of a range of its levels, and [`GlSampler`]s. Colour texels are
//! rounded to 8 bits as GL stores an RGBA texture; depth goes into the first
//! of X8_D24 / D16 the device samples (a UNORM format: the reference value is
//! clamped to [0, 1], as GL clamps it for fixed-point depth). Refuses: levels
//! whose sizes do not halve, sizes beyond the device's limit.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::buffer::Buffer;
use super::device::Device;
use super::image::{check_size, layout, record_transition};
use super::{vk_check, GpuError};

/// The texels of one level.
#[derive(Debug, Clone, PartialEq)]
pub enum Texels {
    Rgba(Vec<[f32; 4]>),
    Depth(Vec<f32>),
}

/// One mip level.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub texels: Texels,
}

/// An uploaded texture: the image, its memory and the staging buffer the
/// upload reads (kept until the caller's fence).
pub struct GlTexture {
    pub raw: vk::Image,
    pub format: vk::Format,
    pub one_d: bool,
    pub levels: u32,
    aspect: vk::ImageAspectFlags,
    allocation: Option<Allocation>,
    _staging: Option<Buffer>,
    device: Arc<Device>,
}

/// A view of levels `base..base + count`, destroyed with this value.
pub struct GlView {
    pub raw: vk::ImageView,
    device: Arc<Device>,
}

/// GL's sampler state in Vulkan's terms.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerDesc {
    pub mag: vk::Filter,
    pub min: vk::Filter,
    /// `None`: GL's NEAREST or LINEAR minification (level `base` only).
    pub mipmap: Option<vk::SamplerMipmapMode>,
    pub wrap: [vk::SamplerAddressMode; 3],
    pub border: [f32; 4],
    pub compare: Option<vk::CompareOp>,
    pub lod_bias: f32,
}

pub struct GlSampler {
    pub raw: vk::Sampler,
    device: Arc<Device>,
}

/// The depth format GL's GL_DEPTH_COMPONENT gets here.
fn depth_format(device: &Device) -> vk::Format {
    let sampled = |f| {
        // SAFETY: `physical` belongs to the device's instance.
        let props = unsafe {
            device
                .instance
                .raw
                .get_physical_device_format_properties(device.physical, f)
        };
        props
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::SAMPLED_IMAGE)
    };
    if sampled(vk::Format::X8_D24_UNORM_PACK32) {
        vk::Format::X8_D24_UNORM_PACK32
    } else {
        vk::Format::D16_UNORM
    }
}

/// The bytes of `levels` in `format`, tightly packed, level after level.
fn texel_bytes(levels: &[Level], format: vk::Format) -> Vec<u8> {
    let unorm = |v: f32, max: f32| (v.clamp(0.0, 1.0) * max).round();
    let mut out = Vec::new();
    for l in levels {
        match &l.texels {
            Texels::Rgba(t) => {
                out.extend(t.iter().flatten().map(|&c| unorm(c, 255.0) as u8));
            }
            Texels::Depth(d) if format == vk::Format::D16_UNORM => {
                for &v in d {
                    out.extend_from_slice(&(unorm(v, 65535.0) as u16).to_le_bytes());
                }
            }
            Texels::Depth(d) => {
                for &v in d {
                    out.extend_from_slice(&(unorm(v, 16_777_215.0) as u32).to_le_bytes());
                }
            }
        }
    }
    out
}

fn bad(levels: &[Level], reason: String) -> GpuError {
    GpuError::BadSize {
        width: levels.first().map_or(0, |l| l.width),
        height: levels.first().map_or(0, |l| l.height),
        reason,
    }
}

/// Levels that halve (rounding down, at least 1) and hold one texel each.
fn check_levels(levels: &[Level], one_d: bool) -> Result<(), GpuError> {
    let Some(first) = levels.first() else {
        return Err(bad(levels, "a texture has at least one level".into()));
    };
    for (i, l) in levels.iter().enumerate() {
        let w = (first.width >> i).max(1);
        let h = if one_d { 1 } else { (first.height >> i).max(1) };
        let n = match &l.texels {
            Texels::Rgba(t) => t.len(),
            Texels::Depth(d) => d.len(),
        };
        if (l.width, l.height) != (w, h) || n != (w * h) as usize {
            return Err(bad(levels, format!("level {i} is not {w}x{h} texels")));
        }
    }
    Ok(())
}

impl GlTexture {
    /// Creates the image and records its upload and its transition to
    /// SHADER_READ_ONLY_OPTIMAL into `cmd`.
    pub fn upload(
        device: &Arc<Device>,
        cmd: vk::CommandBuffer,
        name: &str,
        one_d: bool,
        levels: &[Level],
    ) -> Result<GlTexture, GpuError> {
        check_levels(levels, one_d)?;
        let depth = matches!(levels[0].texels, Texels::Depth(_));
        let (format, aspect) = if depth {
            (depth_format(device), vk::ImageAspectFlags::DEPTH)
        } else {
            (vk::Format::R8G8B8A8_UNORM, vk::ImageAspectFlags::COLOR)
        };
        check_size(device, levels[0].width, levels[0].height)?;
        let mut texture = GlTexture::create(device, name, one_d, levels, format, aspect)?;
        let bytes = texel_bytes(levels, format);
        let staging = Buffer::with_data(
            device,
            format!("{name} staging"),
            vk::BufferUsageFlags::TRANSFER_SRC,
            &bytes,
        )?;
        texture.record_upload(cmd, staging.raw, levels);
        texture._staging = Some(staging);
        Ok(texture)
    }

    fn create(
        device: &Arc<Device>,
        name: &str,
        one_d: bool,
        levels: &[Level],
        format: vk::Format,
        aspect: vk::ImageAspectFlags,
    ) -> Result<GlTexture, GpuError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(if one_d {
                vk::ImageType::TYPE_1D
            } else {
                vk::ImageType::TYPE_2D
            })
            .format(format)
            .extent(vk::Extent3D {
                width: levels[0].width,
                height: levels[0].height,
                depth: 1,
            })
            .mip_levels(levels.len() as u32)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: the size was checked against the device limit, the levels
        // halve down from it, and the format samples on this device.
        let raw = vk_check(
            unsafe { device.raw.create_image(&info, None) },
            "vkCreateImage",
            name.to_string(),
        )?;
        let mut texture = GlTexture {
            raw,
            format,
            one_d,
            levels: levels.len() as u32,
            aspect,
            allocation: None,
            _staging: None,
            device: device.clone(),
        };
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = device.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })?;
        // SAFETY: the allocation satisfies the image's requirements.
        let bound = unsafe {
            device
                .raw
                .bind_image_memory(raw, allocation.memory(), allocation.offset())
        };
        texture.allocation = Some(allocation);
        vk_check(bound, "vkBindImageMemory", name.to_string())?;
        device.set_name(raw, name);
        Ok(texture)
    }

    fn range(&self, base: u32, count: u32) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect)
            .base_mip_level(base)
            .level_count(count)
            .layer_count(1)
    }

    fn record_upload(&self, cmd: vk::CommandBuffer, staging: vk::Buffer, levels: &[Level]) {
        let texel = if self.format == vk::Format::D16_UNORM {
            2
        } else {
            4
        };
        let mut offset = 0u64;
        let regions: Vec<vk::BufferImageCopy> = levels
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let r = vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(self.aspect)
                            .mip_level(i as u32)
                            .layer_count(1),
                    )
                    .image_extent(vk::Extent3D {
                        width: l.width,
                        height: l.height,
                        depth: 1,
                    });
                offset += (l.width * l.height * texel) as u64;
                r
            })
            .collect();
        let all = self.range(0, self.levels);
        let raw = &self.device.raw;
        // SAFETY: `cmd` records outside rendering on this device; the staging
        // buffer holds every level tightly packed in the image's format (the
        // regions' offsets add up their sizes); both live in `self` until the
        // caller's fence.
        unsafe {
            record_transition(
                raw,
                cmd,
                self.raw,
                all,
                layout::UNDEFINED,
                layout::TRANSFER_DST,
            );
            raw.cmd_copy_buffer_to_image(
                cmd,
                staging,
                self.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            );
            record_transition(
                raw,
                cmd,
                self.raw,
                all,
                layout::TRANSFER_DST,
                layout::SHADER_READ,
            );
        }
    }

    /// A view of levels `base..base + count` (clamped to the image's levels).
    pub fn view(&self, base: u32, count: u32) -> Result<GlView, GpuError> {
        let base = base.min(self.levels - 1);
        let count = count.clamp(1, self.levels - base);
        let info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(if self.one_d {
                vk::ImageViewType::TYPE_1D
            } else {
                vk::ImageViewType::TYPE_2D
            })
            .format(self.format)
            .subresource_range(self.range(base, count));
        // SAFETY: the image has memory bound; the range lies inside its levels
        // and the view type matches its dimension.
        let raw = vk_check(
            unsafe { self.device.raw.create_image_view(&info, None) },
            "vkCreateImageView",
            "texture view",
        )?;
        Ok(GlView {
            raw,
            device: self.device.clone(),
        })
    }
}

/// Vulkan's fixed border colours; `None` for any other colour.
fn border_color(c: [f32; 4]) -> Option<vk::BorderColor> {
    match c {
        [0.0, 0.0, 0.0, 0.0] => Some(vk::BorderColor::FLOAT_TRANSPARENT_BLACK),
        [0.0, 0.0, 0.0, 1.0] => Some(vk::BorderColor::FLOAT_OPAQUE_BLACK),
        [1.0, 1.0, 1.0, 1.0] => Some(vk::BorderColor::FLOAT_OPAQUE_WHITE),
        _ => None,
    }
}

impl GlSampler {
    pub fn new(device: &Arc<Device>, d: &SamplerDesc) -> Result<GlSampler, GpuError> {
        let uses_border = d.wrap.contains(&vk::SamplerAddressMode::CLAMP_TO_BORDER);
        let fixed = border_color(d.border);
        let mut custom = vk::SamplerCustomBorderColorCreateInfoEXT::default()
            .custom_border_color(vk::ClearColorValue { float32: d.border })
            .format(vk::Format::R8G8B8A8_UNORM);
        let mut info = vk::SamplerCreateInfo::default()
            .mag_filter(d.mag)
            .min_filter(d.min)
            .mipmap_mode(d.mipmap.unwrap_or(vk::SamplerMipmapMode::NEAREST))
            .address_mode_u(d.wrap[0])
            .address_mode_v(d.wrap[1])
            .address_mode_w(d.wrap[2])
            .mip_lod_bias(d.lod_bias)
            .compare_enable(d.compare.is_some())
            .compare_op(d.compare.unwrap_or(vk::CompareOp::NEVER))
            .min_lod(0.0)
            // GL's NEAREST/LINEAR minification as the Vulkan spec advises:
            // maxLod 0.25 keeps level `base` and the min/mag choice.
            .max_lod(if d.mipmap.is_some() {
                vk::LOD_CLAMP_NONE
            } else {
                0.25
            })
            .border_color(fixed.unwrap_or(vk::BorderColor::FLOAT_TRANSPARENT_BLACK));
        if uses_border && fixed.is_none() {
            if !device.custom_border_color {
                return Err(GpuError::MissingFeature {
                    device: device.summary.name.clone(),
                    what: format!(
                        "VK_EXT_custom_border_color (a border colour of {:?})",
                        d.border
                    ),
                });
            }
            info = info
                .border_color(vk::BorderColor::FLOAT_CUSTOM_EXT)
                .push_next(&mut custom);
        }
        // SAFETY: no anisotropy; a custom border colour only where the device
        // enabled the extension and its feature.
        let raw = vk_check(
            unsafe { device.raw.create_sampler(&info, None) },
            "vkCreateSampler",
            "texture sampler",
        )?;
        Ok(GlSampler {
            raw,
            device: device.clone(),
        })
    }
}

impl Drop for GlTexture {
    fn drop(&mut self) {
        let allocation = self.allocation.take();
        self.device.release(allocation, |raw| {
            // SAFETY: textures are dropped after the fence of the submission that
            // sampled them.
            unsafe { raw.destroy_image(self.raw, None) };
        });
    }
}

impl Drop for GlView {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: views are dropped after the fence of the submission that used them.
            unsafe { raw.destroy_image_view(self.raw, None) };
        });
    }
}

impl Drop for GlSampler {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: samplers are dropped after the fence of the submission that used them.
            unsafe { raw.destroy_sampler(self.raw, None) };
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texels_are_rounded_to_the_format() {
        let l = Level {
            width: 1,
            height: 1,
            texels: Texels::Rgba(vec![[0.01, 1.0, 0.0, 2.0]]),
        };
        assert_eq!(
            texel_bytes(std::slice::from_ref(&l), vk::Format::R8G8B8A8_UNORM),
            [3, 255, 0, 255]
        );
        let d = Level {
            width: 1,
            height: 1,
            texels: Texels::Depth(vec![1.0]),
        };
        assert_eq!(texel_bytes(&[d], vk::Format::D16_UNORM), [255, 255]);
    }

    #[test]
    fn levels_must_halve() {
        let level = |w: u32, h: u32| Level {
            width: w,
            height: h,
            texels: Texels::Rgba(vec![[0.0; 4]; (w * h) as usize]),
        };
        assert!(check_levels(&[level(8, 8), level(4, 4), level(2, 2)], false).is_ok());
        assert!(check_levels(&[level(8, 8), level(8, 8)], false).is_err());
        assert!(check_levels(&[level(8, 1), level(4, 1)], true).is_ok());
        assert!(check_levels(&[], false).is_err());
    }
}
