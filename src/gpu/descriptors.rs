//! Descriptor set 0 of one draw: a pool sized for the pipeline and the one set
//! allocated from it, written with the uniform buffer and the textures.
//!
//! In: the pipeline's set layout and pool sizes, the uniform buffer (if the pair
//! has a block) and one image view + sampler per reflected sampler. Out: a written
//! [`DescriptorSet`], destroyed with its pool.

use ash::vk;
use std::sync::Arc;

use crate::compiler::PairInterface;

use super::buffer::Buffer;
use super::device::Device;
use super::pipeline::Pipeline;
use super::{vk_check, GpuError};

pub struct DescriptorSet {
    pub raw: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl DescriptorSet {
    /// `textures` (a view and a sampler each) is in the order of
    /// `interface.textures`.
    pub fn new(
        device: &Arc<Device>,
        pipeline: &Pipeline,
        interface: &PairInterface,
        uniforms: Option<&Buffer>,
        textures: &[(vk::ImageView, vk::Sampler)],
    ) -> Result<Option<Self>, GpuError> {
        if pipeline.pool_sizes.is_empty() {
            return Ok(None);
        }
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&pipeline.pool_sizes);
        // SAFETY: the pool sizes are non-empty and counted from the layout.
        let pool = vk_check(
            unsafe { device.raw.create_descriptor_pool(&info, None) },
            "vkCreateDescriptorPool",
            "set 0",
        )?;
        let mut set = DescriptorSet {
            raw: vk::DescriptorSet::null(),
            pool,
            device: device.clone(),
        };
        let layouts = [pipeline.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: the pool was sized for exactly this layout.
        set.raw = vk_check(
            unsafe { device.raw.allocate_descriptor_sets(&alloc) },
            "vkAllocateDescriptorSets",
            "set 0",
        )?[0];
        device.set_name(set.raw, "set 0");

        let buffer_info;
        let mut writes = Vec::new();
        if let (Some(block), Some(buffer)) = (&interface.uniform_block, uniforms) {
            buffer_info = [vk::DescriptorBufferInfo::default()
                .buffer(buffer.raw)
                .range(vk::WHOLE_SIZE)];
            writes.push(
                write(set.raw, block.binding, vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&buffer_info),
            );
        }
        let image_infos: Vec<[vk::DescriptorImageInfo; 1]> = textures
            .iter()
            .map(|t| {
                [vk::DescriptorImageInfo::default()
                    .image_view(t.0)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)]
            })
            .collect();
        let sampler_infos: Vec<[vk::DescriptorImageInfo; 1]> = textures
            .iter()
            .map(|t| [vk::DescriptorImageInfo::default().sampler(t.1)])
            .collect();
        let (image, sampler) = (
            vk::DescriptorType::SAMPLED_IMAGE,
            vk::DescriptorType::SAMPLER,
        );
        for (i, b) in interface.textures.iter().enumerate().take(textures.len()) {
            writes.push(write(set.raw, b.texture_binding, image).image_info(&image_infos[i]));
            writes.push(write(set.raw, b.sampler_binding, sampler).image_info(&sampler_infos[i]));
        }
        // SAFETY: every write names a binding of the set's layout with its type, and
        // the buffer, views and samplers are alive.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
        Ok(Some(set))
    }
}

/// A write of one descriptor of `ty` at `binding` of `set`; the caller adds
/// what it points at.
fn write<'a>(
    set: vk::DescriptorSet,
    binding: u32,
    ty: vk::DescriptorType,
) -> vk::WriteDescriptorSet<'a> {
    vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(ty)
}

impl Drop for DescriptorSet {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: the set's draw has finished; destroying the pool frees the set.
            unsafe { raw.destroy_descriptor_pool(self.pool, None) };
        });
    }
}
