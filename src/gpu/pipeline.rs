//! The graphics pipeline of one compiled pair.
//!
//! In: a [`CompiledPair`] (two SPIR-V modules and the reflected
//! [`PairInterface`]), the target's sample count, the vertex layout, topology
//! and depth test ([`PipelineDesc`]) and the pipeline cache. Out: a
//! [`Pipeline`] owning the `VkPipeline`, its layout and the descriptor set layout.
//! The vertex input state declares only the attributes the vertex shader reads:
//! at the fixed offsets of [`Vertex`] for meshes ([`VertexLayout::Framework`]),
//! or one buffer per input for `shader-test` ([`VertexLayout::PerInput`]); set 0 holds the uniform block and the
//! textures' images and samplers at the reflected bindings. OpenGL conventions:
//! framebuffer row r is GL's window row y = r (the viewport is not flipped, so
//! `gl_FragCoord` counts from the lower left and `dFdy` has GL's sign; readers
//! of the picture take the bottom row first), and depth takes OpenGL's [-w, w]
//! through VK_EXT_depth_clip_control where the device has it (else
//! `uniforms::DepthMapping::ProjectionFixup`). No culling, as in OpenGL's
//! default; GL's counter-clockwise is front, which is clockwise in framebuffer
//! coordinates. Refuses: descriptor sets other
//! than 0, vertex locations outside the fixed layout, matrix inputs in the
//! per-input layout, empty SPIR-V.

use ash::vk;
use std::sync::Arc;

use crate::compiler::{CompiledPair, PairInterface, Stage};
use crate::interface::{GlslType, UNIFORM_SET, VERTEX_INPUTS};
use crate::model::Vertex;

use super::device::Device;
use super::pipeline_cache::PipelineCache;
use super::target::{COLOR_FORMAT, DEPTH_FORMAT};
use super::{vk_check, GpuError};

/// Creating a pipeline: the reflected interface plus the target's sample count,
/// how vertices are laid out, the topology and whether depth is tested.
pub struct PipelineDesc<'a> {
    pub pair: &'a CompiledPair,
    pub samples: vk::SampleCountFlags,
    pub vertices: VertexLayout,
    pub topology: vk::PrimitiveTopology,
    pub depth_test: bool,
    /// Which winding is front-facing in framebuffer coordinates: clockwise
    /// where the viewport is not flipped and the picture is read bottom row
    /// first (GL's counter-clockwise, seen with y down); counter-clockwise
    /// under a flipped viewport.
    pub front_face: vk::FrontFace,
    /// Flat values from each primitive's last vertex (GL's convention) instead
    /// of its first (Vulkan's); honoured where the device enabled
    /// VK_EXT_provoking_vertex.
    pub provoking_last: bool,
    /// `FILL`, or `LINE` / `POINT` where the device enabled `fillModeNonSolid`
    /// (the caller checks).
    pub polygon_mode: vk::PolygonMode,
}

impl<'a> PipelineDesc<'a> {
    /// A mesh drawn as the framework draws it: interleaved [`Vertex`]es, a
    /// triangle list, depth tested.
    pub fn framework(pair: &'a CompiledPair, samples: vk::SampleCountFlags) -> Self {
        PipelineDesc {
            pair,
            samples,
            vertices: VertexLayout::Framework,
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            depth_test: true,
            front_face: vk::FrontFace::CLOCKWISE,
            provoking_last: false,
            polygon_mode: vk::PolygonMode::FILL,
        }
    }
}

/// Where the vertex shader's inputs come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexLayout {
    /// One buffer of interleaved [`Vertex`]es at binding 0 (the framework's).
    Framework,
    /// Input `i` of the interface reads binding `i`: four 32-bit components per
    /// vertex, tightly packed (`shader-test`, whose inputs are any names).
    PerInput,
}

/// Bytes per vertex of one [`VertexLayout::PerInput`] binding.
pub const PER_INPUT_STRIDE: u32 = 16;

pub struct Pipeline {
    pub raw: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub set_layout: vk::DescriptorSetLayout,
    /// The descriptor counts set 0 needs, for the pool.
    pub pool_sizes: Vec<vk::DescriptorPoolSize>,
    device: Arc<Device>,
}

