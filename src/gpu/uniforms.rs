//! Filling the std140 uniform block by member name.
//!
//! In: the reflected [`UniformBlock`] (names, types, offsets), the frame's inputs
//! and the user's parameter values. Out: the block's bytes, ready to upload, and a
//! line per member saying what was bound. Framework members take
//! [`FrameInputs::value`] (computed only for the members present); user members
//! take `--set` values, else the declared default, else zero. Matrices are written
//! column by column with each column padded to 16 bytes (a mat3 is three vec4
//! slots); bools travel as uint 0/1. Refuses: a `--set` name that is not a user
//! parameter of this pair (the message lists them) and a value of the wrong size.

use glam::DMat4;
use std::collections::BTreeMap;

use crate::compiler::{UniformBlock, UniformMember, UniformSource};
use crate::framework_values::FrameInputs;
use crate::interface::{framework_uniform, ScalarKind};

use super::GpuError;

/// The block's bytes and what went into them.
#[derive(Debug, Clone, PartialEq)]
pub struct FilledBlock {
    pub bytes: Vec<u8>,
    pub bound: Vec<String>,
}

/// How OpenGL clip-space depth reaches Vulkan's [0, w] range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthMapping {
    /// The pipeline uses VK_EXT_depth_clip_control's negativeOneToOne: the
    /// matrices are uploaded as OpenGL defines them.
    NegativeOneToOne,
    /// The device lacks depth_clip_control: Projection and the matrices built from
    /// it are premultiplied by z' = (z + w) / 2 before upload (never the
    /// student's code), so clipping and the depth test match OpenGL's.
    ProjectionFixup,
}

/// z' = 0.5 z + 0.5 w, column-major.
fn gl_to_vulkan_depth() -> DMat4 {
    DMat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, 0.0, //
        0.0, 0.0, 0.5, 0.0, //
        0.0, 0.0, 0.5, 1.0,
    ])
}

/// The value of a framework uniform as uploaded under `mapping`.
pub fn framework_value(frame: &FrameInputs, name: &str, mapping: DepthMapping) -> Option<Vec<f64>> {
    if mapping == DepthMapping::ProjectionFixup {
        let fix = gl_to_vulkan_depth();
        let m = |m: DMat4| Some(m.to_cols_array().to_vec());
        match name {
            "Projection" => return m(fix * frame.projection()),
            "ModelViewProjection" => return m(fix * frame.model_view_projection()),
            "ProjectionInverse" => return m((fix * frame.projection()).inverse()),
            "ModelViewProjectionInverse" => {
                return m((fix * frame.model_view_projection()).inverse())
            }
            _ => {}
        }
    }
    frame.value(name)
}

/// The user parameters of `block`, as `name (type, default ...)`, for messages.
pub fn describe_user_parameters(block: Option<&UniformBlock>) -> String {
    let params: Vec<String> = block
        .map(|b| {
            b.members
                .iter()
                .filter(|m| m.source == UniformSource::User)
                .map(|m| match &m.default {
                    Some(d) => format!("{} ({}, default {})", m.name, m.ty, join(d)),
                    None => format!("{} ({}, default 0)", m.name, m.ty),
                })
                .collect()
        })
        .unwrap_or_default();
    if params.is_empty() {
        "this shader pair has no user parameters".into()
    } else {
        format!("its user parameters are: {}", params.join(", "))
    }
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The block's user parameter called `name`, if it has one.
fn user_parameter<'a>(block: Option<&'a UniformBlock>, name: &str) -> Option<&'a UniformMember> {
    block?
        .members
        .iter()
        .find(|m| m.name == name && m.source == UniformSource::User)
}

/// Checks every `--set` name against the pair's user parameters.
pub fn check_parameters(
    block: Option<&UniformBlock>,
    params: &BTreeMap<String, Vec<f64>>,
) -> Result<(), GpuError> {
    for (name, value) in params {
        let Some(member) = user_parameter(block, name) else {
            let mut available = describe_user_parameters(block);
            if framework_uniform(name).is_some() {
                available = format!("{name} is a framework uniform, set by the scene; {available}");
            } else if let Some(close) = block.and_then(|b| closest_user_parameter(b, name)) {
                available = format!("did you mean '{close}'? {available}");
            }
            return Err(GpuError::UnknownParameter {
                name: name.clone(),
                available,
            });
        };
        check_arity(member, value)?;
    }
    Ok(())
}

