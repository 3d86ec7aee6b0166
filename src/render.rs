//! One picture: a compiled pair drawn on a mesh, read back as float RGBA.
//!
//! In: a [`CompiledPair`], a [`Mesh`], an optional [`NormalMap`] and
//! [`RenderSettings`]. Out: a [`RenderOutput`] (unclamped f32 pixels, timings,
//! what was bound, NaN and infinity counts), and PNG / EXR files written from it.
//! A [`Renderer`] owns the instance, the device and the pipeline cache and is
//! reused for many SHADER x MODEL renders in one process. Only what the pair uses
//! is made: the vertex attributes it reads, the uniform members it declares
//! (framework values computed per member), a normal-map image only when it
//! samples `texNormalMap`. Refuses: sizes of 0 or beyond the device limit or the
//! memory budget, `--set` names that are not user parameters, meshes with
//! out-of-range indices, draws that do not finish within the fence limit.

use ash::vk;
use serde::Serialize;
use std::collections::HashMap;
use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use crate::picture::RenderSettings;
use crate::compiler::CompiledPair;
use crate::frame::FrameInputs;
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::commands::Commands;
use crate::gpu::descriptors::DescriptorSet;
use crate::gpu::device::Device;
use crate::gpu::image::check_size;
use crate::gpu::instance::Instance;
use crate::gpu::pipeline::{Pipeline, PipelineDesc};
use crate::gpu::pipeline_cache::{self, PipelineCache};
use crate::gpu::readback::{count_non_finite, Readback};
use crate::gpu::target::{sample_count, OffscreenTarget};
use crate::gpu::texture::SampledTexture;
use crate::gpu::timing::TimestampQueries;
use crate::gpu::uniforms::{check_parameters, fill_block, DepthMapping};
use crate::gpu::GpuError;
use crate::interface::NORMAL_MAP;
use crate::model::Mesh;
use crate::texture::NormalMap;

/// How a [`Renderer`] is set up; fixed for its lifetime.
#[derive(Debug, Clone)]
pub struct RendererOptions {
    pub validation: bool,
    pub device_index: Option<usize>,
    /// Where the pipeline cache file lives; `None` keeps it in memory only.
    pub cache_dir: Option<PathBuf>,
    /// How long a draw may take before it is abandoned.
    pub fence_timeout: Duration,
    /// The most memory the target, depth buffer and readback of one picture may
    /// take: a guard against sizes that would exhaust a CPU driver's host memory.
    pub max_target_bytes: u64,
    /// Use VK_EXT_depth_clip_control where offered; `false` forces the projection
    /// fix-up (`DepthMapping::ProjectionFixup`), as on devices without it.
    pub depth_clip_control: bool,
    /// Instance extensions besides shadelab's own (the viewer's surface ones).
    pub instance_extensions: Vec<&'static CStr>,
    /// Device extensions besides shadelab's own (the viewer's swapchain).
    pub device_extensions: Vec<&'static CStr>,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            validation: false,
            device_index: None,
            cache_dir: pipeline_cache::default_dir(),
            fence_timeout: Duration::from_secs(5),
            max_target_bytes: 4 << 30,
            depth_clip_control: true,
            instance_extensions: Vec::new(),
            device_extensions: Vec::new(),
        }
    }
}

/// Wall-clock and GPU times of one render, in milliseconds.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RenderTimings {
    /// Getting (or reusing) the pipeline; near zero when it was made earlier in
    /// this process, small when the disk cache had it.
    pub pipeline_ms: f64,
    pub pipeline_reused: bool,
    /// Buffers, images, uniforms and recording.
    pub setup_ms: f64,
    /// Submission until the fence signalled.
    pub submit_wait_ms: f64,
    /// The draw alone, from GPU timestamps; `None` without timestamp support.
    pub gpu_draw_ms: Option<f64>,
    /// Copying the mapped pixels out and counting non-finite ones.
    pub readback_ms: f64,
    pub total_ms: f64,
}