fn stage_flags(stages: &[Stage]) -> vk::ShaderStageFlags {
    stages.iter().fold(vk::ShaderStageFlags::empty(), |f, s| {
        f | match s {
            Stage::Vertex => vk::ShaderStageFlags::VERTEX,
            Stage::Fragment => vk::ShaderStageFlags::FRAGMENT,
        }
    })
}

fn vertex_format(ty: GlslType) -> Option<vk::Format> {
    Some(match ty {
        GlslType::Float => vk::Format::R32_SFLOAT,
        GlslType::Vec2 => vk::Format::R32G32_SFLOAT,
        GlslType::Vec3 => vk::Format::R32G32B32_SFLOAT,
        GlslType::Vec4 => vk::Format::R32G32B32A32_SFLOAT,
        _ => return None,
    })
}

/// [`VertexLayout::PerInput`]: input `i` at binding `i`, in the format of its
/// declared type (float, signed or unsigned components).
pub fn per_input_attributes(
    interface: &PairInterface,
) -> Result<Vec<vk::VertexInputAttributeDescription>, GpuError> {
    use crate::interface::ScalarKind;
    interface
        .vertex_inputs
        .iter()
        .enumerate()
        .map(|(i, input)| {
            let n = input.ty.components();
            if input.ty.columns() > 1 || n > 4 {
                return Err(GpuError::BadSpirv {
                    stage: "vertex",
                    reason: format!("matrix vertex input '{}' is not supported", input.name),
                });
            }
            let formats = match input.ty.scalar_kind() {
                ScalarKind::Float => [
                    vk::Format::R32_SFLOAT,
                    vk::Format::R32G32_SFLOAT,
                    vk::Format::R32G32B32_SFLOAT,
                    vk::Format::R32G32B32A32_SFLOAT,
                ],
                ScalarKind::Int => [
                    vk::Format::R32_SINT,
                    vk::Format::R32G32_SINT,
                    vk::Format::R32G32B32_SINT,
                    vk::Format::R32G32B32A32_SINT,
                ],
                ScalarKind::UInt | ScalarKind::Bool => [
                    vk::Format::R32_UINT,
                    vk::Format::R32G32_UINT,
                    vk::Format::R32G32B32_UINT,
                    vk::Format::R32G32B32A32_UINT,
                ],
            };
            Ok(vk::VertexInputAttributeDescription {
                location: input.location,
                binding: i as u32,
                format: formats[n - 1],
                offset: 0,
            })
        })
        .collect()
}

/// The vertex attributes of the fixed layout the vertex shader reads, and nothing
/// else: an attribute the shader does not consume is a validation warning.
pub fn vertex_attributes(
    interface: &PairInterface,
) -> Result<Vec<vk::VertexInputAttributeDescription>, GpuError> {
    interface
        .vertex_inputs
        .iter()
        .map(|input| {
            let fixed = VERTEX_INPUTS
                .get(input.location as usize)
                .filter(|f| f.name == input.name)
                .ok_or_else(|| GpuError::BadSpirv {
                    stage: "vertex",
                    reason: format!(
                        "input '{}' at location {} is not in the fixed vertex layout",
                        input.name, input.location
                    ),
                })?;
            // The buffer always carries the fixed layout's type; the shader may
            // read fewer components (a vec4 position gets w = 1 from Vulkan).
            let format = vertex_format(fixed.ty).ok_or_else(|| GpuError::BadSpirv {
                stage: "vertex",
                reason: format!("input '{}' has no vertex format", input.name),
            })?;
            Ok(vk::VertexInputAttributeDescription {
                location: input.location,
                binding: 0,
                format,
                offset: Vertex::OFFSETS[input.location as usize],
            })
        })
        .collect()
}

