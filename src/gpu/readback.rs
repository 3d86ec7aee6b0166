//! Reading the picture back to the CPU.
//!
//! In: the target's single-sampled RGBA32F image in TRANSFER_SRC layout. Out: the
//! pixels as f32 RGBA, row 0 at the top, exactly as the shader wrote them (NaN
//! and infinities included), with counts of the non-finite pixels.
//!
//! Where the device offers VK_EXT_external_memory_host, the memory of the
//! returned `Vec` itself is imported as the copy's destination, so the picture
//! exists once on the host instead of twice (a mapped buffer and the copy out of
//! it: 4 MiB each at 512x512). Elsewhere, or when the driver cannot import, the
//! copy goes to a host-visible buffer and the pixels are copied out of it.

use ash::vk;
use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use super::image::Image;
use super::{vk_check, GpuError};

/// Where the copy of the output image lands.
pub struct Readback {
    storage: Storage,
    width: u32,
    height: u32,
}

enum Storage {
    Imported(Imported),
    Buffer(Buffer),
}

/// A buffer whose memory is the host memory of `pixels`, imported.
struct Imported {
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    /// Owns the memory the device writes into. The picture starts `offset` floats
    /// in, at the first address the device can import; its length stays 0 until
    /// the copy has landed.
    pixels: Vec<f32>,
    offset: usize,
    device: Arc<Device>,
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
        let storage = match Imported::new(device, size)? {
            Some(imported) => Storage::Imported(imported),
            None => Storage::Buffer(Buffer::new(
                device,
                BufferDesc::gpu_to_cpu("readback", size),
            )?),
        };
        Ok(Readback {
            storage,
            width,
            height,
        })
    }

    /// The copy into a host-visible buffer even where importing is offered: the
    /// path of other devices, for comparing the two.
    #[cfg(test)]
    fn through_buffer(device: &Arc<Device>, width: u32, height: u32) -> Result<Self, GpuError> {
        let size = width as u64 * height as u64 * 16;
        Ok(Readback {
            storage: Storage::Buffer(Buffer::new(
                device,
                BufferDesc::gpu_to_cpu("readback", size),
            )?),
            width,
            height,
        })
    }

    fn raw_buffer(&self) -> vk::Buffer {
        match &self.storage {
            Storage::Imported(i) => i.buffer,
            Storage::Buffer(b) => b.raw,
        }
    }

    /// Records the copy and the barrier that makes it visible to the host.
    pub fn record(&self, device: &Device, cmd: vk::CommandBuffer, image: &Image) {
        let region = super::image::whole_colour_region(self.width, self.height);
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
                self.raw_buffer(),
                &region,
            );
            device.raw.cmd_pipeline_barrier2(cmd, &dep);
        }
    }

    /// The pixels, once the submission that copied them has completed.
    pub fn into_pixels(self) -> Vec<f32> {
        let n = self.width as usize * self.height as usize * 4;
        match self.storage {
            Storage::Imported(mut imported) => {
                let offset = imported.offset;
                let mut pixels = std::mem::take(&mut imported.pixels);
                // The buffer and its memory go first: freeing imported memory
                // leaves the host allocation to its owner, `pixels`.
                drop(imported);
                // SAFETY: the completed copy wrote n floats at `offset`, inside the
                // capacity; `copy` allows the overlap of moving them to the front,
                // after which the first n floats are initialised.
                unsafe {
                    let base = pixels.as_mut_ptr();
                    std::ptr::copy(base.add(offset), base, n);
                    pixels.set_len(n);
                }
                pixels
            }
            // The mapping may not be 4-byte aligned for a slice cast; this copies.
            Storage::Buffer(buffer) => bytemuck::pod_collect_to_vec(&buffer.mapped()[..n * 4]),
        }
    }
}

