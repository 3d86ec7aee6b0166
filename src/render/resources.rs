//! What one pair on one mesh is drawn with: the vertex, index and uniform
//! buffers, the sampled textures and the descriptor set, the recorded draw,
//! and the checks the GPU would not make (indices past the vertices).

use super::*;

/// The buffers, textures and descriptor set one pair on one mesh draws with.
pub(super) struct DrawResources {
    pub(super) vertices: Option<Buffer>,
    pub(super) indices: Buffer,
    pub(super) index_count: u32,
    /// Host-visible, rewritten before each submission.
    pub(super) uniforms: Option<Buffer>,
    // Kept alive for the descriptor set that points at them.
    pub(super) _textures: Vec<SampledTexture>,
    pub(super) set: Option<DescriptorSet>,
    /// What was bound, one line each.
    pub(super) bound: Vec<String>,
}

impl DrawResources {
    /// Uploads the attributes the pair reads and the textures it samples (the
    /// texture copies are recorded into `cmd`) and writes the descriptor set.
    pub(super) fn new(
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
        let views: Vec<_> = textures.iter().map(|t| (t.image.view, t.sampler)).collect();
        let set = DescriptorSet::new(device, pipeline, interface, uniforms.as_ref(), &views)?;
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
    pub(super) fn write_uniforms(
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
        let filled = fill_block(
            block,
            &frame,
            &settings.params,
            &settings.scene_params,
            mapping,
        )?;
        buffer.mapped_mut()[..filled.bytes.len()].copy_from_slice(&filled.bytes);
        Ok(filled.bound)
    }
}

/// Records the clear, the draw (between the timestamps, when given) and the
/// move of the picture to TRANSFER_SRC_OPTIMAL.
pub(super) fn record_draw(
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
    let vertices: Vec<vk::Buffer> = res.vertices.iter().map(|v| v.raw).collect();
    // SAFETY: `cmd` is recording inside dynamic rendering on a target whose
    // formats and samples match the pipeline; every bound buffer and set is
    // alive until the caller's fence, and the index count matches the buffer.
    unsafe {
        let set = res.set.as_ref().map(|s| s.raw);
        // GL's window conventions: framebuffer row r is window row y = r
        // (gl_FragCoord from the lower left, dFdy's sign); the picture is
        // read back bottom row first and turned upright (`read_pixels`).
        pipeline.record_bind(device, cmd, extent, false, &vertices, set);
        let raw = &device.raw;
        raw.cmd_bind_index_buffer(cmd, res.indices.raw, 0, vk::IndexType::UINT32);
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
