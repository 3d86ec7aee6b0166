//! The offscreen target one picture is drawn into.
//!
//! In: a size, a sample count (1 or 4) and a background colour. Out: an
//! [`OffscreenTarget`]: an RGBA32F colour image (float, so NaN and values outside
//! [0, 1] survive to the readback), a D32 depth buffer and, with 4x MSAA, a
//! single-sampled image the colour is resolved into. The commands that open and
//! close dynamic rendering on it are recorded here, and those that open it again
//! on what was drawn, after a readback ([`OffscreenTarget::resume`]). Refuses: other sample counts
//! and sample counts the device lacks.

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use super::image::{check_size, layout, Image, ImageDesc};
use super::GpuError;

pub const COLOR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct OffscreenTarget {
    /// Drawn into; multisampled with MSAA.
    pub color: Image,
    /// With MSAA: the single-sampled image `color` is resolved into.
    pub resolve: Option<Image>,
    pub depth: Image,
    pub samples: vk::SampleCountFlags,
}

/// The Vulkan sample count for `--msaa N`.
pub fn sample_count(device: &Device, msaa: u32) -> Result<vk::SampleCountFlags, GpuError> {
    let offered = device.limits.color_samples & device.limits.depth_samples;
    let flag = match msaa {
        1 => vk::SampleCountFlags::TYPE_1,
        4 => vk::SampleCountFlags::TYPE_4,
        n => return Err(GpuError::BadMsaa(n, "only 1 and 4 are supported".into())),
    };
    if !offered.contains(flag) {
        return Err(GpuError::BadMsaa(
            msaa,
            format!("sample counts {offered:?}"),
        ));
    }
    Ok(flag)
}

impl OffscreenTarget {
    pub fn new(device: &Arc<Device>, width: u32, height: u32, msaa: u32) -> Result<Self, GpuError> {
        check_size(device, width, height)?;
        let samples = sample_count(device, msaa)?;
        let multisampled = samples != vk::SampleCountFlags::TYPE_1;
        let color_desc = |name: &str, samples, usage| ImageDesc {
            name: name.into(),
            width,
            height,
            format: COLOR_FORMAT,
            usage,
            samples,
            aspect: vk::ImageAspectFlags::COLOR,
        };
        let (color, resolve) = if multisampled {
            (
                Image::new(
                    device,
                    color_desc(
                        "colour target (4x MSAA)",
                        samples,
                        vk::ImageUsageFlags::COLOR_ATTACHMENT,
                    ),
                )?,
                Some(Image::new(
                    device,
                    color_desc(
                        "colour target (resolved)",
                        vk::SampleCountFlags::TYPE_1,
                        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                    ),
                )?),
            )
        } else {
            (
                Image::new(
                    device,
                    color_desc(
                        "colour target",
                        samples,
                        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                    ),
                )?,
                None,
            )
        };
        let depth = Image::new(
            device,
            ImageDesc {
                name: "depth buffer".into(),
                width,
                height,
                format: DEPTH_FORMAT,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                samples,
                aspect: vk::ImageAspectFlags::DEPTH,
            },
        )?;
        Ok(OffscreenTarget {
            color,
            resolve,
            depth,
            samples,
        })
    }

    /// The single-sampled image holding the final picture.
    pub fn output(&self) -> &Image {
        self.resolve.as_ref().unwrap_or(&self.color)
    }

    /// Records the transitions into attachment layouts and opens dynamic rendering
    /// with the colour cleared to `background` (alpha 1) and depth cleared to 1.
    pub fn begin(&self, device: &Device, cmd: vk::CommandBuffer, background: [f32; 3]) {
        self.color
            .transition(cmd, layout::UNDEFINED, layout::COLOR_ATTACHMENT);
        if let Some(r) = &self.resolve {
            r.transition(cmd, layout::UNDEFINED, layout::COLOR_ATTACHMENT);
        }
        self.depth
            .transition(cmd, layout::UNDEFINED, layout::DEPTH_ATTACHMENT);
        self.open_rendering(device, cmd, vk::AttachmentLoadOp::CLEAR, background);
    }

    /// Opens rendering again after [`OffscreenTarget::end`] (and a readback of
    /// the output), keeping what was drawn: `shader-test` reads the picture back
    /// between draws. Single-sampled targets only.
    pub fn resume(&self, device: &Device, cmd: vk::CommandBuffer) {
        debug_assert!(
            self.resolve.is_none(),
            "resume needs a single-sampled target"
        );
        self.color
            .transition(cmd, layout::TRANSFER_SRC, layout::COLOR_ATTACHMENT);
        self.open_rendering(device, cmd, vk::AttachmentLoadOp::LOAD, [0.0; 3]);
    }

    /// Begins dynamic rendering on the attachments, already in attachment
    /// layouts, loading or clearing them.
    fn open_rendering(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        load: vk::AttachmentLoadOp,
        background: [f32; 3],
    ) {
        let mut color = vk::RenderingAttachmentInfo::default()
            .image_view(self.color.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(load)
            // Depth is not kept between passes: nothing reads it after a resume.
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: [background[0], background[1], background[2], 1.0],
                },
            });
        if let Some(r) = &self.resolve {
            color = color
                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                .resolve_image_view(r.view)
                .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                // The multisampled image is only needed until it is resolved.
                .store_op(vk::AttachmentStoreOp::DONT_CARE);
        }
        let color = [color];
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(load)
            // Depth is not kept between passes: nothing reads it after a resume.
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        let info = vk::RenderingInfo::default()
            .render_area(self.color.extent().into())
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording; the attachments are in the layouts named in
        // `info` and match the pipeline's formats and samples.
        unsafe { device.raw.cmd_begin_rendering(cmd, &info) };
    }

    /// Closes rendering and moves the output image to TRANSFER_SRC for readback.
    pub fn end(&self, device: &Device, cmd: vk::CommandBuffer) {
        // SAFETY: `begin` opened rendering on this command buffer.
        unsafe { device.raw.cmd_end_rendering(cmd) };
        self.output()
            .transition(cmd, layout::COLOR_ATTACHMENT, layout::TRANSFER_SRC);
    }
}
