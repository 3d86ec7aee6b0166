//! Shared by the rendering tests: SPIR-V built with glslangValidator from the
//! Vulkan GLSL test shaders in tests/shaders, their hand-written interfaces,
//! small meshes and a renderer with validation on.
#![allow(dead_code)]

use glam::DMat4;
use shadelab::camera::OrbitCamera;
use shadelab::compiler::{
    CompiledPair, CompilerKind, FragmentOutput, InputBinding, PairInterface, Stage, TextureBinding,
    UniformBlock, UniformMember, UniformSource,
};
use shadelab::interface::GlslType;
use shadelab::model::{Mesh, Vertex};
use shadelab::render::{RenderOutput, RenderSettings, Renderer, RendererOptions};
use std::path::Path;
use std::process::Command;

/// The pair names of a shader folder, from its `vsNAME.txt` files, sorted.
pub fn pair_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            Some(name.strip_prefix("vs")?.strip_suffix(".txt")?.to_string())
        })
        .collect();
    names.sort();
    names
}

/// Compiles tests/shaders/NAME with glslangValidator into SPIR-V words.
pub fn spirv(name: &str) -> Vec<u32> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/shaders")
        .join(name);
    let out = tempfile::NamedTempFile::new().unwrap();
    let status = Command::new("glslangValidator")
        .arg("-V")
        .arg(&src)
        .arg("-o")
        .arg(out.path())
        .output()
        .expect("glslangValidator (Debian glslang-tools) runs");
    assert!(
        status.status.success(),
        "{}: {}",
        src.display(),
        String::from_utf8_lossy(&status.stdout)
    );
    let bytes = std::fs::read(out.path()).unwrap();
    bytemuck::pod_collect_to_vec(&bytes)
}

fn input(name: &str, location: u32, ty: GlslType) -> InputBinding {
    InputBinding {
        name: name.into(),
        location,
        ty,
    }
}

fn member(name: &str, ty: GlslType, offset: u32, default: Option<Vec<f64>>) -> UniformMember {
    let source = if shadelab::interface::framework_uniform(name).is_some() {
        UniformSource::Framework
    } else {
        UniformSource::User
    };
    UniformMember {
        name: name.into(),
        ty,
        offset,
        source,
        default,
    }
}

fn interface(
    inputs: Vec<InputBinding>,
    block: UniformBlock,
    textures: Vec<TextureBinding>,
    output: GlslType,
) -> PairInterface {
    PairInterface {
        vertex_inputs: inputs,
        varyings: vec![],
        uniform_block: Some(block),
        textures,
        fragment_output: FragmentOutput {
            name: "frag_color".into(),
            ty: output,
        },
        compiler: CompilerKind::Glslang,
        fallback_reason: None,
    }
}

/// lit.vert + lit.frag: world-space diffuse, user parameters `ambient`, `tint`.
pub fn lit_pair() -> CompiledPair {
    CompiledPair {
        name: "lit".into(),
        vertex_spv: spirv("lit.vert"),
        fragment_spv: spirv("lit.frag"),
        interface: interface(
            vec![
                input("position", 0, GlslType::Vec3),
                input("normal", 1, GlslType::Vec3),
            ],
            UniformBlock {
                set: 0,
                binding: 0,
                size: 160,
                members: vec![
                    member("ModelViewProjection", GlslType::Mat4, 0, None),
                    member("Model", GlslType::Mat4, 64, None),
                    member("light_position", GlslType::Vec3, 128, None),
                    member("ambient", GlslType::Float, 140, Some(vec![0.1])),
                    member("tint", GlslType::Vec3, 144, Some(vec![1.0, 1.0, 1.0])),
                ],
            },
            vec![],
            GlslType::Vec4,
        ),
    }
}

fn flat_interface() -> PairInterface {
    interface(
        vec![
            input("position", 0, GlslType::Vec3),
            input("color", 2, GlslType::Vec3),
        ],
        UniformBlock {
            set: 0,
            binding: 0,
            size: 64,
            members: vec![member("ModelViewProjection", GlslType::Mat4, 0, None)],
        },
        vec![],
        GlslType::Vec3,
    )
}

/// flat.vert + flat.frag: vertex colours, vec3 output.
pub fn flat_pair() -> CompiledPair {
    CompiledPair {
        name: "flat".into(),
        vertex_spv: spirv("flat.vert"),
        fragment_spv: spirv("flat.frag"),
        interface: flat_interface(),
    }
}

/// flat.vert + endless.frag: a fragment shader that never finishes.
pub fn endless_pair() -> CompiledPair {
    CompiledPair {
        name: "endless".into(),
        vertex_spv: spirv("flat.vert"),
        fragment_spv: spirv("endless.frag"),
        interface: flat_interface(),
    }
}

