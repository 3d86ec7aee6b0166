//! Writes a VkRunner `.shader_test` that draws what `shadelab render NAME MODEL
//! --size WxH` draws: the pair's SPIR-V as shadelab compiled it (`[vertex
//! shader binary]`), the model as `[vertex data]` and `[indices]` (so VkRunner
//! too reads the geometry), the framework uniforms shadelab fills (with the
//! depth fix-up, as VkRunner's pipeline has no depth_clip_control), the depth
//! test, the background, and an RGBA32F framebuffer as shadelab's. VkRunner is
//! the peer `tools/bench-render` times shadelab against (docs/runner.md).
//!
//! Usage: `cargo run --release --example vkrunner_scene -- SHADER_DIR NAME
//! MODEL WxH OUT.shader_test`; `... -- ppm-to-png IN.ppm OUT.png` turns the
//! picture VkRunner writes (`vkrunner -i`) into a PNG `shadelab compare` reads.

use shadelab::compiler::discover::find_pair;
use shadelab::compiler::{compile_pair, CompileOptions};
use shadelab::framework_values::FrameInputs;
use shadelab::gpu::uniforms::{fill_block, DepthMapping};
use shadelab::interface::VERTEX_INPUTS;
use shadelab::model::{Mesh, ModelOptions};
use shadelab::picture::RenderSettings;
use std::fmt::Write as _;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [mode, ppm, png] = args.as_slice() {
        if mode == "ppm-to-png" {
            return ppm_to_png(Path::new(ppm), Path::new(png));
        }
    }
    let [dir, name, model, size, out] = args.as_slice() else {
        return Err("usage: vkrunner_scene SHADER_DIR NAME MODEL WxH OUT.shader_test".into());
    };
    let (w, h) = size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .ok_or("size is WxH")?;
    let sources = find_pair(Path::new(dir), name)?;
    let compiled = compile_pair(&sources, &CompileOptions::standard())?;
    let pair = compiled.pair;
    let mesh = shadelab::model::load(model, &ModelOptions::default())?;
    let settings = RenderSettings {
        size: (w, h),
        ..RenderSettings::default()
    };

    let mut t = String::new();
    writeln!(
        t,
        "# {} on {} at {w}x{h}, as `shadelab render` draws it",
        pair.name, mesh.name
    )?;
    writeln!(
        t,
        "[require]\nfbsize {w} {h}\nframebuffer R32G32B32A32_SFLOAT\ndepthstencil D32_SFLOAT\n"
    )?;
    for (stage, words) in [
        ("vertex", &pair.vertex_spv),
        ("fragment", &pair.fragment_spv),
    ] {
        writeln!(t, "[{stage} shader binary]")?;
        for line in words.chunks(8) {
            let hex: Vec<String> = line.iter().map(|w| format!("{w:x}")).collect();
            writeln!(t, "{}", hex.join(" "))?;
        }
        writeln!(t)?;
    }
    vertex_data(&mut t, &pair.interface.vertex_inputs, &mesh)?;
    writeln!(t, "[test]")?;
    let [r, g, b] = settings.background;
    writeln!(t, "clear color {r} {g} {b} 1\nclear depth 1\nclear")?;
    if let Some(block) = &pair.interface.uniform_block {
        let frame = FrameInputs::still(mesh.model_matrix, settings.camera, settings.light, (w, h));
        let filled = fill_block(
            block,
            &frame,
            &settings.params,
            &settings.scene_params,
            DepthMapping::ProjectionFixup,
        )?;
        let mut bytes = filled.bytes;
        // shadelab draws with GL's y up (a viewport of negative height);
        // VkRunner's viewport is Vulkan's, y down: the matrices that make
        // clip coordinates get their y row negated instead (culling is off,
        // so the flipped winding changes nothing).
        for member in &block.members {
            if matches!(member.name.as_str(), "ModelViewProjection" | "Projection") {
                for column in 0..4 {
                    let at = member.offset as usize + column * 16 + 4;
                    let y = f32::from_le_bytes(bytes[at..at + 4].try_into()?);
                    bytes[at..at + 4].copy_from_slice(&(-y).to_le_bytes());
                }
            }
        }
        let words: Vec<String> = bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]).to_string())
            .collect();
        // As uvec4s (a list of scalars is an std140 array, 16 bytes a
        // value), padded to whole vectors.
        let mut words = words;
        while words.len() % 4 != 0 {
            words.push("0".into());
        }
        writeln!(
            t,
            "ubo {} subdata uvec4 0 {}",
            block.binding,
            words.join(" ")
        )?;
    }
    writeln!(
        t,
        "depthTestEnable true\ndepthWriteEnable true\ndepthCompareOp VK_COMPARE_OP_LESS\n\
         cullMode VK_CULL_MODE_NONE\nfrontFace VK_FRONT_FACE_COUNTER_CLOCKWISE"
    )?;
    writeln!(
        t,
        "draw arrays indexed TRIANGLE_LIST 0 {}",
        mesh.indices.len()
    )?;
    std::fs::write(out, t)?;
    Ok(())
}

