//! The interface of a compiled pair, as the runner binds it: vertex inputs,
//! varyings, the std140 uniform block, textures, the colour output, and which
//! compiler's SPIR-V is kept. Built from what the adapter declared (names,
//! types, defaults, locations) and what reflection found in the kept SPIR-V
//! (offsets and the block's size); written to `NAME.interface.json` by `build`.

use serde::{Deserialize, Serialize};

use super::{adapt, reflect, verdict, CompilerKind, Stage};
use crate::interface::GlslType;

/// A vertex input the vertex shader declares, at its fixed location.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
}

/// A varying shared by both stages, with the location the adapter gave it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VaryingBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
    /// `smooth`, `flat` or `noperspective`.
    pub interpolation: String,
}

/// Who supplies a uniform's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UniformSource {
    /// Filled by the runner from the scene (`crate::framework_values`).
    Framework,
    /// A user parameter: its default from the initialiser, overridable by name.
    User,
}

/// One member of the std140 uniform block at set 0, binding 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformMember {
    pub name: String,
    /// The type as the student declared it (bool stays bool here; it is carried
    /// as uint in the block).
    pub ty: GlslType,
    /// Byte offset inside the block, as reflected from the SPIR-V.
    pub offset: u32,
    pub source: UniformSource,
    /// The initialiser's value, scalar components in column-major order; `None`
    /// for framework uniforms and for user uniforms without initialiser (which
    /// then default to 0, with a warning at compile time).
    pub default: Option<Vec<f64>>,
}

/// The std140 block all loose uniforms are gathered into.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformBlock {
    pub set: u32,
    pub binding: u32,
    /// Total size in bytes (std140, rounded up to 16).
    pub size: u32,
    pub members: Vec<UniformMember>,
}

/// A `sampler2D` of the original source, split into a texture and a sampler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TextureBinding {
    pub name: String,
    pub set: u32,
    pub texture_binding: u32,
    pub sampler_binding: u32,
    /// The sampler type as declared (`sampler2D`, `sampler1DShadow`).
    #[serde(default)]
    pub kind: String,
    /// The stages that sample it.
    pub stages: Vec<Stage>,
}

/// The fragment shader's single colour output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FragmentOutput {
    pub name: String,
    /// vec3 (alpha 1) or vec4.
    pub ty: GlslType,
}

/// Everything the runner needs to bind a compiled pair; written to
/// `NAME.interface.json` by `shadelab build`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairInterface {
    pub vertex_inputs: Vec<InputBinding>,
    pub varyings: Vec<VaryingBinding>,
    /// `None` when neither stage declares a uniform.
    pub uniform_block: Option<UniformBlock>,
    pub textures: Vec<TextureBinding>,
    pub fragment_output: FragmentOutput,
    /// Which compiler's SPIR-V was kept.
    pub compiler: CompilerKind,
    /// Why glslang's SPIR-V was kept, when it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback_reason: Option<String>,
}

/// A compiled pair, ready to draw.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompiledPair {
    pub name: String,
    pub vertex_spv: Vec<u32>,
    pub fragment_spv: Vec<u32>,
    pub interface: PairInterface,
}

/// The adapter's promises for one stage, in reflection's terms.
pub(super) fn declared_stage(
    declared: &adapt::DeclaredInterface,
    stage: Stage,
) -> reflect::DeclaredStage {
    let varyings = || {
        declared
            .varyings
            .iter()
            .map(|v| (v.name.clone(), v.location, v.ty))
            .collect::<Vec<_>>()
    };
    let uniforms = declared
        .uniforms
        .iter()
        .filter(|u| u.stages.contains(&stage) && u.structure.is_none())
        .map(|u| (u.block_name.clone(), u.ty.block_carrier(), u.array))
        .collect();
    match stage {
        Stage::Vertex => reflect::DeclaredStage {
            inputs: declared
                .vertex_inputs
                .iter()
                .map(|i| (i.name.clone(), i.location, i.ty))
                .collect(),
            outputs: varyings(),
            uniforms,
        },
        Stage::Fragment => reflect::DeclaredStage {
            inputs: varyings(),
            outputs: vec![(
                declared.fragment_output.name.clone(),
                0,
                declared.fragment_output.ty,
            )],
            uniforms,
        },
    }
}

