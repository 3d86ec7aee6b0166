//! SPIR-V -> the interface it actually has: uniform block members and offsets,
//! texture and sampler bindings, input and output locations.
//!
//! In: SPIR-V words from either compiler. Both are read by one path, naga's
//! `spv-in` front end, so a difference between naga's and glslang's reflection is
//! a difference in the SPIR-V, not in two readers. Out: a [`StageReflection`] per
//! stage, [`compare`] (naga vs glslang, as readable disagreements) and
//! [`check_declared`] (the kept SPIR-V against what the adapter declared).
//! Refuses SPIR-V that naga cannot read, or an interface type the framework has
//! no [`GlslType`] for ([`ReflectError`]).

use std::collections::BTreeMap;

use super::Stage;
use crate::interface::GlslType;

#[derive(Debug, Clone, thiserror::Error)]
pub enum ReflectError {
    #[error("the SPIR-V could not be read back: {0}")]
    Unreadable(String),
    #[error("the SPIR-V has no {0:?} entry point")]
    NoEntryPoint(Stage),
}

/// One `in` or `out` with a location.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedVarying {
    pub name: Option<String>,
    pub location: u32,
    /// `None` for a type outside [`GlslType`] (arrays, structs).
    pub ty: Option<GlslType>,
    /// `smooth`, `flat` or `noperspective`; `None` where SPIR-V leaves it implied.
    pub interpolation: Option<String>,
}

/// One member of a uniform block (or of a struct inside one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReflectedMember {
    pub name: Option<String>,
    pub offset: u32,
    /// The type, or an array's element type; `None` for a struct (then
    /// `members` has its members, offsets relative to this one's).
    pub ty: Option<GlslType>,
    /// An array: (element count, byte stride between elements).
    pub array: Option<(u32, u32)>,
    pub members: Vec<ReflectedMember>,
}

/// A uniform buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedBlock {
    pub set: u32,
    pub binding: u32,
    /// Size of the block struct in bytes.
    pub size: u32,
    pub members: Vec<ReflectedMember>,
}

/// What kind of opaque resource a binding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ResourceKind {
    Texture,
    Sampler,
}

/// A texture or sampler binding.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedResource {
    pub name: Option<String>,
    pub set: u32,
    pub binding: u32,
    pub kind: ResourceKind,
}

/// The interface of one stage's SPIR-V.
#[derive(Debug, Clone, PartialEq)]
pub struct StageReflection {
    pub stage: Stage,
    pub inputs: Vec<ReflectedVarying>,
    pub outputs: Vec<ReflectedVarying>,
    pub blocks: Vec<ReflectedBlock>,
    pub resources: Vec<ReflectedResource>,
}

/// Reads the interface of `words` for `stage`.
pub fn reflect(words: &[u32], stage: Stage) -> Result<StageReflection, ReflectError> {
    let options = naga::front::spv::Options {
        adjust_coordinate_space: false,
        strict_capabilities: false,
        block_ctx_dump_prefix: None,
    };
    // spv-in is fed SPIR-V from two compilers; it has no known panics, but a
    // reflection failure must stay a diagnostic either way.
    let module = super::naga_path::guarded(|| {
        naga::front::spv::Frontend::new(words.iter().copied(), &options).parse()
    })
    .map_err(ReflectError::Unreadable)?
    .map_err(|e| ReflectError::Unreadable(e.to_string()))?;

    let naga_stage = match stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
    };
    let entry = module
        .entry_points
        .iter()
        .find(|e| e.stage == naga_stage)
        .ok_or(ReflectError::NoEntryPoint(stage))?;

    let mut inputs = Vec::new();
    for arg in &entry.function.arguments {
        collect_locations(
            &module,
            arg.name.as_deref(),
            arg.ty,
            arg.binding.as_ref(),
            &mut inputs,
        );
    }
    let mut outputs = Vec::new();
    if let Some(result) = &entry.function.result {
        collect_locations(
            &module,
            None,
            result.ty,
            result.binding.as_ref(),
            &mut outputs,
        );
    }
    inputs.sort_by_key(|v| v.location);
    outputs.sort_by_key(|v| v.location);

    let mut blocks = Vec::new();
    let mut resources = Vec::new();
    for (_, var) in module.global_variables.iter() {
        let Some(binding) = &var.binding else {
            continue;
        };
        match (var.space, &module.types[var.ty].inner) {
            (naga::AddressSpace::Uniform, naga::TypeInner::Struct { members, span }) => {
                let (members, span) = unwrap_block(&module, members, *span);
                blocks.push(ReflectedBlock {
                    set: binding.group,
                    binding: binding.binding,
                    size: span,
                    members: members
                        .iter()
                        .map(|m| reflected_member(&module, m, 0))
                        .collect(),
                })
            }
            (naga::AddressSpace::Handle, inner) => {
                let kind = match inner {
                    naga::TypeInner::Image { .. } => ResourceKind::Texture,
                    naga::TypeInner::Sampler { .. } => ResourceKind::Sampler,
                    _ => continue,
                };
                resources.push(ReflectedResource {
                    name: var.name.clone(),
                    set: binding.group,
                    binding: binding.binding,
                    kind,
                });
            }
            _ => {}
        }
    }
    blocks.sort_by_key(|b| (b.set, b.binding));
    resources.sort_by_key(|r| (r.set, r.binding));
    Ok(StageReflection {
        stage,
        inputs,
        outputs,
        blocks,
        resources,
    })
}

