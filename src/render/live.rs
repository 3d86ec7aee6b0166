//! The viewer's target: a picture kept from frame to frame, recorded into the
//! viewer's own command buffer with the same checks, pipeline and bindings as
//! [`Renderer::render`], and read back for a screenshot.

use super::*;

impl Renderer {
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
        let pipeline = self.prepared();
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
