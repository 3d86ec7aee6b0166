//! `shadelab view`: flags for the interactive viewer and their translation into a
//! checked [`ViewerConfig`].

use anyhow::Context;
use clap::Args;
use shadelab::viewer::{self, script, FrameTimes, ViewerConfig};
use shadelab::{exit, UsageError};
use std::path::PathBuf;
use std::process::ExitCode;

use super::args::{parse_msaa, parse_size, CompileFlags, DeviceFlags, PictureFlags};

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Problem name (`phong_b`) or either file of a pair.
    pub shader: String,
    /// Model file or built-in name (bunny.obj, teapot.obj, sphere, torus, cube, plane, uv-torus).
    pub model: String,
    /// Normal map: a built-in name or a PNG file.
    #[arg(long, default_value = "flat")]
    pub normal_map: String,
    #[command(flatten)]
    pub picture: PictureFlags,
    /// Initial window size WxH.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Multisampling: 1 or 4 samples per pixel.
    #[arg(long, default_value = "1", value_parser = parse_msaa)]
    pub msaa: u32,
    /// Draw N frames, then close.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write the last frame drawn to FILE (PNG) when --frames ends the viewer.
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Drive the viewer from a script of key, mouse and file commands (docs/viewer.md).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Folder the shader pairs are found and cycled in.
    #[arg(long, default_value = "glsl")]
    pub shader_dir: PathBuf,
    /// Present without waiting for vertical sync.
    #[arg(long)]
    pub no_vsync: bool,
    #[command(flatten)]
    pub device: DeviceFlags,
    #[command(flatten)]
    pub compile: CompileFlags,
    /// Print the save-to-frame latency of each reload.
    #[arg(long)]
    pub report_latency: bool,
}

impl ViewArgs {
    /// The viewer for the default command `shadelab SHADER MODEL [flags]` when a
    /// display is available: the render flags that mean the same here carry over,
    /// as the values they were parsed into. `None` without a MODEL (a scene),
    /// which `render` draws.
    pub fn from_render(r: &super::render::RenderArgs) -> Option<ViewArgs> {
        Some(ViewArgs {
            shader: r.shader.clone()?,
            model: r.model.clone()?,
            normal_map: r.normal_map.clone().unwrap_or_else(|| "flat".into()),
            picture: r.picture.clone(),
            size: r.size.unwrap_or(shadelab::scene::DEFAULT_SIZE),
            msaa: r.msaa.unwrap_or(1),
            frames: None,
            screenshot: None,
            script: None,
            shader_dir: r
                .run
                .folders
                .shader_dir
                .clone()
                .unwrap_or_else(|| "glsl".into()),
            no_vsync: false,
            device: r.run.device.clone(),
            compile: r.run.compile.clone(),
            report_latency: false,
        })
    }

    pub fn config(&self) -> anyhow::Result<ViewerConfig> {
        let size = self.size;
        let overrides = self.picture.params()?;
        let script = match &self.script {
            Some(path) => script::load(path).map_err(|e| UsageError(e.to_string()))?,
            None => Vec::new(),
        };
        if self.frames == Some(0) {
            return Err(
                UsageError("--frames 0: nothing would be drawn; give at least 1".into()).into(),
            );
        }
        if self.screenshot.is_some() && self.frames.is_none() {
            return Err(UsageError(
                "--screenshot FILE needs --frames N (it writes the last frame drawn)".into(),
            )
            .into());
        }
        let pair = viewer::resolve_pair(&self.shader_dir, &self.shader)
            .map_err(|e| UsageError(e.to_string()))?;
        if let Some(shot) = &self.screenshot {
            // The shader folder's files, the model and the normal map.
            let files: Vec<PathBuf> = std::fs::read_dir(&pair.0)
                .into_iter()
                .flatten()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .chain([PathBuf::from(&self.model), PathBuf::from(&self.normal_map)])
                .collect();
            let inputs: Vec<&std::path::Path> = files.iter().map(PathBuf::as_path).collect();
            shadelab::output::check_outputs(
                &[shadelab::output::Output::file(
                    "--screenshot",
                    shot,
                    shadelab::output::Format::Png,
                )],
                &inputs,
            )?;
        }
        // Before a window opens: a model or normal map that is not there.
        shadelab::model::check_name(&self.model)?;
        shadelab::normal_map::check_name(&self.normal_map)?;
        let camera = self.picture.camera()?;
        let (lo, hi) = viewer::DISTANCE_RANGE;
        if self.picture.camera.is_some()
            && (!(lo..=hi).contains(&camera.distance)
                || camera.elevation_deg.abs() > viewer::MAX_ELEVATION_DEG)
        {
            return Err(UsageError(format!(
                "--camera {},{},{}: the viewer's distance must be in {lo}..={hi} and \
                 the elevation within ±{} degrees",
                camera.azimuth_deg,
                camera.elevation_deg,
                camera.distance,
                viewer::MAX_ELEVATION_DEG
            ))
            .into());
        }
        let light = self.picture.light();
        let background = self.picture.background().unwrap_or_default();
        let cwd = std::env::current_dir().context("reading the current folder")?;
        let pairs = viewer::pairs_in(&pair.0);
        Ok(ViewerConfig {
            shader_dir: pair.0,
            pair: pair.1,
            models: viewer::models_in(&cwd),
            model: self.model.clone(),
            normal_maps: viewer::normal_maps_in(&cwd, &pairs),
            normal_map: self.normal_map.clone(),
            overrides,
            camera,
            light,
            background,
            size,
            frames: self.frames,
            screenshot: self.screenshot.clone(),
            screenshot_dir: cwd,
            script,
            validation: self.device.validation,
            vsync: !self.no_vsync,
            device: self.device.device,
            report_latency: self.report_latency,
            fence_timeout: self.device.timeout,
            msaa: self.msaa,
            // As every command compiles, so the window draws what `check` passes.
            compile: self.compile.options(false),
        })
    }
}

pub fn run(args: &ViewArgs) -> anyhow::Result<ExitCode> {
    let config = args.config()?;
    let outcome = viewer::window::run(config)?;
    outln!("{} frames drawn", outcome.frames);
    if args.report_latency {
        let ms = |v: &[std::time::Duration]| -> Vec<f64> {
            v.iter().map(|d| d.as_secs_f64() * 1e3).collect()
        };
        let (reloads, frames) = (ms(&outcome.reload_latencies), ms(&outcome.frame_times));
        if !reloads.is_empty() {
            outln!(
                "reloads: {}, save-to-frame latency median {:.1} ms, max {:.1} ms",
                reloads.len(),
                median(&reloads),
                reloads.iter().cloned().fold(0.0, f64::max)
            );
        }
        if !frames.is_empty() {
            let part = |f: fn(&FrameTimes) -> f64| -> Vec<f64> {
                outcome.frame_parts.iter().map(f).collect()
            };
            outln!(
                "frame time: median {:.2} ms over {} frames (recording {:.2} ms, \
                 draw and blit {:.2} ms, present {:.2} ms)",
                median(&frames),
                frames.len(),
                median(&part(|t| t.record_ms)),
                median(&part(|t| t.drawn_ms)),
                median(&part(|t| t.present_ms))
            );
        }
    }
    Ok(ExitCode::from(exit::OK))
}

/// The median; NaN for no values.
fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}