/// How deep structs inside a uniform block are followed.
const MAX_STRUCT_DEPTH: usize = 8;

/// A block member: its type, or an array's element type and stride, or a
/// struct's members.
fn reflected_member(
    module: &naga::Module,
    m: &naga::StructMember,
    depth: usize,
) -> ReflectedMember {
    let mut out = ReflectedMember {
        name: m.name.clone(),
        offset: m.offset,
        ..ReflectedMember::default()
    };
    let mut inner = &module.types[m.ty].inner;
    if let naga::TypeInner::Array {
        base,
        size: naga::ArraySize::Constant(n),
        stride,
    } = inner
    {
        out.array = Some((n.get(), *stride));
        inner = &module.types[*base].inner;
    }
    match inner {
        naga::TypeInner::Struct { members, .. } if depth < MAX_STRUCT_DEPTH => {
            out.members = members
                .iter()
                .map(|m| reflected_member(module, m, depth + 1))
                .collect();
        }
        other => out.ty = glsl_type(other),
    }
    out
}

/// naga's writer wraps a block struct in an unnamed one-member struct; its
/// SPIR-V read back shows that wrapper, glslang's does not. Unwrapping it lets
/// both be compared member by member.
fn unwrap_block<'m>(
    module: &'m naga::Module,
    members: &'m [naga::StructMember],
    span: u32,
) -> (&'m [naga::StructMember], u32) {
    if let [only] = members {
        if only.name.is_none() && only.offset == 0 {
            if let naga::TypeInner::Struct { members, span } = &module.types[only.ty].inner {
                return (members, *span);
            }
        }
    }
    (members, span)
}

fn collect_locations(
    module: &naga::Module,
    name: Option<&str>,
    ty: naga::Handle<naga::Type>,
    binding: Option<&naga::Binding>,
    out: &mut Vec<ReflectedVarying>,
) {
    match binding {
        Some(naga::Binding::Location {
            location,
            interpolation,
            ..
        }) => out.push(ReflectedVarying {
            name: name.map(str::to_string),
            location: *location,
            ty: glsl_type(&module.types[ty].inner),
            interpolation: interpolation.map(|i| {
                match i {
                    naga::Interpolation::Perspective => "smooth",
                    naga::Interpolation::Linear => "noperspective",
                    naga::Interpolation::Flat => "flat",
                    naga::Interpolation::PerVertex => "pervertex",
                }
                .to_string()
            }),
        }),
        Some(naga::Binding::BuiltIn(_)) => {}
        None => {
            if let naga::TypeInner::Struct { members, .. } = &module.types[ty].inner {
                for m in members {
                    collect_locations(module, m.name.as_deref(), m.ty, m.binding.as_ref(), out);
                }
            }
        }
    }
}

