//! 2D images with one view: colour and depth targets and sampled textures.
//!
//! In: an [`ImageDesc`]. Out: an [`Image`] that owns the `VkImage`, its view and
//! its memory. Refuses: sizes of zero or beyond the device's 2D limit.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::device::Device;
use super::{vk_check, GpuError};

#[derive(Debug, Clone)]
pub struct ImageDesc {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    pub samples: vk::SampleCountFlags,
    pub aspect: vk::ImageAspectFlags,
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub desc: ImageDesc,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

/// Checks a requested size against the device before anything is allocated.
pub fn check_size(device: &Device, width: u32, height: u32) -> Result<(), GpuError> {
    let max = device.limits.max_image_dimension_2d;
    let bad = |reason: String| GpuError::BadSize {
        width,
        height,
        reason,
    };
    if width == 0 || height == 0 {
        return Err(bad("both sides must be at least 1 pixel".into()));
    }
    if width > max || height > max {
        return Err(bad(format!(
            "the device allows at most {max} pixels per side"
        )));
    }
    Ok(())
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: ImageDesc) -> Result<Self, GpuError> {
        check_size(device, desc.width, desc.height)?;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.width,
                height: desc.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: the size was checked against the device limit; the format and
        // usages are ones every Vulkan 1.3 device supports for these roles.
        let raw = vk_check(
            unsafe { device.raw.create_image(&info, None) },
            "vkCreateImage",
            desc.name.clone(),
        )?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = match device.allocate(&AllocationCreateDesc {
            name: &desc.name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        }) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image has no memory and is not in use.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let mut image = Image {
            raw,
            view: vk::ImageView::null(),
            desc,
            allocation: None,
            device: device.clone(),
        };
        // SAFETY: the allocation satisfies the image's requirements.
        let bound = unsafe {
            device
                .raw
                .bind_image_memory(raw, allocation.memory(), allocation.offset())
        };
        image.allocation = Some(allocation);
        vk_check(bound, "vkBindImageMemory", image.desc.name.clone())?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(image.desc.format)
            .subresource_range(image.subresource_range());
        // SAFETY: the image has memory bound and the view matches its format.
        image.view = vk_check(
            unsafe { device.raw.create_image_view(&view_info, None) },
            "vkCreateImageView",
            image.desc.name.clone(),
        )?;
        device.set_name(raw, &image.desc.name);
        device.set_name(image.view, &format!("{} view", image.desc.name));
        Ok(image)
    }

    pub fn subresource_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.desc.aspect)
            .level_count(1)
            .layer_count(1)
    }

    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.desc.width,
            height: self.desc.height,
        }
    }

    /// Records a layout transition of the whole image.
    pub fn transition(&self, cmd: vk::CommandBuffer, from: LayoutState, to: LayoutState) {
        // SAFETY: `cmd` is recording on this image's device, and the image is live
        // for as long as the command buffer runs (the renderer waits for the fence
        // before dropping what a command buffer used).
        unsafe {
            record_transition(
                &self.device.raw,
                cmd,
                self.raw,
                self.subresource_range(),
                from,
                to,
            )
        }
    }
}

/// The copy region of mip 0, layer 0 of a `width` x `height` colour image to or
/// from a tightly packed buffer.
pub fn whole_colour_region(width: u32, height: u32) -> [vk::BufferImageCopy; 1] {
    [vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width,
            height,
            depth: 1,
        })]
}

/// Records a copy of tightly packed texels from `buffer` into mip 0, layer 0 of
/// the colour image `image`, which is in TRANSFER_DST_OPTIMAL when it runs. Shared
/// by texture uploads and the viewer's copy into swapchain images.
///
/// # Safety
/// `cmd` must be recording on `device` outside a render pass; `buffer` must hold
/// at least `width * height` texels of the image's format; both must stay alive
/// until the command buffer has finished executing.
pub unsafe fn record_copy_from_buffer(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    buffer: vk::Buffer,
    image: vk::Image,
    width: u32,
    height: u32,
) {
    let region = whole_colour_region(width, height);
    // SAFETY: the caller guarantees the recording state, the buffer's size and
    // the lifetimes; the region covers the whole of mip 0, layer 0.
    unsafe {
        device.cmd_copy_buffer_to_image(
            cmd,
            buffer,
            image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
        )
    };
}

/// A layout together with the stages and accesses that use the image in it: one
/// side of a barrier.
pub type LayoutState = (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2);

