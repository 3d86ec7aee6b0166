//! A [`Plan`] executed on Vulkan: one device, one pipeline cache and the
//! pipelines of a whole run, kept in a [`Session`].
//!
//! In: a compiled pair, its plan and the framebuffer size. Out: one
//! [`Framebuffer`] per snapshot of the plan, as piglit's RGBA8 framebuffer
//! holds it. All of a file's clears and draws are recorded into one command
//! buffer: draws into the single-sampled offscreen target (no depth test, no
//! blending, no culling: GL's defaults) with GL's window orientation (row 0 at
//! the bottom: gl_FragCoord, dFdy and gl_FrontFacing as GL gives them), a copy
//! to a readback buffer at each
//! snapshot, and rendering resumed on what was drawn. Each draw gets its own
//! vertex buffers (one per input, `VertexLayout::PerInput`), uniform buffer
//! and descriptor set, so it sees the values current at that draw; the
//! file's textures are uploaded before its first draw and each draw binds
//! the views and samplers its samplers read then (`draw_textures`). Refuses:
//! a draw that does not finish within the time limit ([`GpuError::Timeout`];
//! the device is then lost and the caller makes a new [`Session`]).

use ash::vk;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use crate::compiler::CompiledPair;
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::commands::Commands;
use crate::gpu::descriptors::DescriptorSet;
use crate::gpu::device::Device;
use crate::gpu::instance::Instance;
use crate::gpu::pipeline::{Pipeline, PipelineDesc, VertexLayout};
use crate::gpu::pipeline_cache::PipelineCache;
use crate::gpu::readback::Readback;
use crate::gpu::target::OffscreenTarget;
use crate::gpu::GpuError;

use super::commands::PolygonMode;
use super::draw_textures::{self, DrawBindings};
use super::probe::Framebuffer;
use super::script::{Draw, Op, Plan, Raster, Topology};

/// How a [`Session`] is set up.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    pub validation: bool,
    pub device_index: Option<usize>,
    /// How long one file's submission may take.
    pub timeout: Duration,
    /// Where the pipeline cache file lives; `None` keeps it in memory.
    pub cache_dir: Option<PathBuf>,
}

/// The device and pipelines of a run.
pub struct Session {
    // Field order is drop order: pipelines, then the cache, then the device.
    pipelines: HashMap<(blake3::Hash, DrawState), Pipeline>,
    cache: PipelineCache,
    device: Arc<Device>,
    options: SessionOptions,
}

fn vk_topology(t: Topology) -> vk::PrimitiveTopology {
    match t {
        Topology::Points => vk::PrimitiveTopology::POINT_LIST,
        Topology::Lines => vk::PrimitiveTopology::LINE_LIST,
        Topology::LineStrip => vk::PrimitiveTopology::LINE_STRIP,
        Topology::Triangles => vk::PrimitiveTopology::TRIANGLE_LIST,
        Topology::TriangleStrip => vk::PrimitiveTopology::TRIANGLE_STRIP,
        Topology::TriangleFan => vk::PrimitiveTopology::TRIANGLE_FAN,
    }
}

/// What of a draw its pipeline is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct DrawState {
    topology: Topology,
    raster: Raster,
}

impl DrawState {
    fn of(d: &Draw) -> DrawState {
        DrawState {
            topology: d.topology,
            raster: d.raster,
        }
    }
}

/// What one draw binds, kept alive until the submission is done.
struct Bound {
    _vertices: Vec<Buffer>,
    _indices: Buffer,
    _uniforms: Option<Buffer>,
    _set: Option<DescriptorSet>,
    _textures: DrawBindings,
}

impl Session {
    pub fn new(options: SessionOptions) -> Result<Session, GpuError> {
        let instance = Instance::new(options.validation)?;
        let device = Device::new(instance, options.device_index, true)?;
        let cache = PipelineCache::new(&device, options.cache_dir.as_deref())?;
        Ok(Session {
            pipelines: HashMap::new(),
            cache,
            device,
            options,
        })
    }