/// The times of repeated submissions of one recorded draw
/// ([`Renderer::time_draws`]), in milliseconds, one entry per submission.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawTimes {
    /// Between the timestamps around the draw; empty without timestamp support.
    /// On lavapipe they do not grow with the image size, only with the vertex
    /// work: they close before the fragments are shaded (docs/tradeoffs.md).
    pub gpu_ms: Vec<f64>,
    /// Submission until the fence signalled: the whole recorded frame (clear,
    /// draw, MSAA resolve, copy to the readback buffer) plus the submission.
    pub submit_ms: Vec<f64>,
}

/// One rendered picture.
#[derive(Debug, Clone)]
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// Row-major RGBA, row 0 at the top, unclamped, as the shader wrote it.
    pub rgba: Vec<f32>,
    pub timings: RenderTimings,
    /// What was bound, one line each, for `--verbose` and `--json`.
    pub bound: Vec<String>,
    pub nan_pixels: usize,
    pub inf_pixels: usize,
    pub first_bad_pixel: Option<(u32, u32)>,
}

impl RenderOutput {
    /// The RGBA value at (x, y), y = 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The 8-bit RGB the PNG holds: clamped to [0, 1], no sRGB encoding, NaN as 0.
    pub fn rgb8(&self) -> Vec<u8> {
        self.rgba
            .chunks_exact(4)
            .flat_map(|p| [to_u8(p[0]), to_u8(p[1]), to_u8(p[2])])
            .collect()
    }
}