/// The bindings of descriptor set 0.
pub fn set_layout_bindings(
    interface: &PairInterface,
) -> Result<Vec<vk::DescriptorSetLayoutBinding<'static>>, GpuError> {
    let mut bindings = Vec::new();
    if let Some(block) = &interface.uniform_block {
        if block.set != UNIFORM_SET {
            return Err(GpuError::BadSpirv {
                stage: "vertex or fragment",
                reason: format!("the uniform block is in set {}, expected 0", block.set),
            });
        }
        bindings.push(
            vk::DescriptorSetLayoutBinding::default()
                .binding(block.binding)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                // The reflection does not say which stage reads the block; both
                // may, and declaring an unused stage is allowed.
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
        );
    }
    for t in &interface.textures {
        if t.set != UNIFORM_SET {
            return Err(GpuError::BadSpirv {
                stage: "fragment",
                reason: format!("texture '{}' is in set {}, expected 0", t.name, t.set),
            });
        }
        let stages = stage_flags(&t.stages);
        let stages = if stages.is_empty() {
            vk::ShaderStageFlags::FRAGMENT
        } else {
            stages
        };
        bindings.push(
            vk::DescriptorSetLayoutBinding::default()
                .binding(t.texture_binding)
                .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                .descriptor_count(1)
                .stage_flags(stages),
        );
        bindings.push(
            vk::DescriptorSetLayoutBinding::default()
                .binding(t.sampler_binding)
                .descriptor_type(vk::DescriptorType::SAMPLER)
                .descriptor_count(1)
                .stage_flags(stages),
        );
    }
    Ok(bindings)
}

struct ShaderModule<'d> {
    raw: vk::ShaderModule,
    device: &'d Device,
}

impl<'d> ShaderModule<'d> {
    fn new(
        device: &'d Device,
        spv: &[u32],
        stage: &'static str,
        name: &str,
    ) -> Result<Self, GpuError> {
        if spv.is_empty() || spv[0] != 0x0723_0203 {
            return Err(GpuError::BadSpirv {
                stage,
                reason: "not a SPIR-V module (bad magic number)".into(),
            });
        }
        let info = vk::ShaderModuleCreateInfo::default().code(spv);
        // SAFETY: the code is a whole number of words starting with the SPIR-V magic;
        // the compiler validated it.
        let raw = vk_check(
            unsafe { device.raw.create_shader_module(&info, None) },
            "vkCreateShaderModule",
            format!("{name} ({stage})"),
        )?;
        device.set_name(raw, &format!("{name} {stage} shader"));
        Ok(ShaderModule { raw, device })
    }
}

impl Drop for ShaderModule<'_> {
    fn drop(&mut self) {
        // SAFETY: a module is only needed while pipelines are created from it.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}

impl Pipeline {
    /// Records the binding of this pipeline with a viewport and scissor over
    /// all of `extent`, the vertex buffers (binding i from buffer i) and the
    /// descriptor set. `flip_y` gives the framework's upright picture (a
    /// negative-height viewport: OpenGL's +Y-up clip space lands upright);
    /// without it framebuffer row r is GL's window row y = r.
    ///
    /// # Safety
    /// `cmd` must be recording inside rendering on a target whose formats and
    /// samples match the pipeline, and the buffers and the set must stay alive
    /// until the command buffer has finished executing.
    pub unsafe fn record_bind(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        extent: vk::Extent2D,
        flip_y: bool,
        vertex_buffers: &[vk::Buffer],
        set: Option<vk::DescriptorSet>,
    ) {
        let (w, h) = (extent.width as f32, extent.height as f32);
        let (y, height) = if flip_y { (h, -h) } else { (0.0, h) };
        let viewport = [vk::Viewport {
            x: 0.0,
            y,
            width: w,
            height,
            min_depth: 0.0,
            max_depth: 1.0,
        }];
        let scissor = [vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent,
        }];
        let offsets = vec![0u64; vertex_buffers.len()];
        let raw = &device.raw;
        // SAFETY: the caller guarantees the recording state, the match of the
        // pipeline with the target and the lifetimes.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.raw);
            raw.cmd_set_viewport(cmd, 0, &viewport);
            raw.cmd_set_scissor(cmd, 0, &scissor);
            if !vertex_buffers.is_empty() {
                raw.cmd_bind_vertex_buffers(cmd, 0, vertex_buffers, &offsets);
            }
            if let Some(set) = set {
                raw.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.layout,
                    0,
                    &[set],
                    &[],
                );
            }
        }
    }

    pub fn new(
        device: &Arc<Device>,
        cache: &PipelineCache,
        desc: &PipelineDesc<'_>,
    ) -> Result<Self, GpuError> {
        let pair = desc.pair;
        let interface = &pair.interface;
        let attributes = match desc.vertices {
            VertexLayout::Framework => vertex_attributes(interface)?,
            VertexLayout::PerInput => per_input_attributes(interface)?,
        };
        let bindings = set_layout_bindings(interface)?;
        let pool_sizes = pool_sizes(&bindings);

        let vs = ShaderModule::new(device, &pair.vertex_spv, "vertex", &pair.name)?;
        let fs = ShaderModule::new(device, &pair.fragment_spv, "fragment", &pair.name)?;

        let mut pipeline = Pipeline::with_layouts(device, &pair.name, &bindings, pool_sizes)?;
        pipeline.raw = create_graphics_pipeline(
            device,
            cache,
            desc,
            [vs.raw, fs.raw],
            &attributes,
            pipeline.layout,
        )?;
        device.set_name(pipeline.raw, &format!("{} pipeline", pair.name));
        Ok(pipeline)
    }

    /// A pipeline with its set 0 layout and pipeline layout created but no
    /// `VkPipeline` yet, so that dropping it on a later error frees them.
    fn with_layouts(
        device: &Arc<Device>,
        name: &str,
        bindings: &[vk::DescriptorSetLayoutBinding<'_>],
        pool_sizes: Vec<vk::DescriptorPoolSize>,
    ) -> Result<Self, GpuError> {
        let set_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(bindings);
        // SAFETY: the bindings are unique per the reflection and the device is alive.
        let set_layout = vk_check(
            unsafe { device.raw.create_descriptor_set_layout(&set_info, None) },
            "vkCreateDescriptorSetLayout",
            name,
        )?;
        let mut pipeline = Pipeline {
            raw: vk::Pipeline::null(),
            layout: vk::PipelineLayout::null(),
            set_layout,
            pool_sizes,
            device: device.clone(),
        };
        device.set_name(set_layout, &format!("{name} set 0"));
        let set_layouts = [set_layout];
        let layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        // SAFETY: the set layout is alive.
        pipeline.layout = vk_check(
            unsafe { device.raw.create_pipeline_layout(&layout_info, None) },
            "vkCreatePipelineLayout",
            name,
        )?;
        device.set_name(pipeline.layout, &format!("{name} layout"));
        Ok(pipeline)
    }
}