/// naga's type -> the framework's, where there is one.
fn glsl_type(inner: &naga::TypeInner) -> Option<GlslType> {
    use naga::{ScalarKind as K, TypeInner as T, VectorSize as N};
    let pick = |kind: K, n: u8| -> Option<GlslType> {
        let row = match kind {
            K::Float => [
                GlslType::Float,
                GlslType::Vec2,
                GlslType::Vec3,
                GlslType::Vec4,
            ],
            K::Sint => [
                GlslType::Int,
                GlslType::IVec2,
                GlslType::IVec3,
                GlslType::IVec4,
            ],
            K::Uint => [
                GlslType::UInt,
                GlslType::UVec2,
                GlslType::UVec3,
                GlslType::UVec4,
            ],
            K::Bool => [
                GlslType::Bool,
                GlslType::BVec2,
                GlslType::BVec3,
                GlslType::BVec4,
            ],
            _ => return None,
        };
        row.get(usize::from(n) - 1).copied()
    };
    let width = |n: N| n as u8;
    match inner {
        T::Scalar(s) if s.width == 4 || s.kind == K::Bool => pick(s.kind, 1),
        T::Vector { size, scalar } if scalar.width == 4 || scalar.kind == K::Bool => {
            pick(scalar.kind, width(*size))
        }
        T::Matrix {
            columns,
            rows,
            scalar,
        } if scalar.width == 4 => GlslType::matrix(width(*columns).into(), width(*rows).into()),
        _ => None,
    }
}

/// The bytes a member takes (an array: up to the end of its last element;
/// a struct: up to the end of its last member).
pub fn member_size(m: &ReflectedMember) -> u32 {
    let one = match m.ty {
        Some(t) => t.std140_size_align().0,
        None => m
            .members
            .iter()
            .map(|x| x.offset + member_size(x))
            .max()
            .unwrap_or(0),
    };
    match m.array {
        Some((n, stride)) => stride * n.saturating_sub(1) + one,
        None => one,
    }
}

fn show(name: &Option<String>) -> &str {
    name.as_deref().unwrap_or("<unnamed>")
}

fn show_ty(ty: Option<GlslType>) -> &'static str {
    ty.map(GlslType::name).unwrap_or("<other type>")
}

/// Where naga's and glslang's SPIR-V of the same adapted stage disagree: uniform
/// block members (name, offset, type), block sizes, resource bindings, and input
/// and output locations and types. Empty when they agree.
pub fn compare(naga: &StageReflection, glslang: &StageReflection) -> Vec<String> {
    let mut out = Vec::new();
    let stage = naga.stage.name();
    compare_varyings(stage, "input", &naga.inputs, &glslang.inputs, &mut out);
    compare_varyings(stage, "output", &naga.outputs, &glslang.outputs, &mut out);

    let blocks = |r: &StageReflection| -> BTreeMap<(u32, u32), ReflectedBlock> {
        r.blocks
            .iter()
            .map(|b| ((b.set, b.binding), b.clone()))
            .collect()
    };
    let (nb, gb) = (blocks(naga), blocks(glslang));
    for (key, n) in &nb {
        let Some(g) = gb.get(key) else {
            out.push(format!(
                "{stage}: uniform block at set {} binding {} is in naga's SPIR-V only",
                key.0, key.1
            ));
            continue;
        };
        for m in &n.members {
            match g.members.iter().find(|gm| gm.name == m.name) {
                None => out.push(format!(
                    "{stage}: uniform `{}` is in naga's block only",
                    show(&m.name)
                )),
                Some(gm) if gm.offset != m.offset || gm.ty != m.ty || gm.array != m.array => out.push(format!(
                    "{stage}: uniform `{}` is {} at offset {} in naga's SPIR-V but {} at offset {} in glslang's",
                    show(&m.name),
                    show_ty(m.ty),
                    m.offset,
                    show_ty(gm.ty),
                    gm.offset
                )),
                Some(_) => {}
            }
        }
        for gm in &g.members {
            if !n.members.iter().any(|m| m.name == gm.name) {
                out.push(format!(
                    "{stage}: uniform `{}` is in glslang's block only",
                    show(&gm.name)
                ));
            }
        }
        // glslang sizes a block by its last member; naga rounds the struct up to
        // its alignment. Both read the same bytes, so only a smaller size in
        // either than the other's members need is a real disagreement.
        let needed = |b: &ReflectedBlock| {
            b.members
                .iter()
                .map(|m| m.offset + member_size(m))
                .max()
                .unwrap_or(0)
        };
        if n.size < needed(g) || g.size < needed(n) {
            out.push(format!(
                "{stage}: uniform block size is {} bytes in naga's SPIR-V but {} in glslang's",
                n.size, g.size
            ));
        }
    }
    for key in gb.keys() {
        if !nb.contains_key(key) {
            out.push(format!(
                "{stage}: uniform block at set {} binding {} is in glslang's SPIR-V only",
                key.0, key.1
            ));
        }
    }

    let resources = |r: &StageReflection| -> Vec<(u32, u32, ResourceKind, Option<String>)> {
        r.resources
            .iter()
            .map(|x| (x.set, x.binding, x.kind, x.name.clone()))
            .collect()
    };
    if resources(naga) != resources(glslang) {
        out.push(format!(
            "{stage}: texture/sampler bindings differ: naga {:?}, glslang {:?}",
            resources(naga),
            resources(glslang)
        ));
    }
    out
}