impl Imported {
    /// `None` when the device cannot import host memory for a transfer
    /// destination: the caller falls back to an allocated buffer.
    fn new(device: &Arc<Device>, size: u64) -> Result<Option<Self>, GpuError> {
        let Some(host) = &device.host_import else {
            return Ok(None);
        };
        let handle = vk::ExternalMemoryHandleTypeFlags::HOST_ALLOCATION_EXT;
        let instance = &device.instance.raw;
        let query = vk::PhysicalDeviceExternalBufferInfo::default()
            .usage(vk::BufferUsageFlags::TRANSFER_DST)
            .handle_type(handle);
        let mut external = vk::ExternalBufferProperties::default();
        // SAFETY: the physical device belongs to this instance.
        unsafe {
            instance.get_physical_device_external_buffer_properties(
                device.physical,
                &query,
                &mut external,
            )
        };
        if !external
            .external_memory_properties
            .external_memory_features
            .contains(vk::ExternalMemoryFeatureFlags::IMPORTABLE)
        {
            return Ok(None);
        }

        let alignment = host.alignment.max(4);
        let import_size = size.next_multiple_of(alignment);
        // Room to start at an aligned address wherever the allocator puts the Vec.
        // Host memory the allocator refuses is left to the buffer path to report.
        let mut pixels: Vec<f32> = Vec::new();
        if pixels
            .try_reserve_exact(((import_size + alignment) / 4) as usize)
            .is_err()
        {
            return Ok(None);
        }
        let base = pixels.as_ptr() as usize;
        let start = base.next_multiple_of(alignment as usize);
        let mut imported = Imported {
            buffer: vk::Buffer::null(),
            memory: vk::DeviceMemory::null(),
            offset: (start - base) / 4,
            pixels,
            device: device.clone(),
        };

        let mut external_info = vk::ExternalMemoryBufferCreateInfo::default().handle_types(handle);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(vk::BufferUsageFlags::TRANSFER_DST)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .push_next(&mut external_info);
        // SAFETY: the create info is complete and the device is alive.
        imported.buffer = vk_check(
            unsafe { device.raw.create_buffer(&info, None) },
            "vkCreateBuffer",
            "readback (imported)",
        )?;
        // SAFETY: the buffer was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(imported.buffer) };
        let mut pointer_props = vk::MemoryHostPointerPropertiesEXT::default();
        // SAFETY: `start` lies inside the Vec's allocation and is aligned as the
        // extension requires; the call only inspects the address.
        let queried = unsafe {
            (host.functions.fp().get_memory_host_pointer_properties_ext)(
                device.raw.handle(),
                handle,
                start as *const std::ffi::c_void,
                &mut pointer_props,
            )
        };
        // SAFETY: the physical device belongs to this instance.
        let memory_props =
            unsafe { instance.get_physical_device_memory_properties(device.physical) };
        // Coherent memory, so the host sees the copy without invalidating ranges.
        let wanted = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        let memory_type = (0..memory_props.memory_type_count).find(|&i| {
            let bit = 1 << i;
            requirements.memory_type_bits & pointer_props.memory_type_bits & bit != 0
                && memory_props.memory_types[i as usize]
                    .property_flags
                    .contains(wanted)
        });
        let fits = requirements.size <= import_size
            && start.is_multiple_of(requirements.alignment.max(1) as usize);
        let Some(memory_type) = memory_type.filter(|_| queried == vk::Result::SUCCESS && fits)
        else {
            return Ok(None);
        };

        let mut import = vk::ImportMemoryHostPointerInfoEXT::default()
            .handle_type(handle)
            .host_pointer(start as *mut std::ffi::c_void);
        let allocate = vk::MemoryAllocateInfo::default()
            .allocation_size(import_size)
            .memory_type_index(memory_type)
            .push_next(&mut import);
        // SAFETY: the pointer and size are multiples of the import alignment and
        // lie inside `pixels`, which outlives the memory (see `Drop`).
        imported.memory = match unsafe { device.raw.allocate_memory(&allocate, None) } {
            Ok(m) => m,
            Err(_) => return Ok(None),
        };
        // SAFETY: the memory satisfies the buffer's requirements at offset 0.
        let bound = unsafe {
            device
                .raw
                .bind_buffer_memory(imported.buffer, imported.memory, 0)
        };
        vk_check(bound, "vkBindBufferMemory", "readback (imported)")?;
        device.set_name(imported.buffer, "readback (imported host memory)");
        Ok(Some(imported))
    }
}