/// The vertex buffer bindings of a layout with `inputs` attributes.
fn vertex_bindings(
    vertices: VertexLayout,
    inputs: usize,
) -> Vec<vk::VertexInputBindingDescription> {
    match vertices {
        VertexLayout::Framework => vec![vk::VertexInputBindingDescription {
            binding: 0,
            stride: Vertex::STRIDE,
            input_rate: vk::VertexInputRate::VERTEX,
        }],
        VertexLayout::PerInput => (0..inputs as u32)
            .map(|binding| vk::VertexInputBindingDescription {
                binding,
                stride: PER_INPUT_STRIDE,
                input_rate: vk::VertexInputRate::VERTEX,
            })
            .collect(),
    }
}

/// The `VkPipeline` of `desc` from its vertex and fragment modules, under `layout`.
fn create_graphics_pipeline(
    device: &Device,
    cache: &PipelineCache,
    desc: &PipelineDesc<'_>,
    [vs, fs]: [vk::ShaderModule; 2],
    attributes: &[vk::VertexInputAttributeDescription],
    layout: vk::PipelineLayout,
) -> Result<vk::Pipeline, GpuError> {
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vs)
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(fs)
            .name(c"main"),
    ];
    let bindings = vertex_bindings(desc.vertices, attributes.len());
    let vertex_input = if attributes.is_empty() {
        vk::PipelineVertexInputStateCreateInfo::default()
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(attributes)
    };
    let input_assembly =
        vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
    let mut clip_control =
        vk::PipelineViewportDepthClipControlCreateInfoEXT::default().negative_one_to_one(true);
    let mut viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    if device.depth_clip_control {
        viewport = viewport.push_next(&mut clip_control);
    }
    let mut provoking = vk::PipelineRasterizationProvokingVertexStateCreateInfoEXT::default()
        .provoking_vertex_mode(vk::ProvokingVertexModeEXT::LAST_VERTEX);
    let mut raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(desc.polygon_mode)
        .cull_mode(vk::CullModeFlags::NONE)
        .front_face(desc.front_face)
        .line_width(1.0);
    if desc.provoking_last && device.provoking_vertex_last {
        raster = raster.push_next(&mut provoking);
    }
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(desc.samples);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth_test)
        .depth_write_enable(desc.depth_test)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
        .blend_enable(false)
        .color_write_mask(color_write_mask(&desc.pair.interface))];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats = [COLOR_FORMAT];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(DEPTH_FORMAT);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering)];
    // SAFETY: every state struct and handle referenced by `info` is alive for the
    // call; the formats match the offscreen target's; depth clip control and the
    // provoking vertex mode are only chained when the device enabled them.
    let created = unsafe { device.raw.create_graphics_pipelines(cache.raw, &info, None) };
    vk_check(
        created.map(|p| p[0]).map_err(|(_, e)| e),
        "vkCreateGraphicsPipelines",
        desc.pair.name.clone(),
    )
}

