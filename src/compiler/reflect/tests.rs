//! Reflection of both compilers' SPIR-V, and its checks against the adapter's
//! promises.

use super::*;
use crate::compiler::naga_path::compile_stage;

pub(crate) const FRAG: &str = "#version 450
layout(std140, set = 0, binding = 0) uniform ShadelabUniforms {
    mat4 ModelViewProjection;
    vec3 light_position;
    float shininess;
    mat3 NormalMatrix;
    uint use_texture;
};
layout(set = 0, binding = 1) uniform texture2D tex;
layout(set = 0, binding = 2) uniform sampler tex_sampler;
layout(location = 0) in vec3 normal_cam;
layout(location = 1) flat in vec2 uv;
layout(location = 0) out vec4 frag_color;
void main() {
    vec3 c = texture(sampler2D(tex, tex_sampler), uv).rgb;
    if (use_texture == 0u) { c = vec3(1.0); }
    frag_color = vec4(c * dot(NormalMatrix * normal_cam, light_position) * shininess, 1.0)
        + ModelViewProjection[0];
}
";

fn expect_std140(r: &StageReflection) {
    let block = &r.blocks[0];
    assert_eq!((block.set, block.binding), (0, 0));
    let offsets: Vec<(Option<&str>, u32)> = block
        .members
        .iter()
        .map(|m| (m.name.as_deref(), m.offset))
        .collect();
    // mat4 @0 (64), vec3 @64, float packed after it @76, mat3 @80 (3 x 16),
    // uint @128: the std140 rules.
    assert_eq!(
        offsets,
        vec![
            (Some("ModelViewProjection"), 0),
            (Some("light_position"), 64),
            (Some("shininess"), 76),
            (Some("NormalMatrix"), 80),
            (Some("use_texture"), 128),
        ]
    );
    assert_eq!(block.members[3].ty, Some(GlslType::Mat3));
    assert_eq!(block.members[4].ty, Some(GlslType::UInt));
    let res: Vec<(u32, ResourceKind)> = r.resources.iter().map(|x| (x.binding, x.kind)).collect();
    assert_eq!(
        res,
        vec![(1, ResourceKind::Texture), (2, ResourceKind::Sampler)]
    );
    assert_eq!(r.inputs.len(), 2);
    assert_eq!(r.inputs[0].ty, Some(GlslType::Vec3));
    assert_eq!(r.inputs[1].location, 1);
    assert_eq!(r.inputs[1].interpolation.as_deref(), Some("flat"));
    assert_eq!(r.outputs.len(), 1);
    assert_eq!(r.outputs[0].ty, Some(GlslType::Vec4));
}

/// `FRAG` compiled by naga, reflected.
fn naga_fragment() -> StageReflection {
    reflect(
        &compile_stage(FRAG, Stage::Fragment).unwrap(),
        Stage::Fragment,
    )
    .unwrap()
}

#[test]
fn naga_spirv_reflects_std140_offsets_bindings_and_locations() {
    expect_std140(&naga_fragment());
}

#[test]
fn glslang_spirv_reflects_the_same() {
    let out = match crate::compiler::glslang::compile_adapted(&[(Stage::Fragment, FRAG)]) {
        Ok(out) => out,
        Err(e) => {
            eprintln!("note: glslang unavailable ({e}), test skipped");
            return;
        }
    };
    let g = reflect(out.fragment.as_ref().unwrap(), Stage::Fragment).unwrap();
    expect_std140(&g);
    let n = naga_fragment();
    assert_eq!(compare(&n, &g), Vec::<String>::new());
}

#[test]
fn compare_names_each_disagreement() {
    let n = naga_fragment();
    let mut g = n.clone();
    g.blocks[0].members[2].offset = 80;
    g.inputs.remove(1);
    g.resources[1].binding = 5;
    let d = compare(&n, &g);
    assert_eq!(d.len(), 3, "{d:?}");
    assert!(
        d[0].contains("`uv` at location 1 is in naga's SPIR-V only"),
        "{}",
        d[0]
    );
    assert!(
        d[1].contains("`shininess` is float at offset 76 in naga's SPIR-V but float at offset 80"),
        "{}",
        d[1]
    );
    assert!(d[2].contains("bindings differ"), "{}", d[2]);
}

#[test]
fn declared_types_are_checked_against_the_spirv() {
    let r = naga_fragment();
    let good = DeclaredStage {
        inputs: vec![("normal_cam".into(), 0, GlslType::Vec3)],
        outputs: vec![("frag_color".into(), 0, GlslType::Vec4)],
        uniforms: vec![("shininess".into(), GlslType::Float, None)],
    };
    assert!(check_declared(&good, &r).is_empty());
    let bad = DeclaredStage {
        inputs: vec![("normal_cam".into(), 0, GlslType::Vec2)],
        outputs: vec![],
        uniforms: vec![("gloss".into(), GlslType::Float, None)],
    };
    let d = check_declared(&bad, &r);
    assert_eq!(d.len(), 2, "{d:?}");
}

#[test]
fn garbage_is_an_error_not_a_panic() {
    assert!(reflect(&[1, 2, 3], Stage::Vertex).is_err());
    assert!(reflect(&[], Stage::Vertex).is_err());
}