    /// Whether an earlier timeout lost the device (a new session is needed).
    pub fn is_lost(&self) -> bool {
        self.device.is_lost()
    }

    /// Every validation message so far (empty without validation).
    pub fn validation_messages(&self) -> Vec<String> {
        self.device.instance.messages()
    }

    pub fn device_name(&self) -> &str {
        &self.device.summary.name
    }

    fn pipeline(&mut self, pair: &CompiledPair, state: DrawState) -> Result<(), GpuError> {
        let key = (crate::render::pipeline_key(pair), state);
        if state.raster.polygon_mode != PolygonMode::Fill && !self.device.fill_mode_non_solid {
            return Err(GpuError::MissingFeature {
                device: self.device.summary.name.clone(),
                what: "fillModeNonSolid (polygons drawn as lines or points)".into(),
            });
        }
        if !self.pipelines.contains_key(&key) {
            let desc = PipelineDesc {
                pair,
                samples: vk::SampleCountFlags::TYPE_1,
                vertices: VertexLayout::PerInput,
                topology: vk_topology(state.topology),
                depth_test: false,
                front_face: vk::FrontFace::CLOCKWISE,
                provoking_last: state.raster.provoking_last,
                polygon_mode: match state.raster.polygon_mode {
                    PolygonMode::Fill => vk::PolygonMode::FILL,
                    PolygonMode::Line => vk::PolygonMode::LINE,
                    PolygonMode::Point => vk::PolygonMode::POINT,
                },
            };
            let p = Pipeline::new(&self.device, &self.cache, &desc)?;
            self.pipelines.insert(key, p);
        }
        Ok(())
    }

    /// Executes the plan; one framebuffer per snapshot.
    pub fn execute(
        &mut self,
        pair: &CompiledPair,
        plan: &Plan,
        (width, height): (u32, u32),
    ) -> Result<Vec<Framebuffer>, GpuError> {
        if self.device.is_lost() {
            return Err(GpuError::DeviceLost);
        }
        for op in &plan.ops {
            if let Op::Draw(d) = op {
                self.pipeline(pair, DrawState::of(d))?;
            }
        }
        let device = self.device.clone();
        let target = OffscreenTarget::new(&device, width, height, 1)?;
        let readbacks = (0..plan.snapshots())
            .map(|_| Readback::new(&device, width, height))
            .collect::<Result<Vec<_>, _>>()?;
        let commands = Commands::begin(&device, &format!("shader-test {}", pair.name))?;
        let cmd = commands.cmd;
        let textures = draw_textures::upload(&device, cmd, plan)?;
        target.begin(&device, cmd, [0.0; 3]);
        // GL's framebuffer starts as (0, 0, 0, 0); `begin` clears alpha to 1.
        clear(&device, cmd, &target, [0.0; 4], 1.0);
        let key = crate::render::pipeline_key(pair);
        let mut bound = Vec::new();
        let mut next = readbacks.iter();
        for op in &plan.ops {
            match op {
                Op::Clear { color, depth } => clear(&device, cmd, &target, *color, *depth),
                Op::Draw(d) => {
                    let pipeline = &self.pipelines[&(key, DrawState::of(d))];
                    let t = textures.bind(&device, &d.textures)?;
                    bound.push(record_draw(&device, cmd, pipeline, pair, d, &target, t)?);
                }
                Op::Snapshot => {
                    target.end(&device, cmd);
                    if let Some(r) = next.next() {
                        r.record(&device, cmd, target.output());
                    }
                    target.resume(&device, cmd);
                }
            }
        }
        target.end(&device, cmd);
        // On a timeout the device is marked lost and every wrapper skips its
        // destruction: the driver may still be running the shader.
        commands.submit_and_wait(self.options.timeout)?;
        drop(bound);
        drop(textures);
        Ok(readbacks
            .into_iter()
            .map(|r| Framebuffer::from_float(width, height, &r.into_pixels()))
            .collect())
    }