fn to_u8(x: f32) -> u8 {
    if x.is_nan() {
        0
    } else {
        (x.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("model '{name}': {reason}")]
    BadMesh { name: String, reason: String },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

/// The instance, device and pipelines, reused across renders.
pub struct Renderer {
    // Field order is drop order: pipelines before the cache they were made with
    // is saved, the device last.
    pipelines: HashMap<(blake3::Hash, u32), Pipeline>,
    cache: PipelineCache,
    device: Arc<Device>,
    options: RendererOptions,
    startup: Duration,
}

impl Renderer {
    pub fn new(options: RendererOptions) -> Result<Self, GpuError> {
        let start = Instant::now();
        let instance = Instance::with_extensions(options.validation, &options.instance_extensions)?;
        let device = Device::with_extensions(
            instance,
            options.device_index,
            options.depth_clip_control,
            &options.device_extensions,
        )?;
        let cache = PipelineCache::new(&device, options.cache_dir.as_deref())?;
        Ok(Renderer {
            pipelines: HashMap::new(),
            cache,
            device,
            options,
            startup: start.elapsed(),
        })
    }

    /// The device, for code that records its own commands beside the renderer's
    /// (the viewer's copy into the window).
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// The device picked and why (for `--verbose`).
    pub fn device_choice(&self) -> &str {
        &self.device.choice.reason
    }

    pub fn device_name(&self) -> &str {
        &self.device.summary.name
    }

    /// Instance, device and cache creation time.
    pub fn startup(&self) -> Duration {
        self.startup
    }

    /// How clip-space depth is mapped on this device.
    pub fn depth_mapping(&self) -> DepthMapping {
        if self.device.depth_clip_control {
            DepthMapping::NegativeOneToOne
        } else {
            DepthMapping::ProjectionFixup
        }
    }

    /// The pipeline cache: where it lives and how many bytes were loaded.
    pub fn pipeline_cache(&self) -> (Option<&Path>, usize, Option<&str>) {
        (
            self.cache.path(),
            self.cache.loaded_bytes,
            self.cache.note.as_deref(),
        )
    }

    /// Every validation warning and error so far (empty without validation).
    pub fn validation_messages(&self) -> Vec<String> {
        self.device.instance.messages()
    }

    pub fn render(
        &mut self,
        pair: &CompiledPair,
        mesh: &Mesh,
        normal_map: Option<&NormalMap>,
        settings: &RenderSettings,
    ) -> Result<RenderOutput, RenderError> {
        self.render_repeated(pair, mesh, normal_map, settings, 1)
            .map(|(out, _)| out)
    }

    /// Renders once, then submits the same recorded commands `draws - 1` more
    /// times: the picture and the times of every submission. Only the draw is
    /// between the timestamps; uploads and readback are recorded around it and
    /// repeat with it, so they are in the submission times.
    pub fn time_draws(
        &mut self,
        pair: &CompiledPair,
        mesh: &Mesh,
        normal_map: Option<&NormalMap>,
        settings: &RenderSettings,
        draws: usize,
    ) -> Result<(RenderOutput, DrawTimes), RenderError> {
        self.render_repeated(pair, mesh, normal_map, settings, draws.max(1))
    }

    fn render_repeated(
        &mut self,
        pair: &CompiledPair,
        mesh: &Mesh,
        normal_map: Option<&NormalMap>,
        settings: &RenderSettings,
        draws: usize,
    ) -> Result<(RenderOutput, DrawTimes), RenderError> {
        let start = Instant::now();
        let (width, height) = settings.size;
        let (key, pipeline_ms, pipeline_reused) = self.prepare(pair, settings)?;
        let device = self.device.clone();
        let mut bound = vec![format!(
            "device: {} ({})",
            device.summary.name,
            device.summary.kind.describe()
        )];

        let t = Instant::now();
        let target = OffscreenTarget::new(&device, width, height, settings.msaa)?;
        let readback = Readback::new(&device, width, height)?;
        bound.push(self.describe_target(width, height, settings.msaa));
        let name = format!("draw {} on {}", pair.name, mesh.name);
        let commands = if draws > 1 {
            Commands::begin_reusable(&device, &name)?
        } else {
            Commands::begin(&device, &name)?
        };
        let cmd = commands.cmd;
        let pipeline = &self.pipelines[&key];
        let mut resources = DrawResources::new(&device, cmd, pipeline, pair, mesh, normal_map)?;
        bound.append(&mut resources.bound);
        bound.extend(resources.write_uniforms(pair, mesh, settings, self.depth_mapping())?);
        let queries = TimestampQueries::new(&device)?;
        if let Some(q) = &queries {
            q.reset(cmd);
        }
        record_draw(
            &device,
            cmd,
            pipeline,
            &target,
            &resources,
            settings.background,
            queries.as_ref(),
        );
        readback.record(&device, cmd, target.output());
        let setup_ms = ms(t.elapsed());

        let t = Instant::now();
        // On a timeout the device is marked lost and every wrapper above skips its
        // destruction when dropped: the driver may still be running the shader.
        commands.submit_and_wait(self.options.fence_timeout)?;
        let submit_wait_ms = ms(t.elapsed());
        let gpu_draw_ms = queries.as_ref().and_then(|q| q.elapsed_ms());
        let mut times = DrawTimes {
            gpu_ms: gpu_draw_ms.into_iter().collect(),
            submit_ms: vec![submit_wait_ms],
        };
        for _ in 1..draws {
            let t = Instant::now();
            commands.resubmit_and_wait(self.options.fence_timeout)?;
            times.submit_ms.push(ms(t.elapsed()));
            times
                .gpu_ms
                .extend(queries.as_ref().and_then(|q| q.elapsed_ms()));
        }

        let t = Instant::now();
        let mut out = read_pixels(readback, width, height, bound);
        out.timings = RenderTimings {
            pipeline_ms,
            pipeline_reused,
            setup_ms,
            submit_wait_ms,
            gpu_draw_ms,
            readback_ms: ms(t.elapsed()),
            total_ms: ms(start.elapsed()),
        };
        Ok((out, times))
    }

    /// The checks every draw makes, then the pipeline (made once per pair and
    /// sample count): its key, the time it took and whether it was reused.
    fn prepare(
        &mut self,
        pair: &CompiledPair,
        settings: &RenderSettings,
    ) -> Result<((blake3::Hash, u32), f64, bool), RenderError> {
        if self.device.is_lost() {
            return Err(GpuError::DeviceLost.into());
        }
        let (width, height) = settings.size;
        check_size(&self.device, width, height)?;
        let samples = sample_count(&self.device, settings.msaa)?;
        self.check_budget(width, height, settings.msaa)?;
        check_parameters(pair.interface.uniform_block.as_ref(), &settings.params)?;
        let t = Instant::now();
        let key = (pipeline_key(pair), settings.msaa);
        let reused = self.pipelines.contains_key(&key);
        if !reused {
            let p = Pipeline::new(&self.device, &self.cache, &PipelineDesc { pair, samples })?;
            self.pipelines.insert(key, p);
        }
        Ok((key, ms(t.elapsed()), reused))
    }

    fn describe_target(&self, width: u32, height: u32, msaa: u32) -> String {
        format!(
            "target: {width}x{height} RGBA32F + D32, {msaa}x MSAA, depth {}",
            match self.depth_mapping() {
                DepthMapping::NegativeOneToOne =>
                    "[-w, w] via VK_EXT_depth_clip_control negativeOneToOne",
                DepthMapping::ProjectionFixup => "remapped to [0, w] in the uploaded projection",
            }
        )
    }

    /// Records one frame of `pair` on `mesh` into `cmd`, which the caller submits
    /// and waits for before the next call: the same checks, pipeline, binding and
    /// commands as [`Renderer::render`], drawn into `live`'s target, which
    /// (with its buffers, textures and descriptor set) is kept from frame to
    /// frame and remade only when the size, the sample count or the pair changes
    /// or [`LiveTarget::forget_scene`] was called. Afterwards the picture is in
    /// [`LiveFrame::image`], in TRANSFER_SRC_OPTIMAL, for the caller to copy out.
    pub fn record_live(
        &mut self,
        live: &mut Option<LiveTarget>,
        cmd: vk::CommandBuffer,
        pair: &CompiledPair,
        mesh: &Mesh,
        normal_map: Option<&NormalMap>,
        settings: &RenderSettings,
    ) -> Result<LiveFrame, RenderError> {
        let (key, pipeline_ms, pipeline_reused) = self.prepare(pair, settings)?;
        let t = Instant::now();
        let device = self.device.clone();
        let (width, height) = settings.size;
        if live
            .as_ref()
            .is_none_or(|l| l.size != settings.size || l.msaa != settings.msaa)
        {
            *live = None;
            *live = Some(LiveTarget {
                target: OffscreenTarget::new(&device, width, height, settings.msaa)?,
                size: settings.size,
                msaa: settings.msaa,
                scene: None,
            });
        }
        let live = live.as_mut().expect("made above");
        let pipeline = &self.pipelines[&key];
        if live.scene.as_ref().is_none_or(|(k, _)| *k != key) {
            live.scene = None;
            let resources = DrawResources::new(&device, cmd, pipeline, pair, mesh, normal_map)?;
            live.scene = Some((key, resources));
        }
        let (_, resources) = live.scene.as_mut().expect("made above");
        resources.write_uniforms(pair, mesh, settings, self.depth_mapping())?;
        record_draw(
            &device,
            cmd,
            pipeline,
            &live.target,
            resources,
            settings.background,
            None,
        );
        Ok(LiveFrame {
            image: live.target.output().raw,
            extent: vk::Extent2D { width, height },
            pipeline_ms,
            pipeline_reused,
            record_ms: ms(t.elapsed()),
        })
    }

    /// Reads back the picture the last submitted [`Renderer::record_live`] frame
    /// left in `live` (once that submission has finished), as a render would.
    pub fn read_live(&self, live: &LiveTarget) -> Result<RenderOutput, RenderError> {
        let (width, height) = live.size;
        let readback = Readback::new(&self.device, width, height)?;
        let commands = Commands::begin(&self.device, "read the window's picture")?;
        readback.record(&self.device, commands.cmd, live.target.output());
        commands.submit_and_wait(self.options.fence_timeout)?;
        Ok(read_pixels(readback, width, height, Vec::new()))
    }

    /// How long a draw may take before it is abandoned and the device marked lost.
    pub fn fence_timeout(&self) -> Duration {
        self.options.fence_timeout
    }

    fn check_budget(&self, width: u32, height: u32, msaa: u32) -> Result<(), GpuError> {
        let pixels = width as u64 * height as u64;
        // Colour (16 B) and depth (4 B) per sample, a resolve image with MSAA,
        // and the 16 B readback.
        let per_pixel = 20 * msaa as u64 + if msaa > 1 { 16 } else { 0 } + 16;
        let bytes = pixels * per_pixel;
        if bytes > self.options.max_target_bytes {
            return Err(GpuError::BadSize {
                width,
                height,
                reason: format!(
                    "the target and readback would take {} MiB, over the {} MiB limit",
                    bytes >> 20,
                    self.options.max_target_bytes >> 20
                ),
            });
        }
        Ok(())
    }
}

/// The target, kept between frames, that [`Renderer::record_live`] draws into,
/// with what the current pair and mesh need bound.
pub struct LiveTarget {
    // Field order is drop order: the resources bound to the pipeline first.
    scene: Option<((blake3::Hash, u32), DrawResources)>,
    target: OffscreenTarget,
    size: (u32, u32),
    msaa: u32,
}

impl LiveTarget {
    /// Drops the vertex buffers, textures and descriptor set, so the next frame
    /// uploads the mesh and normal map again (after the caller loads new ones).
    /// Only once the last frame recorded has finished.
    pub fn forget_scene(&mut self) {
        self.scene = None;
    }
}

/// What [`Renderer::record_live`] recorded.
#[derive(Debug, Clone, Copy)]
pub struct LiveFrame {
    /// The single-sampled RGBA32F picture, in TRANSFER_SRC_OPTIMAL.
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    pub pipeline_ms: f64,
    pub pipeline_reused: bool,
    /// Uploads, uniforms and recording.
    pub record_ms: f64,
}

/// The buffers, textures and descriptor set one pair on one mesh draws with.
struct DrawResources {
    vertices: Option<Buffer>,
    indices: Buffer,
    index_count: u32,
    /// Host-visible, rewritten before each submission.
    uniforms: Option<Buffer>,
    // Kept alive for the descriptor set that points at them.
    _textures: Vec<SampledTexture>,
    set: Option<DescriptorSet>,
    /// What was bound, one line each.
    bound: Vec<String>,
}

impl DrawResources {
    /// Uploads the attributes the pair reads and the textures it samples (the
    /// texture copies are recorded into `cmd`) and writes the descriptor set.
    fn new(
        device: &Arc<Device>,
        cmd: vk::CommandBuffer,
        pipeline: &Pipeline,
        pair: &CompiledPair,
        mesh: &Mesh,
        normal_map: Option<&NormalMap>,
    ) -> Result<Self, RenderError> {
        // Checked where it is uploaded: the viewer's frames reuse the upload, so
        // a large mesh is not scanned again every frame.
        check_mesh(mesh)?;
        let interface = &pair.interface;
        let mut bound = Vec::new();
        let vertices = if interface.vertex_inputs.is_empty() {
            None
        } else {
            Some(Buffer::with_data(
                device,
                format!("{} vertices", mesh.name),
                vk::BufferUsageFlags::VERTEX_BUFFER,
                bytemuck::cast_slice(&mesh.vertices),
            )?)
        };
        bound.push(format!(
            "vertex attributes: {}",
            if interface.vertex_inputs.is_empty() {
                "none (no vertex buffer bound)".to_string()
            } else {
                interface
                    .vertex_inputs
                    .iter()
                    .map(|v| format!("{} (location {})", v.name, v.location))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        ));
        let indices = Buffer::with_data(
            device,
            format!("{} indices", mesh.name),
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice(&mesh.indices),
        )?;
        bound.push(format!(
            "mesh: {} ({} vertices, {} triangles)",
            mesh.name,
            mesh.vertices.len(),
            mesh.triangle_count()
        ));
        let uniforms = interface
            .uniform_block
            .as_ref()
            .map(|b| {
                Buffer::new(
                    device,
                    BufferDesc::cpu_to_gpu(
                        "uniform block",
                        b.size as u64,
                        vk::BufferUsageFlags::UNIFORM_BUFFER,
                    ),
                )
            })
            .transpose()?;
        let mut textures = Vec::with_capacity(interface.textures.len());
        for t in &interface.textures {
            let (tex, what) = texture_for(&t.name, normal_map);
            bound.push(format!(
                "texture {} (bindings {}+{}): {what}, {}x{}",
                t.name, t.texture_binding, t.sampler_binding, tex.width, tex.height
            ));
            textures.push(SampledTexture::upload(
                device, cmd, &t.name, tex.width, tex.height, &tex.rgba8,
            )?);
        }
        let set = DescriptorSet::new(device, pipeline, interface, uniforms.as_ref(), &textures)?;
        Ok(DrawResources {
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
            uniforms,
            _textures: textures,
            set,
            bound,
        })
    }

    /// Fills the uniform block for this frame; what was bound, one line per
    /// member. The GPU must be done with the previous contents.
    fn write_uniforms(
        &mut self,
        pair: &CompiledPair,
        mesh: &Mesh,
        settings: &RenderSettings,
        mapping: DepthMapping,
    ) -> Result<Vec<String>, RenderError> {
        let (Some(block), Some(buffer)) = (&pair.interface.uniform_block, &mut self.uniforms)
        else {
            return Ok(Vec::new());
        };
        let frame = FrameInputs {
            model: mesh.model_matrix,
            camera: settings.camera,
            light: settings.light,
            viewport: settings.size,
            time: settings.time,
        };
        let filled = fill_block(block, &frame, &settings.params, mapping)?;
        buffer.mapped_mut()[..filled.bytes.len()].copy_from_slice(&filled.bytes);
        Ok(filled.bound)
    }
}

/// Records the clear, the draw (between the timestamps, when given) and the
/// move of the picture to TRANSFER_SRC_OPTIMAL.
fn record_draw(
    device: &Device,
    cmd: vk::CommandBuffer,
    pipeline: &Pipeline,
    target: &OffscreenTarget,
    res: &DrawResources,
    background: [f32; 3],
    queries: Option<&TimestampQueries>,
) {
    let extent = target.output().extent();
    target.begin(device, cmd, background);
    let viewport = [vk::Viewport {
        x: 0.0,
        // Negative height: OpenGL's +Y-up clip space lands upright.
        y: extent.height as f32,
        width: extent.width as f32,
        height: -(extent.height as f32),
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D {
        offset: vk::Offset2D { x: 0, y: 0 },
        extent,
    }];
    // SAFETY: `cmd` is recording inside dynamic rendering on a target whose
    // formats and samples match the pipeline; every bound buffer and set is
    // alive until the caller's fence, and the index count matches the buffer.
    unsafe {
        let raw = &device.raw;
        raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        raw.cmd_set_viewport(cmd, 0, &viewport);
        raw.cmd_set_scissor(cmd, 0, &scissor);
        if let Some(v) = &res.vertices {
            raw.cmd_bind_vertex_buffers(cmd, 0, &[v.raw], &[0]);
        }
        raw.cmd_bind_index_buffer(cmd, res.indices.raw, 0, vk::IndexType::UINT32);
        if let Some(s) = &res.set {
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline.layout,
                0,
                &[s.raw],
                &[],
            );
        }
    }
    if let Some(q) = queries {
        q.write(cmd, true);
    }
    // SAFETY: as above.
    unsafe {
        device
            .raw
            .cmd_draw_indexed(cmd, res.index_count, 1, 0, 0, 0)
    };
    if let Some(q) = queries {
        q.write(cmd, false);
    }
    target.end(device, cmd);
}

/// The pixels of a finished readback, with their NaN and infinity counts.
fn read_pixels(readback: Readback, width: u32, height: u32, bound: Vec<String>) -> RenderOutput {
    let rgba = readback.into_pixels();
    let bad = count_non_finite(&rgba, width);
    RenderOutput {
        width,
        height,
        rgba,
        timings: RenderTimings::default(),
        bound,
        nan_pixels: bad.nan_pixels,
        inf_pixels: bad.inf_pixels,
        first_bad_pixel: bad.first_bad_pixel,
    }
}

/// Pipelines are reused for the same SPIR-V and interface.
fn pipeline_key(pair: &CompiledPair) -> blake3::Hash {
    let mut h = blake3::Hasher::new();
    h.update(bytemuck::cast_slice(&pair.vertex_spv));
    h.update(&[0xff]);
    h.update(bytemuck::cast_slice(&pair.fragment_spv));
    h.update(
        serde_json::to_string(&pair.interface)
            .unwrap_or_default()
            .as_bytes(),
    );
    h.finalize()
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Index checks the GPU would not make: an index past the vertices reads
/// outside the buffer.
fn check_mesh(mesh: &Mesh) -> Result<(), RenderError> {
    let bad = |reason: String| RenderError::BadMesh {
        name: mesh.name.clone(),
        reason,
    };
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(bad(format!(
            "{} indices is not a whole number of triangles",
            mesh.indices.len()
        )));
    }
    if mesh.indices.is_empty() {
        return Err(bad("no triangles".into()));
    }
    let n = mesh.vertices.len();
    if let Some((i, v)) = mesh
        .indices
        .iter()
        .enumerate()
        .find(|(_, v)| **v as usize >= n)
    {
        return Err(bad(format!(
            "index {i} is {v}, but there are only {n} vertices"
        )));
    }
    Ok(())
}

/// The image bound to a sampler: the scene's normal map for `texNormalMap` (a
/// flat one when none was given), a 1x1 white texture for any other sampler.
fn texture_for(name: &str, normal_map: Option<&NormalMap>) -> (NormalMap, String) {
    if name == NORMAL_MAP {
        if let Some(m) = normal_map {
            return (m.clone(), format!("normal map '{}'", m.name));
        }
        return (
            NormalMap {
                name: "flat".into(),
                width: 1,
                height: 1,
                rgba8: vec![128, 128, 255, 255],
            },
            "flat normal map (none given)".into(),
        );
    }
    (
        NormalMap {
            name: "white".into(),
            width: 1,
            height: 1,
            rgba8: vec![255; 4],
        },
        "1x1 white placeholder (no texture for this sampler)".into(),
    )
}

impl RenderOutput {
    /// The picture as the PNG holds it (see [`RenderOutput::rgb8`]).
    pub fn write_png(&self, path: &Path) -> Result<(), RenderError> {
        let rgb = self.rgb8();
        Ok(crate::output::save(path, &self.png(&rgb))?)
    }

    /// The picture as a new PNG `dir/STEM.png` (or `STEM-1.png`, ...) that
    /// replaces no file; returns its name.
    pub fn write_new_png(&self, dir: &Path, stem: &str) -> Result<PathBuf, RenderError> {
        let rgb = self.rgb8();
        Ok(crate::output::save_new(dir, stem, &self.png(&rgb))?)
    }

    /// The picture as RGBA32F OpenEXR, unclamped.
    pub fn write_exr(&self, path: &Path) -> Result<(), RenderError> {
        let picture = crate::output::Picture::Rgba32F {
            width: self.width,
            height: self.height,
            data: &self.rgba,
        };
        Ok(crate::output::save(path, &picture)?)
    }

    fn png<'a>(&self, rgb: &'a [u8]) -> crate::output::Picture<'a> {
        crate::output::Picture::Rgb8 {
            width: self.width,
            height: self.height,
            data: rgb,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::model::Vertex;
    use glam::DMat4;

    fn mesh(indices: Vec<u32>) -> Mesh {
        Mesh {
            name: "tri".into(),
            vertices: vec![Vertex::default(); 3],
            indices,
            model_matrix: DMat4::IDENTITY,
        }
    }

    #[test]
    fn meshes_with_bad_indices_are_refused() {
        assert!(check_mesh(&mesh(vec![0, 1, 2])).is_ok());
        let err = check_mesh(&mesh(vec![0, 1, 3])).unwrap_err().to_string();
        assert!(err.contains("index 2 is 3") && err.contains("tri"), "{err}");
        assert!(check_mesh(&mesh(vec![0, 1])).is_err());
        assert!(check_mesh(&mesh(vec![])).is_err());
    }

    #[test]
    fn png_values_are_clamped_without_srgb() {
        let out = RenderOutput {
            width: 2,
            height: 1,
            rgba: vec![0.5, -1.0, 7.0, 1.0, f32::NAN, 0.2, 1.0, 0.0],
            timings: RenderTimings::default(),
            bound: vec![],
            nan_pixels: 1,
            inf_pixels: 0,
            first_bad_pixel: Some((1, 0)),
        };
        assert_eq!(out.rgb8(), vec![128, 0, 255, 0, 51, 255]);
    }

    #[test]
    fn only_texnormalmap_gets_the_normal_map() {
        let map = NormalMap {
            name: "bumpy".into(),
            width: 2,
            height: 1,
            rgba8: vec![0; 8],
        };
        assert_eq!(texture_for(NORMAL_MAP, Some(&map)).0, map);
        assert_eq!(
            texture_for(NORMAL_MAP, None).0.rgba8,
            vec![128, 128, 255, 255]
        );
        assert_eq!(texture_for("texOther", Some(&map)).0.rgba8, vec![255; 4]);
    }
}