/// How many descriptors of each type one set of these bindings takes.
fn pool_sizes(bindings: &[vk::DescriptorSetLayoutBinding]) -> Vec<vk::DescriptorPoolSize> {
    let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
    for b in bindings {
        match sizes.iter_mut().find(|p| p.ty == b.descriptor_type) {
            Some(p) => p.descriptor_count += 1,
            None => sizes.push(vk::DescriptorPoolSize {
                ty: b.descriptor_type,
                descriptor_count: 1,
            }),
        }
    }
    sizes
}

/// A vec3 output leaves alpha alone, so it keeps the clear's 1.
fn color_write_mask(interface: &crate::compiler::PairInterface) -> vk::ColorComponentFlags {
    if interface.fragment_output.ty == GlslType::Vec3 {
        vk::ColorComponentFlags::R | vk::ColorComponentFlags::G | vk::ColorComponentFlags::B
    } else {
        vk::ColorComponentFlags::RGBA
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // SAFETY: pipelines are dropped only after the fences of the draws that used
            // them; destroying null handles is allowed.
            unsafe {
                raw.destroy_pipeline(self.raw, None);
                raw.destroy_pipeline_layout(self.layout, None);
                self.device
                    .raw
                    .destroy_descriptor_set_layout(self.set_layout, None);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::{
        CompilerKind, FragmentOutput, InputBinding, TextureBinding, UniformBlock,
    };

    fn interface(inputs: &[(&str, u32)]) -> PairInterface {
        PairInterface {
            vertex_inputs: inputs
                .iter()
                .map(|(n, l)| InputBinding {
                    name: n.to_string(),
                    location: *l,
                    ty: GlslType::Vec3,
                })
                .collect(),
            varyings: vec![],
            uniform_block: Some(UniformBlock {
                set: 0,
                binding: 0,
                size: 64,
                members: vec![],
            }),
            textures: vec![TextureBinding {
                name: "texNormalMap".into(),
                set: 0,
                texture_binding: 1,
                sampler_binding: 2,
                kind: "sampler2D".into(),
                stages: vec![Stage::Fragment],
            }],
            fragment_output: FragmentOutput {
                name: "color".into(),
                ty: GlslType::Vec4,
            },
            compiler: CompilerKind::Naga,
            fallback_reason: None,
        }
    }

    #[test]
    fn only_declared_attributes_at_fixed_offsets() {
        let attrs = vertex_attributes(&interface(&[("position", 0), ("color", 2)])).unwrap();
        assert_eq!(attrs.len(), 2);
        assert_eq!((attrs[0].location, attrs[0].offset), (0, 0));
        assert_eq!((attrs[1].location, attrs[1].offset), (2, 24));
        let uv = vertex_attributes(&interface(&[("texcoord", 4)])).unwrap();
        assert_eq!(
            (uv[0].offset, uv[0].format),
            (44, vk::Format::R32G32_SFLOAT)
        );
    }

    #[test]
    fn an_input_off_the_fixed_layout_is_refused() {
        assert!(vertex_attributes(&interface(&[("position", 7)])).is_err());
        assert!(vertex_attributes(&interface(&[("normal", 0)])).is_err());
    }

    #[test]
    fn set_0_has_the_block_and_each_texture_split_in_two() {
        let b = set_layout_bindings(&interface(&[])).unwrap();
        let kinds: Vec<_> = b.iter().map(|b| (b.binding, b.descriptor_type)).collect();
        assert_eq!(
            kinds,
            vec![
                (0, vk::DescriptorType::UNIFORM_BUFFER),
                (1, vk::DescriptorType::SAMPLED_IMAGE),
                (2, vk::DescriptorType::SAMPLER)
            ]
        );
        assert_eq!(b[1].stage_flags, vk::ShaderStageFlags::FRAGMENT);
    }
}