    /// Saves the pipeline cache (errors are not the run's).
    pub fn save_cache(&self) {
        let _ = self.cache.save();
    }
}

/// `glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)` inside rendering.
fn clear(
    device: &Device,
    cmd: vk::CommandBuffer,
    target: &OffscreenTarget,
    color: [f32; 4],
    depth: f32,
) {
    let attachments = [
        vk::ClearAttachment {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            color_attachment: 0,
            clear_value: vk::ClearValue {
                color: vk::ClearColorValue { float32: color },
            },
        },
        vk::ClearAttachment {
            aspect_mask: vk::ImageAspectFlags::DEPTH,
            color_attachment: 0,
            clear_value: vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue { depth, stencil: 0 },
            },
        },
    ];
    let rect = [vk::ClearRect {
        rect: target.output().extent().into(),
        base_array_layer: 0,
        layer_count: 1,
    }];
    // SAFETY: `cmd` is recording inside rendering on `target`, whose colour
    // attachment 0 and depth attachment the clear names; the rect is the
    // whole render area.
    unsafe { device.raw.cmd_clear_attachments(cmd, &attachments, &rect) };
}

/// Uploads one draw's vertices and uniforms and records it.
fn record_draw(
    device: &Arc<Device>,
    cmd: vk::CommandBuffer,
    pipeline: &Pipeline,
    pair: &CompiledPair,
    draw: &Draw,
    target: &OffscreenTarget,
    textures: DrawBindings,
) -> Result<Bound, GpuError> {
    let interface = &pair.interface;
    let vertices = draw
        .inputs
        .iter()
        .zip(&interface.vertex_inputs)
        .map(|(stream, input)| {
            Buffer::with_data(
                device,
                format!("{} vertices", input.name),
                vk::BufferUsageFlags::VERTEX_BUFFER,
                bytemuck::cast_slice(stream),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let indices = Buffer::with_data(
        device,
        "vertex indices".to_string(),
        vk::BufferUsageFlags::INDEX_BUFFER,
        bytemuck::cast_slice(&draw.indices),
    )?;
    let uniforms = match &interface.uniform_block {
        Some(block) => {
            let mut b = Buffer::new(
                device,
                BufferDesc::cpu_to_gpu(
                    "uniform block",
                    block.size.max(16) as u64,
                    vk::BufferUsageFlags::UNIFORM_BUFFER,
                ),
            )?;
            let n = draw.uniforms.len().min(b.mapped().len());
            b.mapped_mut()[..n].copy_from_slice(&draw.uniforms[..n]);
            Some(b)
        }
        None => None,
    };
    let set = DescriptorSet::new(
        device,
        pipeline,
        interface,
        uniforms.as_ref(),
        &textures.pairs,
    )?;
    let extent = target.output().extent();
    // Not flipped: framebuffer row r is GL's window row y = r, so gl_FragCoord
    // and dFdy read as in GL, and the picture is read back bottom row first, as
    // glReadPixels gives it. The winding GL calls counter-clockwise is then
    // clockwise in Vulkan's framebuffer coordinates (the pipeline's front face).
    let raws: Vec<vk::Buffer> = vertices.iter().map(|b| b.raw).collect();
    // SAFETY: `cmd` is recording inside rendering on a target whose format and
    // samples match the pipeline; binding i holds input i's stream
    // (`VertexLayout::PerInput`) with an entry for every index the index
    // buffer holds; the buffers and the set live in the returned `Bound` until
    // the caller's fence.
    unsafe {
        let set_raw = set.as_ref().map(|s| s.raw);
        pipeline.record_bind(device, cmd, extent, false, &raws, set_raw);
        device
            .raw
            .cmd_bind_index_buffer(cmd, indices.raw, 0, vk::IndexType::UINT32);
        device
            .raw
            .cmd_draw_indexed(cmd, draw.indices.len() as u32, draw.instances, 0, 0, 0);
    }
    Ok(Bound {
        _vertices: vertices,
        _indices: indices,
        _uniforms: uniforms,
        _set: set,
        _textures: textures,
    })
}