/// flat.vert + facing.frag: green front faces, red back faces.
pub fn facing_pair() -> CompiledPair {
    CompiledPair {
        name: "facing".into(),
        vertex_spv: spirv("flat.vert"),
        fragment_spv: spirv("facing.frag"),
        interface: flat_interface(),
    }
}

/// normalmap.vert + normalmap.frag: shows texNormalMap at the texture coordinate.
pub fn normal_map_pair() -> CompiledPair {
    CompiledPair {
        name: "normalmap".into(),
        vertex_spv: spirv("normalmap.vert"),
        fragment_spv: spirv("normalmap.frag"),
        interface: interface(
            vec![
                input("position", 0, GlslType::Vec3),
                input("texcoord", 4, GlslType::Vec2),
            ],
            UniformBlock {
                set: 0,
                binding: 0,
                size: 64,
                members: vec![member("ModelViewProjection", GlslType::Mat4, 0, None)],
            },
            vec![TextureBinding {
                name: "texNormalMap".into(),
                set: 0,
                texture_binding: 1,
                sampler_binding: 2,
                kind: "sampler2D".into(),
                stages: vec![Stage::Fragment],
            }],
            GlslType::Vec4,
        ),
    }
}

fn vertex(position: [f32; 3], normal: [f32; 3], color: [f32; 3], uv: [f32; 2]) -> Vertex {
    Vertex {
        position,
        normal,
        color,
        in_parameter: [0.0; 2],
        texcoord: uv,
    }
}

/// An axis-aligned quad in the plane z = `z`, counter-clockwise seen from +Z.
pub fn push_quad(mesh: &mut Mesh, lo: [f32; 2], hi: [f32; 2], z: f32, color: [f32; 3]) {
    let base = mesh.vertices.len() as u32;
    let n = [0.0, 0.0, 1.0];
    for (x, y, u, v) in [
        (lo[0], lo[1], 0.0, 1.0),
        (hi[0], lo[1], 1.0, 1.0),
        (hi[0], hi[1], 1.0, 0.0),
        (lo[0], hi[1], 0.0, 0.0),
    ] {
        mesh.vertices.push(vertex([x, y, z], n, color, [u, v]));
    }
    mesh.indices
        .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
}

pub fn empty_mesh(name: &str) -> Mesh {
    Mesh {
        name: name.into(),
        vertices: vec![],
        indices: vec![],
        model_matrix: DMat4::IDENTITY,
    }
}

/// A unit cube (side 1, centred), faces with outward normals and a colour each,
/// counter-clockwise seen from outside.
pub fn cube() -> Mesh {
    let mut mesh = empty_mesh("cube");
    // (normal, tangent u, tangent v) with u x v = normal.
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let base = mesh.vertices.len() as u32;
        for (su, sv) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
            let p = [
                n[0] * 0.5 + u[0] * su + v[0] * sv,
                n[1] * 0.5 + u[1] * su + v[1] * sv,
                n[2] * 0.5 + u[2] * su + v[2] * sv,
            ];
            let color = [n[0].abs(), n[1].abs(), n[2].abs()];
            mesh.vertices
                .push(vertex(p, n, color, [su + 0.5, sv + 0.5]));
        }
        mesh.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// A renderer with validation on and a pipeline cache in `cache_dir` (none: in
/// memory).
pub fn renderer(cache_dir: Option<&Path>) -> Renderer {
    Renderer::new(RendererOptions {
        validation: true,
        cache_dir: cache_dir.map(Path::to_path_buf),
        ..RendererOptions::default()
    })
    .expect("lavapipe and the validation layers are installed (tools/setup)")
}

/// Settings for a straight-on view from +Z.
pub fn front_view(size: u32) -> RenderSettings {
    RenderSettings {
        size: (size, size),
        camera: OrbitCamera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            distance: 3.0,
            ..OrbitCamera::default()
        },
        ..RenderSettings::default()
    }
}

/// Fails the test on any validation message.
pub fn assert_clean(r: &Renderer) {
    let messages = r.validation_messages();
    assert!(
        messages.is_empty(),
        "validation reported {} message(s):\n{}",
        messages.len(),
        messages.join("\n")
    );
}

/// Pixels whose RGB differs from `bg` by more than 1/255.
pub fn covered(out: &RenderOutput, bg: [f32; 3]) -> Vec<(u32, u32)> {
    let mut v = Vec::new();
    for y in 0..out.height {
        for x in 0..out.width {
            let p = out.pixel(x, y);
            if (0..3).any(|c| (p[c] - bg[c]).abs() > 1.0 / 255.0) {
                v.push((x, y));
            }
        }
    }
    v
}

pub fn luminance(p: [f32; 4]) -> f32 {
    (p[0] + p[1] + p[2]) / 3.0
}