fn closest_user_parameter<'a>(block: &'a UniformBlock, name: &str) -> Option<&'a str> {
    crate::suggest::closest(
        name,
        block
            .members
            .iter()
            .filter(|m| m.source == UniformSource::User)
            .map(|m| m.name.as_str()),
    )
}

/// `value` as the member takes it ([`crate::picture::parameter_value`]: a
/// scalar spreads over a vector).
fn fitted(member: &UniformMember, value: &[f64]) -> Option<Vec<f64>> {
    crate::picture::parameter_value(value, member.ty.components(), member.ty.columns() > 1)
}

fn check_arity(member: &UniformMember, value: &[f64]) -> Result<(), GpuError> {
    if fitted(member, value).is_none() {
        return Err(GpuError::ParameterArity {
            name: member.name.clone(),
            ty: member.ty.to_string(),
            expected: member.ty.components(),
            got: value.len(),
        });
    }
    Ok(())
}

/// The scene's parameters that the pair does not take (no user parameter of
/// that name, or one of another size), each as a sentence: they are skipped.
pub fn skipped_scene_parameters(
    block: Option<&UniformBlock>,
    scene: &BTreeMap<String, Vec<f64>>,
    given: &BTreeMap<String, Vec<f64>>,
) -> Vec<String> {
    scene
        .iter()
        .filter(|(name, _)| !given.contains_key(*name))
        .filter_map(|(name, value)| {
            match user_parameter(block, name) {
                None => Some(format!(
                    "the scene's parameter `{name}` is skipped: the pair declares no such user parameter"
                )),
                Some(m) if fitted(m, value).is_none() => Some(format!(
                    "the scene's parameter `{name}` is skipped: the pair declares it as {}, the scene gives {} value(s)",
                    m.ty,
                    value.len()
                )),
                Some(_) => None,
            }
        })
        .collect()
}

/// Fills `block` for one frame: a user parameter takes its value from
/// `params` (checked: each must exist), else from `scene` where the size
/// matches, else its default.
pub fn fill_block(
    block: &UniformBlock,
    frame: &FrameInputs,
    params: &BTreeMap<String, Vec<f64>>,
    scene: &BTreeMap<String, Vec<f64>>,
    mapping: DepthMapping,
) -> Result<FilledBlock, GpuError> {
    check_parameters(Some(block), params)?;
    let mut bytes = vec![0u8; block.size as usize];
    let mut bound = Vec::with_capacity(block.members.len());
    for member in &block.members {
        let (value, origin) = match member.source {
            UniformSource::Framework => (
                framework_value(frame, &member.name, mapping).ok_or_else(|| {
                    GpuError::UnknownParameter {
                        name: member.name.clone(),
                        available: "the block marks it as a framework uniform but the \
                                    framework does not know it"
                            .into(),
                    }
                })?,
                "framework",
            ),
            UniformSource::User => {
                let given = params.get(&member.name).and_then(|v| fitted(member, v));
                let from_scene = scene.get(&member.name).and_then(|v| fitted(member, v));
                match (given, from_scene, &member.default) {
                    (Some(v), _, _) => (v, "given"),
                    (None, Some(v), _) => (v, "scene"),
                    (None, None, Some(d)) => (d.clone(), "default"),
                    (None, None, None) => (vec![0.0; member.ty.components()], "no default: zero"),
                }
            }
        };
        check_arity(member, &value)?;
        write_member(&mut bytes, member, &value, block.size)?;
        let shown = if member.ty.components() <= 4 {
            format!(" = {}", join(&value))
        } else {
            String::new()
        };
        bound.push(format!(
            "uniform {} {}{} ({origin}) at offset {}",
            member.ty, member.name, shown, member.offset
        ));
    }
    Ok(FilledBlock { bytes, bound })
}