/// The attributes the vertex shader reads, interleaved as shadelab's vertex
/// buffer has them, and the index list.
fn vertex_data(
    t: &mut String,
    inputs: &[shadelab::compiler::InputBinding],
    mesh: &Mesh,
) -> std::fmt::Result {
    writeln!(t, "[vertex data]")?;
    // Each attribute in the format shadelab's vertex buffer gives it (the
    // shader's type may be wider: a vec4 position gets w = 1 from Vulkan).
    let field = |v: &shadelab::model::Vertex, location: u32| -> Vec<f32> {
        let name = VERTEX_INPUTS
            .iter()
            .find(|i| i.location == location)
            .map(|i| i.name);
        match name {
            Some("position") => v.position.to_vec(),
            Some("normal") => v.normal.to_vec(),
            Some("color") => v.color.to_vec(),
            Some("in_parameter") => v.in_parameter.to_vec(),
            _ => v.texcoord.to_vec(),
        }
    };
    let formats = [
        "R32_SFLOAT",
        "R32G32_SFLOAT",
        "R32G32B32_SFLOAT",
        "R32G32B32A32_SFLOAT",
    ];
    let Some(first) = mesh.vertices.first() else {
        return Ok(());
    };
    let header: Vec<String> = inputs
        .iter()
        .map(|i| {
            format!(
                "{}/{}",
                i.location,
                formats[field(first, i.location).len() - 1]
            )
        })
        .collect();
    writeln!(t, "{}", header.join(" "))?;
    for v in &mesh.vertices {
        let row: Vec<String> = inputs
            .iter()
            .flat_map(|i| field(v, i.location))
            .map(|x| x.to_string())
            .collect();
        writeln!(t, "{}", row.join(" "))?;
    }
    writeln!(t, "\n[indices]")?;
    for tri in mesh.indices.chunks(3) {
        let s: Vec<String> = tri.iter().map(u32::to_string).collect();
        writeln!(t, "{}", s.join(" "))?;
    }
    writeln!(t)
}

/// A binary PPM (P6, 8 bits) as an RGB PNG.
fn ppm_to_png(ppm: &Path, png: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let bytes = std::fs::read(ppm)?;
    // The header: P6, width, height, maximum, each ended by whitespace.
    let mut fields = Vec::new();
    let mut at = 0;
    while fields.len() < 4 {
        while bytes.get(at).is_some_and(u8::is_ascii_whitespace) {
            at += 1;
        }
        let start = at;
        while bytes.get(at).is_some_and(|b| !b.is_ascii_whitespace()) {
            at += 1;
        }
        fields.push(std::str::from_utf8(&bytes[start..at])?.to_string());
    }
    let (w, h): (u32, u32) = (fields[1].parse()?, fields[2].parse()?);
    if fields[0] != "P6" || fields[3] != "255" {
        return Err(format!("{}: not an 8-bit binary PPM", ppm.display()).into());
    }
    let pixels = bytes
        .get(at + 1..at + 1 + (w * h * 3) as usize)
        .ok_or("the PPM is shorter than its header says")?;
    let picture = image::RgbImage::from_raw(w, h, pixels.to_vec()).ok_or("bad size")?;
    picture.save(png)?;
    Ok(())
}