impl Drop for Imported {
    fn drop(&mut self) {
        if self.device.is_lost() {
            // The driver may still be copying into the pixels' memory: leak it
            // with the buffer rather than free what it writes to.
            std::mem::forget(std::mem::take(&mut self.pixels));
            return;
        }
        // SAFETY: the renderer waits for the fence before dropping the readback, so
        // neither object is in use; null handles (a half-made import) are ignored.
        unsafe {
            self.device.raw.destroy_buffer(self.buffer, None);
            self.device.raw.free_memory(self.memory, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::commands::Commands;
    use crate::gpu::instance::Instance;
    use crate::gpu::target::OffscreenTarget;
    use std::time::Duration;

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

    const BACKGROUND: [f32; 3] = [0.25, 0.5, 0.75];
    const PATCH: [f32; 4] = [1.5, -2.0, 0.125, 0.0];
    /// x, y, width, height of the patch cleared to `PATCH`.
    const RECT: (u32, u32, u32, u32) = (3, 2, 7, 5);

    /// Clears a width x height target to `BACKGROUND` with `PATCH` in `RECT`, and
    /// reads it back through `readback`.
    fn draw_and_read(
        device: &Arc<Device>,
        width: u32,
        height: u32,
        readback: Readback,
    ) -> Vec<f32> {
        let target = OffscreenTarget::new(device, width, height, 1).unwrap();
        let commands = Commands::begin(device, "readback test").unwrap();
        target.begin(device, commands.cmd, BACKGROUND);
        let (x, y, w, h) = RECT;
        let attachment = [vk::ClearAttachment {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            color_attachment: 0,
            clear_value: vk::ClearValue {
                color: vk::ClearColorValue { float32: PATCH },
            },
        }];
        let rect = [vk::ClearRect {
            rect: vk::Rect2D {
                offset: vk::Offset2D {
                    x: x as i32,
                    y: y as i32,
                },
                extent: vk::Extent2D {
                    width: w,
                    height: h,
                },
            },
            base_array_layer: 0,
            layer_count: 1,
        }];
        // SAFETY: rendering is open on the target, and the rect lies inside it.
        unsafe {
            device
                .raw
                .cmd_clear_attachments(commands.cmd, &attachment, &rect)
        };
        target.end(device, commands.cmd);
        readback.record(device, commands.cmd, target.output());
        commands.submit_and_wait(Duration::from_secs(5)).unwrap();
        readback.into_pixels()
    }

    fn expected(width: u32, height: u32) -> Vec<f32> {
        let (rx, ry, rw, rh) = RECT;
        (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .flat_map(|(x, y)| {
                if (rx..rx + rw).contains(&x) && (ry..ry + rh).contains(&y) {
                    PATCH
                } else {
                    [BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1.0]
                }
            })
            .collect()
    }

    #[test]
    fn imported_and_buffered_readbacks_return_the_same_pixels_in_place() {
        let instance = Instance::new(true).unwrap();
        let device = Device::new(instance, None, true).unwrap();
        // Sizes whose byte counts are and are not multiples of a page.
        for (width, height) in [(37, 23), (64, 64), (512, 512)] {
            let imported = Readback::new(&device, width, height).unwrap();
            if device.host_import.is_some() {
                assert!(
                    matches!(imported.storage, Storage::Imported(_)),
                    "a device that offers VK_EXT_external_memory_host imports"
                );
            }
            let via_import = draw_and_read(&device, width, height, imported);
            let buffered = Readback::through_buffer(&device, width, height).unwrap();
            let via_buffer = draw_and_read(&device, width, height, buffered);
            let want = expected(width, height);
            assert_eq!(via_import.len(), want.len());
            assert!(via_import == want, "imported readback at {width}x{height}");
            assert!(via_buffer == want, "buffered readback at {width}x{height}");
        }
        let messages = device.instance.messages();
        assert!(messages.is_empty(), "{messages:#?}");
    }
}