/// Writes one member at its offset: scalars packed, matrix columns at 16-byte
/// strides.
fn write_member(
    bytes: &mut [u8],
    member: &UniformMember,
    value: &[f64],
    size: u32,
) -> Result<(), GpuError> {
    let ty = member.ty;
    let columns = ty.columns();
    let rows = ty.components() / columns;
    let (member_size, _) = ty.std140_size_align();
    if member.offset as u64 + member_size as u64 > size as u64 {
        return Err(GpuError::BlockLayout {
            name: member.name.clone(),
            ty: ty.to_string(),
            offset: member.offset,
            size,
        });
    }
    let stride = if columns > 1 { 16 } else { 4 * rows };
    for c in 0..columns {
        for r in 0..rows {
            let at = member.offset as usize + c * stride + r * 4;
            let x = value[c * rows + r];
            let word: [u8; 4] = match ty.scalar_kind() {
                ScalarKind::Float => (x as f32).to_le_bytes(),
                ScalarKind::Int => (x as i32).to_le_bytes(),
                ScalarKind::UInt => (x as u32).to_le_bytes(),
                ScalarKind::Bool => u32::from(x != 0.0).to_le_bytes(),
            };
            bytes[at..at + 4].copy_from_slice(&word);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Light, OrbitCamera};
    use crate::interface::GlslType;
    use glam::{DVec3, DVec4};

    fn member(name: &str, ty: GlslType, offset: u32, source: UniformSource) -> UniformMember {
        UniformMember {
            name: name.into(),
            ty,
            offset,
            source,
            default: None,
        }
    }

    fn block() -> UniformBlock {
        let mut shininess = member("shininess", GlslType::Float, 112, UniformSource::User);
        shininess.default = Some(vec![32.0]);
        UniformBlock {
            set: 0,
            binding: 0,
            size: 144,
            members: vec![
                member(
                    "ModelViewProjection",
                    GlslType::Mat4,
                    0,
                    UniformSource::Framework,
                ),
                member("NormalMatrix", GlslType::Mat3, 64, UniformSource::Framework),
                shininess,
                member("use_texture", GlslType::Bool, 116, UniformSource::User),
                member("tint", GlslType::Vec3, 128, UniformSource::User),
            ],
        }
    }

    fn frame() -> FrameInputs {
        FrameInputs {
            model: DMat4::from_scale(DVec3::new(1.0, 2.0, 0.5)),
            camera: OrbitCamera::default(),
            light: Light::default(),
            viewport: (400, 300),
            time: 0.0,
        }
    }

    fn f32_at(bytes: &[u8], at: usize) -> f32 {
        f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
    }

    fn u32_at(bytes: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
    }

    /// `block()` filled from `frame()` with these parameters and scene values.
    fn fill(
        params: &BTreeMap<String, Vec<f64>>,
        scene: &BTreeMap<String, Vec<f64>>,
    ) -> Result<FilledBlock, GpuError> {
        fill_block(
            &block(),
            &frame(),
            params,
            scene,
            DepthMapping::NegativeOneToOne,
        )
    }

    #[test]
    fn mat3_columns_are_padded_to_vec4() {
        let f = frame();
        let filled = fill_block(
            &block(),
            &f,
            &BTreeMap::new(),
            &BTreeMap::new(),
            DepthMapping::NegativeOneToOne,
        )
        .unwrap();
        let n = f.normal_matrix().to_cols_array();
        for c in 0..3 {
            for r in 0..3 {
                let got = f32_at(&filled.bytes, 64 + c * 16 + r * 4);
                assert_eq!(got, n[c * 3 + r] as f32, "column {c} row {r}");
            }
            // The padding word of each column stays zero.
            assert_eq!(u32_at(&filled.bytes, 64 + c * 16 + 12), 0);
        }
    }

    #[test]
    fn defaults_overrides_and_bools_are_written_where_reflected() {
        let mut params = BTreeMap::new();
        params.insert("tint".to_string(), vec![0.25, 0.5, 0.75]);
        params.insert("use_texture".to_string(), vec![1.0]);
        let filled = fill(&params, &BTreeMap::new()).unwrap();
        assert_eq!(f32_at(&filled.bytes, 112), 32.0);
        assert_eq!(u32_at(&filled.bytes, 116), 1);
        assert_eq!(f32_at(&filled.bytes, 128), 0.25);
        assert_eq!(f32_at(&filled.bytes, 136), 0.75);
        assert_eq!(filled.bound.len(), 5);
        assert!(filled
            .bound
            .iter()
            .any(|b| b.contains("shininess = 32 (default)")));
        assert!(filled
            .bound
            .iter()
            .any(|b| b.contains("tint") && b.contains("(given)")));
    }

    #[test]
    fn unknown_set_name_lists_the_user_parameters_and_suggests() {
        let mut params = BTreeMap::new();
        params.insert("shinines".to_string(), vec![8.0]);
        let err = fill(&params, &BTreeMap::new()).unwrap_err().to_string();
        assert!(err.contains("no user parameter `shinines`"), "{err}");
        assert!(err.contains("did you mean 'shininess'"), "{err}");
        assert!(err.contains("tint (vec3, default 0)"), "{err}");
        assert!(err.contains("shininess (float, default 32)"), "{err}");

        let mut params = BTreeMap::new();
        params.insert("Model".to_string(), vec![1.0]);
        let err = check_parameters(Some(&block()), &params)
            .unwrap_err()
            .to_string();
        assert!(err.contains("framework uniform"), "{err}");

        let err = check_parameters(None, &params).unwrap_err().to_string();
        assert!(err.contains("no user parameters"), "{err}");
    }

    #[test]
    fn wrong_number_of_values_is_an_error_and_one_spreads() {
        let mut params = BTreeMap::new();
        params.insert("tint".to_string(), vec![1.0, 2.0]);
        let err = check_parameters(Some(&block()), &params).unwrap_err();
        assert!(matches!(
            err,
            GpuError::ParameterArity {
                expected: 3,
                got: 2,
                ..
            }
        ));
        // One value is every component's, as GLSL's vec3(x), for every
        // command: the reference takes it the same way.
        params.insert("tint".to_string(), vec![0.5]);
        assert!(check_parameters(Some(&block()), &params).is_ok());
    }

    #[test]
    fn a_member_past_the_end_of_the_block_is_refused() {
        let mut b = block();
        b.size = 100;
        let err = fill_block(
            &b,
            &frame(),
            &BTreeMap::new(),
            &BTreeMap::new(),
            DepthMapping::NegativeOneToOne,
        )
        .unwrap_err();
        assert!(matches!(err, GpuError::BlockLayout { .. }), "{err}");
    }

    #[test]
    fn projection_fixup_maps_gl_depth_range_to_vulkan() {
        let f = frame();
        let (near, far) = f.camera.clip_planes();
        let p = DMat4::from_cols_slice(
            &framework_value(&f, "Projection", DepthMapping::ProjectionFixup).unwrap(),
        );
        for (z, expect) in [(-near, 0.0), (-far, 1.0)] {
            let clip = p * DVec4::new(0.0, 0.0, z, 1.0);
            assert!((clip.z / clip.w - expect).abs() < 1e-9, "z {z}");
        }
        let gl = DMat4::from_cols_slice(
            &framework_value(&f, "Projection", DepthMapping::NegativeOneToOne).unwrap(),
        );
        let clip = gl * DVec4::new(0.0, 0.0, -near, 1.0);
        assert!((clip.z / clip.w + 1.0).abs() < 1e-9);
        // Matrices without the projection are not touched.
        assert_eq!(
            framework_value(&f, "ModelView", DepthMapping::ProjectionFixup),
            f.value("ModelView")
        );
    }

    #[test]
    fn scene_parameters_apply_where_declared_and_are_skipped_otherwise() {
        let scene: BTreeMap<String, Vec<f64>> = [
            ("shininess".to_string(), vec![8.0]),
            ("ct_terms".to_string(), vec![1.0]),
            ("tint".to_string(), vec![0.5, 0.5]),
        ]
        .into();
        let given: BTreeMap<String, Vec<f64>> = [("ct_terms".to_string(), vec![1.0])].into();
        let skipped = skipped_scene_parameters(Some(&block()), &scene, &BTreeMap::new());
        assert_eq!(skipped.len(), 2, "{skipped:?}");
        assert!(skipped[0].contains("`ct_terms`") && skipped[0].contains("no such"));
        assert!(skipped[1].contains("`tint`") && skipped[1].contains("vec3"));
        // A parameter given on purpose is never skipped quietly: it is checked.
        assert_eq!(
            skipped_scene_parameters(Some(&block()), &scene, &given).len(),
            1
        );
        // One value for a vector is every component's, not a skip.
        let spread: BTreeMap<String, Vec<f64>> = [("tint".to_string(), vec![0.5])].into();
        assert!(skipped_scene_parameters(Some(&block()), &spread, &BTreeMap::new()).is_empty());
        assert!(fill(&given, &scene).is_err());
        let filled = fill(&BTreeMap::new(), &scene).unwrap();
        assert_eq!(f32_at(&filled.bytes, 112), 8.0);
    }
}
