//! The textures of a plan on Vulkan: every texture the file makes uploaded
//! once, before its draws, and per draw a view of the levels each sampler
//! reads and a sampler with its GL state.
//!
//! In: the plan's textures and a draw's [`DrawTexture`]s. Out: the
//! uploaded [`GlTexture`]s and, per draw, the views and samplers (kept alive
//! until the submission's fence) with the (view, sampler) pairs of its
//! descriptor set. A sampler with no complete texture reads a 1x1 texture of
//! (0, 0, 0, 1), GL's incomplete texture. Refuses: what the device refuses
//! (a border colour it cannot take).

use ash::vk;
use std::sync::Arc;

use crate::gpu::device::Device;
use crate::gpu::gl_texture::{GlSampler, GlTexture, GlView, Level, SamplerDesc, Texels};
use crate::gpu::GpuError;

use super::script::{Op, Plan};
use super::textures::{Compare, DrawTexture, Filter, Params, Target, Wrap};

/// The textures of one execution: the plan's, then the placeholders made.
pub struct Uploaded {
    textures: Vec<GlTexture>,
    /// GL's incomplete texture, per target, made when first needed.
    missing: [Option<GlTexture>; 2],
}

/// What one draw binds: the views and samplers and their raw pairs.
pub struct DrawBindings {
    _views: Vec<GlView>,
    _samplers: Vec<GlSampler>,
    pub pairs: Vec<(vk::ImageView, vk::Sampler)>,
}

fn one_d(t: Target) -> bool {
    t == Target::OneD
}

/// Records the upload of every texture of the plan into `cmd` (outside
/// rendering), with the placeholders its draws need.
pub fn upload(
    device: &Arc<Device>,
    cmd: vk::CommandBuffer,
    plan: &Plan,
) -> Result<Uploaded, GpuError> {
    let textures = plan
        .textures
        .iter()
        .enumerate()
        .map(|(i, d)| {
            GlTexture::upload(
                device,
                cmd,
                &format!("texture {i}"),
                one_d(d.target),
                &d.levels,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut missing = [None, None];
    for target in [Target::TwoD, Target::OneD] {
        let needed = plan.ops.iter().any(
            |op| matches!(op, Op::Draw(d) if d.textures.contains(&DrawTexture::Missing(target))),
        );
        if needed {
            let level = Level {
                width: 1,
                height: 1,
                texels: Texels::Rgba(vec![[0.0, 0.0, 0.0, 1.0]]),
            };
            missing[one_d(target) as usize] = Some(GlTexture::upload(
                device,
                cmd,
                "incomplete texture",
                one_d(target),
                &[level],
            )?);
        }
    }
    Ok(Uploaded { textures, missing })
}

fn filter(f: Filter) -> vk::Filter {
    match f {
        Filter::Nearest => vk::Filter::NEAREST,
        Filter::Linear => vk::Filter::LINEAR,
    }
}

fn wrap(w: Wrap) -> vk::SamplerAddressMode {
    match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    }
}

fn compare(c: Compare) -> vk::CompareOp {
    match c {
        Compare::Never => vk::CompareOp::NEVER,
        Compare::Less => vk::CompareOp::LESS,
        Compare::Equal => vk::CompareOp::EQUAL,
        Compare::LessOrEqual => vk::CompareOp::LESS_OR_EQUAL,
        Compare::Greater => vk::CompareOp::GREATER,
        Compare::NotEqual => vk::CompareOp::NOT_EQUAL,
        Compare::GreaterOrEqual => vk::CompareOp::GREATER_OR_EQUAL,
        Compare::Always => vk::CompareOp::ALWAYS,
    }
}

/// GL's texture state as a Vulkan sampler; `compares` for shadow samplers.
pub fn sampler_desc(p: &Params, compares: bool) -> SamplerDesc {
    SamplerDesc {
        mag: filter(p.mag),
        min: filter(p.min.filter),
        mipmap: p.min.mipmap.map(|m| match m {
            Filter::Nearest => vk::SamplerMipmapMode::NEAREST,
            Filter::Linear => vk::SamplerMipmapMode::LINEAR,
        }),
        wrap: p.wrap.map(wrap),
        border: p.border,
        compare: (compares && p.compare_mode).then(|| compare(p.compare_func)),
        lod_bias: p.lod_bias,
    }
}

impl Uploaded {
    /// The views and samplers of one draw of the plan `upload` was given.
    pub fn bind(
        &self,
        device: &Arc<Device>,
        draw: &[DrawTexture],
    ) -> Result<DrawBindings, GpuError> {
        let mut views = Vec::with_capacity(draw.len());
        let mut samplers = Vec::with_capacity(draw.len());
        for d in draw {
            let (view, desc) = match d {
                DrawTexture::Bound {
                    image,
                    params,
                    first,
                    count,
                } => {
                    let t = &self.textures[*image];
                    let depth = t.format != vk::Format::R8G8B8A8_UNORM;
                    (t.view(*first, *count)?, sampler_desc(params, depth))
                }
                DrawTexture::Missing(target) => {
                    let Some(t) = &self.missing[one_d(*target) as usize] else {
                        return Err(GpuError::MissingFeature {
                            device: device.summary.name.clone(),
                            what: "the placeholder of an incomplete texture".into(),
                        });
                    };
                    let mut p = Params::default();
                    p.min.mipmap = None;
                    (t.view(0, 1)?, sampler_desc(&p, false))
                }
            };
            views.push(view);
            samplers.push(GlSampler::new(device, &desc)?);
        }
        let pairs = views
            .iter()
            .zip(&samplers)
            .map(|(v, s)| (v.raw, s.raw))
            .collect();
        Ok(DrawBindings {
            _views: views,
            _samplers: samplers,
            pairs,
        })
    }
}
