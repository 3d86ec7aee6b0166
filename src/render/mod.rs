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
//!
//! Here the renderer and its options; `resources` what one draw binds,
//! `live` the viewer's kept target, `output` the picture read back and the
//! files written from it.

use ash::vk;
use serde::Serialize;
use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::compiler::CompiledPair;
use crate::framework_values::FrameInputs;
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
use crate::normal_map::NormalMap;
pub use crate::picture::RenderSettings;

mod live;
mod output;
mod resources;

pub use live::{LiveFrame, LiveTarget};
use output::read_pixels;
pub use output::RenderOutput;
use resources::{record_draw, DrawResources};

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

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("model '{name}': {reason}")]
    BadMesh { name: String, reason: String },
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}

impl RenderError {
    /// Whether the draw left the device abandoned ([`GpuError::abandons_device`]).
    pub fn abandons_device(&self) -> bool {
        matches!(self, RenderError::Gpu(e) if e.abandons_device())
    }
}

/// The most pipelines a renderer keeps: the least recently used goes first.
/// Enough for every pair a scene, the viewer or one graded student draws
/// again; no draw is in flight when one goes (every draw is waited for).
pub const MAX_PIPELINES: usize = 32;

/// The instance, device and pipelines, reused across renders.
pub struct Renderer {
    // Field order is drop order: pipelines before the cache they were made with
    // is saved, the device last.
    /// The pipelines made, most recently used last, at most
    /// [`MAX_PIPELINES`]: a class graded on one renderer makes nine for every
    /// student, and each holds the driver's compiled shaders.
    pipelines: Vec<((blake3::Hash, u32), Pipeline)>,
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
            pipelines: Vec::new(),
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
        self.time_draws(pair, mesh, normal_map, settings, 1)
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
        let draws = draws.max(1);
        let start = Instant::now();
        let (width, height) = settings.size;
        let (_, pipeline_ms, pipeline_reused) = self.prepare(pair, settings)?;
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
        let pipeline = self.prepared();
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
        let work = crate::gpu::DrawWork {
            width,
            height,
            samples: settings.msaa,
            triangles: mesh.triangle_count(),
        };
        commands
            .submit_and_wait(self.options.fence_timeout)
            .map_err(|e| e.of_work(work))?;
        let submit_wait_ms = ms(t.elapsed());
        let gpu_draw_ms = queries.as_ref().and_then(|q| q.elapsed_ms());
        let mut times = DrawTimes {
            gpu_ms: gpu_draw_ms.into_iter().collect(),
            submit_ms: vec![submit_wait_ms],
        };
        for _ in 1..draws {
            let t = Instant::now();
            commands
                .resubmit_and_wait(self.options.fence_timeout)
                .map_err(|e| e.of_work(work))?;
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
        let found = self.pipelines.iter().position(|(k, _)| *k == key);
        let reused = found.is_some();
        let entry = match found {
            Some(i) => self.pipelines.remove(i),
            None => {
                if self.pipelines.len() >= MAX_PIPELINES {
                    self.pipelines.remove(0);
                }
                let p = Pipeline::new(
                    &self.device,
                    &self.cache,
                    &PipelineDesc::framework(pair, samples),
                )?;
                (key, p)
            }
        };
        self.pipelines.push(entry);
        Ok((key, ms(t.elapsed()), reused))
    }

    /// The pipeline [`Renderer::prepare`] made or found: it leaves it last.
    fn prepared(&self) -> &Pipeline {
        &self.pipelines.last().expect("prepare leaves a pipeline").1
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

    /// How long a draw may take before it is abandoned and the device marked lost.
    pub fn fence_timeout(&self) -> Duration {
        self.options.fence_timeout
    }

    /// The largest size at `want`'s aspect, no larger than `want`, that this
    /// device and the memory limit allow a target of: what the viewer draws a
    /// window at.
    pub fn fit_size(&self, want: (u32, u32), msaa: u32) -> (u32, u32) {
        let side = self.device.limits.max_image_dimension_2d;
        fit_size(
            want,
            side,
            self.options.max_target_bytes / bytes_per_pixel(msaa),
        )
    }

    fn check_budget(&self, width: u32, height: u32, msaa: u32) -> Result<(), GpuError> {
        let pixels = width as u64 * height as u64;
        let bytes = pixels * bytes_per_pixel(msaa);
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

/// The largest size at `want`'s aspect, no larger than `want`, with each side
/// at most `max_side` and at most `max_pixels` pixels in all.
fn fit_size(want: (u32, u32), max_side: u32, max_pixels: u64) -> (u32, u32) {
    let (w, h) = (want.0.max(1) as f64, want.1.max(1) as f64);
    let side = max_side as f64;
    let scale = (side / w)
        .min(side / h)
        .min((max_pixels as f64 / (w * h)).sqrt())
        .min(1.0);
    if scale >= 1.0 {
        return want;
    }
    let fit = |x: f64| ((x * scale).floor() as u32).clamp(1, max_side);
    (fit(w), fit(h))
}

/// Colour (16 B) and depth (4 B) per sample, a resolve image with MSAA, and the
/// 16 B readback: the memory one pixel of a picture takes.
fn bytes_per_pixel(msaa: u32) -> u64 {
    20 * msaa as u64 + if msaa > 1 { 16 } else { 0 } + 16
}

/// Pipelines are reused for the same SPIR-V and interface (here and in
/// `shader_test`).
pub(crate) fn pipeline_key(pair: &CompiledPair) -> blake3::Hash {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_size_past_the_limits_shrinks_at_its_aspect_and_one_within_stays() {
        assert_eq!(fit_size((800, 600), 16384, 1 << 26), (800, 600));
        let (w, h) = fit_size((32000, 16000), 16384, 1 << 40);
        assert_eq!((w, h), (16384, 8192));
        let (w, h) = fit_size((16000, 16000), 16384, 1 << 26);
        assert!(
            w as u64 * h as u64 <= 1 << 26 && w == h && w > 8000,
            "{w}x{h}"
        );
        assert_eq!(fit_size((5, 100000), 16384, 1 << 40), (1, 16384));
    }
}