/// The interface the runner binds by: names, types, defaults and locations as
/// the adapter declared them, uniform offsets and the block size as the kept
/// SPIR-V has them.
pub(super) fn pair_interface(
    declared: &adapt::DeclaredInterface,
    verdict: &verdict::Verdict,
) -> PairInterface {
    let block = verdict.stages.iter().find_map(|s| {
        s.reflection.blocks.iter().find(|b| {
            b.set == crate::interface::UNIFORM_SET && b.binding == crate::interface::UNIFORM_BINDING
        })
    });
    let uniform_block = (!declared.uniforms.is_empty()).then(|| {
        let reflected = |block_name: &str| {
            verdict
                .stages
                .iter()
                .flat_map(|s| &s.reflection.blocks)
                .flat_map(|b| &b.members)
                .find(|m| m.name.as_deref() == Some(block_name))
        };
        let members: Vec<UniformMember> = declared
            .uniforms
            .iter()
            .flat_map(|u| uniform_members(u, reflected(&u.block_name)))
            .collect();
        let needed = members
            .iter()
            .map(|m| m.offset + m.ty.std140_size_align().0)
            .max()
            .unwrap_or(0);
        let size = block.map(|b| b.size).unwrap_or(0).max(needed);
        UniformBlock {
            set: crate::interface::UNIFORM_SET,
            binding: crate::interface::UNIFORM_BINDING,
            size: size.div_ceil(16) * 16,
            members,
        }
    });
    PairInterface {
        vertex_inputs: declared.vertex_inputs.clone(),
        varyings: declared.varyings.clone(),
        uniform_block,
        textures: declared.textures.clone(),
        fragment_output: declared.fragment_output.clone(),
        compiler: verdict.compiler,
        fallback_reason: verdict.fallback_reason.clone(),
    }
}

/// The members the runner sets for one declared uniform: the uniform itself,
/// or each element of an array as `NAME[i]` at the reflected stride, with its
/// share of the initialiser's value.
fn uniform_members(
    u: &adapt::DeclaredUniform,
    reflected: Option<&reflect::ReflectedMember>,
) -> Vec<UniformMember> {
    let offset = reflected.map_or(0, |m| m.offset);
    if u.structure.is_some() {
        let mut out = Vec::new();
        if let Some(m) = reflected {
            struct_leaves(u, m, &u.name, 0, 0, &mut out);
        }
        // The initialiser's components come leaf after leaf, in this order.
        if let Some(values) = &u.default {
            let mut at = 0;
            for leaf in &mut out {
                let n = leaf.ty.components();
                leaf.default = values.get(at..at + n).map(<[f64]>::to_vec);
                at += n;
            }
        }
        return out;
    }
    let Some(len) = u.array else {
        return vec![UniformMember {
            name: u.name.clone(),
            ty: u.ty,
            offset,
            source: u.source,
            default: u.default.clone(),
        }];
    };
    // std140: every element starts on a 16-byte boundary.
    let std140_stride = u.ty.std140_size_align().0.div_ceil(16) * 16;
    let stride = reflected
        .and_then(|m| m.array)
        .map_or(std140_stride, |(_, stride)| stride);
    let n = u.ty.components();
    (0..len)
        .map(|i| UniformMember {
            name: format!("{}[{i}]", u.name),
            ty: u.ty,
            offset: offset + i * stride,
            source: u.source,
            default: u
                .default
                .as_ref()
                .and_then(|d| d.get(i as usize * n..(i as usize + 1) * n))
                .map(<[f64]>::to_vec),
        })
        .collect()
}

/// The leaves of a struct uniform (or of an array of them) as the runner
/// sets them: `s.v`, `s[1].m`, `s.inner.f[2]`, at the reflected offsets
/// (`base` plus the member's, members' offsets relative to their struct's).
fn struct_leaves(
    u: &adapt::DeclaredUniform,
    m: &reflect::ReflectedMember,
    name: &str,
    base: u32,
    depth: usize,
    out: &mut Vec<UniformMember>,
) {
    let start = base + m.offset;
    let elements: Vec<(String, u32)> = match m.array {
        Some((n, stride)) => (0..n)
            .map(|i| (format!("{name}[{i}]"), start + i * stride))
            .collect(),
        None => vec![(name.to_string(), start)],
    };
    for (element, at) in elements {
        if let Some(ty) = m.ty {
            out.push(UniformMember {
                name: element,
                ty,
                offset: at,
                source: u.source,
                default: None,
            });
        } else if depth < 8 {
            for inner in &m.members {
                let Some(member) = &inner.name else { continue };
                let inner_name = format!("{element}.{member}");
                struct_leaves(u, inner, &inner_name, at, depth + 1, out);
            }
        }
    }
}

/// What a lone file's adapter run declared, in reflection's terms.
pub(super) fn declared_lone_stage(iface: &adapt::StageInterface) -> reflect::DeclaredStage {
    let bindings = |v: &[VaryingBinding]| -> Vec<(String, u32, GlslType)> {
        v.iter()
            .map(|v| (v.name.clone(), v.location, v.ty))
            .collect()
    };
    reflect::DeclaredStage {
        inputs: bindings(&iface.inputs),
        outputs: bindings(&iface.outputs),
        uniforms: iface
            .uniforms
            .iter()
            .filter(|u| u.structure.is_none())
            .map(|u| (u.block_name.clone(), u.ty.block_carrier(), u.array))
            .collect(),
    }
}