fn compare_varyings(
    stage: &str,
    what: &str,
    naga: &[ReflectedVarying],
    glslang: &[ReflectedVarying],
    out: &mut Vec<String>,
) {
    for n in naga {
        match glslang.iter().find(|g| g.location == n.location) {
            None => out.push(format!(
                "{stage}: {what} `{}` at location {} is in naga's SPIR-V only",
                show(&n.name),
                n.location
            )),
            Some(g) if g.ty != n.ty => out.push(format!(
                "{stage}: {what} at location {} is {} in naga's SPIR-V but {} in glslang's",
                n.location,
                show_ty(n.ty),
                show_ty(g.ty)
            )),
            Some(_) => {}
        }
    }
    for g in glslang {
        if !naga.iter().any(|n| n.location == g.location) {
            out.push(format!(
                "{stage}: {what} `{}` at location {} is in glslang's SPIR-V only",
                show(&g.name),
                g.location
            ));
        }
    }
}

/// What the adapter promised for one stage, in the terms reflection can check.
#[derive(Debug, Clone, Default)]
pub struct DeclaredStage {
    /// (name, location, type) of each input the stage declares.
    pub inputs: Vec<(String, u32, GlslType)>,
    pub outputs: Vec<(String, u32, GlslType)>,
    /// (name, block carrier type or element type, array length) of each
    /// member of the set 0 binding 0 block.
    pub uniforms: Vec<(String, GlslType, Option<u32>)>,
}

/// Where the kept SPIR-V does not have what the adapter declared. A location the
/// SPIR-V lacks is fine (a compiler may drop an unused input); a location with
/// another type, or a block member at another type, is not.
pub fn check_declared(declared: &DeclaredStage, reflected: &StageReflection) -> Vec<String> {
    let mut out = Vec::new();
    let check = |what: &str,
                 decl: &[(String, u32, GlslType)],
                 refl: &[ReflectedVarying],
                 out: &mut Vec<String>| {
        for (name, location, ty) in decl {
            if let Some(r) = refl.iter().find(|r| r.location == *location) {
                // A type outside GlslType (an array, a struct, a matrix input) is
                // not compared: the adapter declared it as written.
                if r.ty.is_some_and(|t| t != *ty) {
                    out.push(format!(
                        "{what} `{name}` was declared {} at location {location} but the SPIR-V has {} there",
                        ty.name(),
                        show_ty(r.ty)
                    ));
                }
            }
        }
    };
    check("input", &declared.inputs, &reflected.inputs, &mut out);
    check("output", &declared.outputs, &reflected.outputs, &mut out);
    if !declared.uniforms.is_empty() {
        match reflected.blocks.iter().find(|b| {
            b.set == crate::interface::UNIFORM_SET && b.binding == crate::interface::UNIFORM_BINDING
        }) {
            None => out.push("the SPIR-V has no uniform block at set 0, binding 0".to_string()),
            Some(block) => {
                for (name, ty, array) in &declared.uniforms {
                    match block
                        .members
                        .iter()
                        .find(|m| m.name.as_deref() == Some(name))
                    {
                        None => {
                            out.push(format!("uniform `{name}` is missing from the SPIR-V block"))
                        }
                        Some(m) if m.array.map(|a| a.0) != *array => out.push(format!(
                            "uniform `{name}` was declared with {} elements but the SPIR-V block has {}",
                            array.unwrap_or(1),
                            m.array.map_or(1, |a| a.0)
                        )),
                        Some(m) if m.ty != Some(*ty) => out.push(format!(
                            "uniform `{name}` was declared {} but the SPIR-V block has {}",
                            ty.name(),
                            show_ty(m.ty)
                        )),
                        Some(_) => {}
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
