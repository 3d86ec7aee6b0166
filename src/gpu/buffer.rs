//! Buffers: vertex, index, uniform and readback, with their memory.
//!
//! In: a [`BufferDesc`]. Out: a [`Buffer`] that owns the `VkBuffer` and its
//! allocation. Host-visible buffers are written and read through their mapping.
//! Refuses: zero-sized buffers and allocations the device cannot satisfy.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::device::Device;
use super::{vk_check, GpuError};

#[derive(Debug, Clone)]
pub struct BufferDesc {
    pub name: String,
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    pub location: MemoryLocation,
}

impl BufferDesc {
    /// A buffer the CPU writes once and the GPU reads (vertices, indices, uniforms):
    /// on lavapipe and on unified-memory GPUs this is the only copy there is.
    pub fn cpu_to_gpu(name: impl Into<String>, size: u64, usage: vk::BufferUsageFlags) -> Self {
        BufferDesc {
            name: name.into(),
            size,
            usage,
            location: MemoryLocation::CpuToGpu,
        }
    }

    /// A buffer the GPU writes and the CPU reads back.
    pub fn gpu_to_cpu(name: impl Into<String>, size: u64) -> Self {
        BufferDesc {
            name: name.into(),
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        }
    }
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub desc: BufferDesc,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: BufferDesc) -> Result<Self, GpuError> {
        let size = desc.size.max(4);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: the create info is complete and the device is alive.
        let raw = vk_check(
            unsafe { device.raw.create_buffer(&info, None) },
            "vkCreateBuffer",
            desc.name.clone(),
        )?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device.allocate(&AllocationCreateDesc {
            name: &desc.name,
            requirements,
            location: desc.location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer has no memory bound and is not in use.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: the allocation satisfies `requirements` and is not bound elsewhere.
        let bound = unsafe {
            device
                .raw
                .bind_buffer_memory(raw, allocation.memory(), allocation.offset())
        };
        let buffer = Buffer {
            raw,
            desc,
            allocation: Some(allocation),
            device: device.clone(),
        };
        vk_check(bound, "vkBindBufferMemory", buffer.desc.name.clone())?;
        device.set_name(raw, &buffer.desc.name);
        Ok(buffer)
    }

    /// A host-visible buffer holding `bytes`.
    pub fn with_data(
        device: &Arc<Device>,
        name: impl Into<String>,
        usage: vk::BufferUsageFlags,
        bytes: &[u8],
    ) -> Result<Self, GpuError> {
        let mut buffer = Buffer::new(
            device,
            BufferDesc::cpu_to_gpu(name, bytes.len() as u64, usage),
        )?;
        buffer.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
        Ok(buffer)
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .expect("host-visible buffers are created mapped")
    }

    pub fn mapped_mut(&mut self) -> &mut [u8] {
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .expect("host-visible buffers are created mapped")
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        let allocation = self.allocation.take();
        self.device.release(allocation, |raw| {
            // SAFETY: the renderer waits for the fence before dropping what a command
            // buffer used, so the buffer is not in use.
            unsafe { raw.destroy_buffer(self.raw, None) };
        });
    }
}
