//! The viewer's frame path on lavapipe with the validation layers on: frames
//! recorded with `Renderer::record_live` into a target kept between frames are
//! the pictures `render` makes, and the blit into an 8-bit window image gives
//! the bytes the PNG gets.

mod common;

use ash::vk;
use common::*;
use shadelab::camera::OrbitCamera;
use shadelab::gpu::buffer::{Buffer, BufferDesc};
use shadelab::gpu::commands::Commands;
use shadelab::gpu::image::{record_blit, Image, ImageDesc};
use shadelab::render::{LiveTarget, RenderOutput, RenderSettings, Renderer};

/// Out-of-range values in both directions: a background below 0 and above 1,
/// and a tint that drives the lit side past 1.
fn settings(azimuth_deg: f64) -> RenderSettings {
    let mut s = RenderSettings {
        background: [1.5, -0.5, 0.25],
        camera: OrbitCamera {
            azimuth_deg,
            elevation_deg: 25.0,
            distance: 3.0,
            ..OrbitCamera::default()
        },
        ..front_view(48)
    };
    s.params.insert("tint".into(), vec![3.0, 1.0, 0.4]);
    s
}

/// One live frame, submitted and waited for; the picture read back.
fn live_frame(
    r: &mut Renderer,
    live: &mut Option<LiveTarget>,
    settings: &RenderSettings,
) -> (RenderOutput, bool) {
    let commands = Commands::begin(r.device(), "live frame").unwrap();
    let frame = r
        .record_live(live, commands.cmd, &lit_pair(), &cube(), None, settings)
        .unwrap();
    commands.submit_and_wait(r.fence_timeout()).unwrap();
    let picture = r.read_live(live.as_ref().unwrap()).unwrap();
    (picture, frame.pipeline_reused)
}

#[test]
fn live_frames_are_the_pictures_render_makes() {
    let mut r = renderer(None);
    let mut live = None;
    for (i, azimuth) in [30.0, 75.0, 30.0].into_iter().enumerate() {
        let s = settings(azimuth);
        let (picture, reused) = live_frame(&mut r, &mut live, &s);
        assert_eq!(reused, i > 0, "the pipeline is made once");
        let rendered = r.render(&lit_pair(), &cube(), None, &s).unwrap();
        assert_eq!(picture.rgba, rendered.rgba, "frame {i} differs from render");
        assert!(
            covered(&picture, s.background).len() > 100,
            "frame {i} is empty"
        );
    }
    // A new size makes a new target; the same scene again draws the same.
    let mut small = settings(30.0);
    small.size = (20, 12);
    let (picture, _) = live_frame(&mut r, &mut live, &small);
    assert_eq!((picture.width, picture.height), (20, 12));
    assert_eq!(
        picture.rgba,
        r.render(&lit_pair(), &cube(), None, &small).unwrap().rgba
    );
    assert_clean(&r);
}

#[test]
fn the_blit_into_a_window_image_gives_the_png_bytes() {
    let mut r = renderer(None);
    let mut live = None;
    let s = settings(40.0);
    let (w, h) = s.size;
    for format in [vk::Format::R8G8B8A8_UNORM, vk::Format::B8G8R8A8_UNORM] {
        let device = r.device().clone();
        let window = Image::new(
            &device,
            ImageDesc {
                name: format!("window stand-in {format:?}"),
                width: w,
                height: h,
                format,
                // As a swapchain image: an attachment, and a copy source here.
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSFER_DST
                    | vk::ImageUsageFlags::TRANSFER_SRC,
                samples: vk::SampleCountFlags::TYPE_1,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )
        .unwrap();
        let bytes = Buffer::new(
            &device,
            BufferDesc::gpu_to_cpu("window bytes", u64::from(w * h * 4)),
        )
        .unwrap();
        let commands = Commands::begin(&device, "frame and blit").unwrap();
        let cmd = commands.cmd;
        let frame = r
            .record_live(&mut live, cmd, &lit_pair(), &cube(), None, &s)
            .unwrap();
        let undefined = (
            vk::ImageLayout::UNDEFINED,
            vk::PipelineStageFlags2::ALL_TRANSFER,
            vk::AccessFlags2::NONE,
        );
        let dst = (
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::PipelineStageFlags2::ALL_TRANSFER,
            vk::AccessFlags2::TRANSFER_WRITE,
        );
        let src = (
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            vk::PipelineStageFlags2::ALL_TRANSFER,
            vk::AccessFlags2::TRANSFER_READ,
        );
        window.transition(cmd, undefined, dst);
        // SAFETY: recording outside rendering; the picture is in TRANSFER_SRC
        // (left there by record_live), the window image was just moved to
        // TRANSFER_DST, and both are w x h.
        unsafe {
            record_blit(
                &device.raw,
                cmd,
                frame.image,
                frame.extent,
                window.raw,
                frame.extent,
            )
        };
        window.transition(cmd, dst, src);
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: w,
                height: h,
                depth: 1,
            })];
        let to_host = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        // SAFETY: the image is in TRANSFER_SRC and the buffer holds w * h texels.
        unsafe {
            device.raw.cmd_copy_image_to_buffer(
                cmd,
                window.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                bytes.raw,
                &region,
            );
            device.raw.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().memory_barriers(&to_host),
            );
        }
        commands.submit_and_wait(r.fence_timeout()).unwrap();

        let png = r.read_live(live.as_ref().unwrap()).unwrap().rgb8();
        let shown: Vec<u8> = bytes.mapped()[..(w * h * 4) as usize]
            .chunks_exact(4)
            .flat_map(|p| match format {
                vk::Format::B8G8R8A8_UNORM => [p[2], p[1], p[0]],
                _ => [p[0], p[1], p[2]],
            })
            .collect();
        // The background's out-of-range channels clamp like the PNG's.
        assert_eq!(&shown[..3], &[255, 0, 64], "{format:?}");
        let off = png
            .iter()
            .zip(&shown)
            .filter(|(a, b)| a.abs_diff(**b) > 0)
            .count();
        assert_eq!(off, 0, "{format:?}: {off} channels differ from the PNG");
    }
    assert_clean(&r);
}