/// The layout states shadelab's images pass through, each named once.
pub mod layout {
    use super::LayoutState;
    use ash::vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};

    const COLOR_RW: A =
        A::from_raw(A::COLOR_ATTACHMENT_WRITE.as_raw() | A::COLOR_ATTACHMENT_READ.as_raw());
    const DEPTH_RW: A = A::from_raw(
        A::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw() | A::DEPTH_STENCIL_ATTACHMENT_READ.as_raw(),
    );
    const DEPTH_TESTS: S =
        S::from_raw(S::EARLY_FRAGMENT_TESTS.as_raw() | S::LATE_FRAGMENT_TESTS.as_raw());
    const SHADERS: S = S::from_raw(S::VERTEX_SHADER.as_raw() | S::FRAGMENT_SHADER.as_raw());

    /// Contents discarded: the start of every frame and upload.
    pub const UNDEFINED: LayoutState = (L::UNDEFINED, S::TOP_OF_PIPE, A::NONE);
    /// The destination of a copy or clear.
    pub const TRANSFER_DST: LayoutState = (L::TRANSFER_DST_OPTIMAL, S::COPY, A::TRANSFER_WRITE);
    /// The source of a copy (readback, blit).
    pub const TRANSFER_SRC: LayoutState = (L::TRANSFER_SRC_OPTIMAL, S::COPY, A::TRANSFER_READ);
    /// A colour attachment being drawn (and blended) into.
    pub const COLOR_ATTACHMENT: LayoutState = (
        L::COLOR_ATTACHMENT_OPTIMAL,
        S::COLOR_ATTACHMENT_OUTPUT,
        COLOR_RW,
    );
    /// A depth attachment, tested and written.
    pub const DEPTH_ATTACHMENT: LayoutState = (L::DEPTH_ATTACHMENT_OPTIMAL, DEPTH_TESTS, DEPTH_RW);
    /// A texture sampled by either shader stage.
    pub const SHADER_READ: LayoutState =
        (L::SHADER_READ_ONLY_OPTIMAL, SHADERS, A::SHADER_SAMPLED_READ);
}

/// Records one layout transition of `range` of `image` into `cmd`. Shared by
/// [`Image::transition`] and images shadelab does not own (swapchain images).
///
/// # Safety
/// `cmd` must be recording on `device`, and `image` must stay alive until the
/// command buffer has finished executing.
pub unsafe fn record_transition(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: LayoutState,
    to: LayoutState,
) {
    let barrier = [vk::ImageMemoryBarrier2::default()
        .image(image)
        .subresource_range(range)
        .old_layout(from.0)
        .src_stage_mask(from.1)
        .src_access_mask(from.2)
        .new_layout(to.0)
        .dst_stage_mask(to.1)
        .dst_access_mask(to.2)];
    let dep = vk::DependencyInfo::default().image_memory_barriers(&barrier);
    // SAFETY: the caller guarantees `cmd` is recording on `device` and `image`
    // outlives its execution; the barrier is well formed by construction.
    unsafe { device.cmd_pipeline_barrier2(cmd, &dep) };
}

impl Drop for Image {
    fn drop(&mut self) {
        let allocation = self.allocation.take();
        self.device.release(allocation, |raw| {
            // SAFETY: the renderer waits for the fence before dropping what a command
            // buffer used; the view goes before its image.
            unsafe {
                raw.destroy_image_view(self.view, None);
                raw.destroy_image(self.raw, None);
            }
        });
    }
}

/// Records a blit of `src` (`src_extent`) over the whole of `dst`
/// (`dst_extent`), scaled with the nearest sample where the sizes differ (the
/// viewer: the RGBA32F picture into an 8-bit UNORM swapchain image; the format
/// conversion clamps to [0, 1] without sRGB encoding, the rule the PNG writer
/// follows), turned upright: the picture holds GL's bottom row first.
///
/// # Safety
/// `cmd` is recording outside rendering; `src` is in TRANSFER_SRC_OPTIMAL and
/// `dst` in TRANSFER_DST_OPTIMAL, at least `src_extent` and `dst_extent`
/// large, and the device supports blits between their formats (every Vulkan
/// device does for RGBA32F to the swapchain's UNORM formats, with nearest
/// filtering).
pub unsafe fn record_blit(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    src: vk::Image,
    src_extent: vk::Extent2D,
    dst: vk::Image,
    dst_extent: vk::Extent2D,
) {
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .layer_count(1);
    let corner = |e: vk::Extent2D| vk::Offset3D {
        x: e.width as i32,
        y: e.height as i32,
        z: 1,
    };
    let region = [vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(src_extent)])
        .dst_subresource(layers)
        // Turned upright: the picture holds GL's bottom row first.
        .dst_offsets([
            vk::Offset3D {
                x: 0,
                y: dst_extent.height as i32,
                z: 0,
            },
            vk::Offset3D {
                x: dst_extent.width as i32,
                y: 0,
                z: 1,
            },
        ])];
    // SAFETY: the caller guarantees the layouts, sizes and format support.
    unsafe {
        device.cmd_blit_image(
            cmd,
            src,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            dst,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
            vk::Filter::NEAREST,
        )
    };
}
