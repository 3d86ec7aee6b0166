//! `shadelab view`: flags for the interactive viewer and their translation into a
//! checked [`ViewerConfig`].

use anyhow::Context;
use clap::Args;
use shadelab::compiler::{CompileOptions, CompilerKind};
use shadelab::gpu::GpuError;
use shadelab::viewer::{self, script, FrameTimes, ViewerConfig, ViewerError};
use shadelab::{exit, UsageError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Problem name (`phong_b`) or either file of a pair.
    pub shader: String,
    /// Model file or built-in name (bunny.obj, teapot.obj, sphere, torus, cube, plane, uv-torus).
    pub model: String,
    /// Normal map: a built-in name or a PNG file.
    #[arg(long, default_value = "flat")]
    pub normal_map: String,
    /// User parameter NAME=VALUE[,VALUE...] (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Light position X,Y,Z in world space.
    #[arg(long, value_name = "X,Y,Z")]
    pub light: Option<String>,
    /// Camera AZIMUTH,ELEVATION,DISTANCE (degrees, degrees, world units).
    #[arg(long, value_name = "AZ,EL,DIST")]
    pub camera: Option<String>,
    /// Background colour R,G,B in [0, 1].
    #[arg(long, value_name = "R,G,B")]
    pub background: Option<String>,
    /// Initial window size WxH.
    #[arg(long, default_value = "800x600")]
    pub size: String,
    /// Multisampling: 1 or 4 samples per pixel.
    #[arg(long, default_value_t = 1)]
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
    /// Turn the Vulkan validation layers on; any message makes the run fail.
    #[arg(long)]
    pub validation: bool,
    /// Present without waiting for vertical sync.
    #[arg(long)]
    pub no_vsync: bool,
    /// Vulkan device index (see `shadelab devices`).
    #[arg(long)]
    pub device: Option<usize>,
    /// Draw this compiler's SPIR-V (default: as `render` picks).
    #[arg(long, value_parser = ["naga", "glslang"])]
    pub compiler: Option<String>,
    /// Print the save-to-frame latency of each reload.
    #[arg(long)]
    pub report_latency: bool,
    /// Seconds a frame may take before the viewer gives up on the device (a
    /// shader in an endless loop) and ends with an error.
    #[arg(long, value_name = "SECONDS", default_value_t = 5.0)]
    pub timeout: f64,
}

impl ViewArgs {
    /// The viewer for the default command `shadelab SHADER MODEL [flags]` when a
    /// display is available: the render flags that mean the same here carry over.
    /// `None` without a MODEL (a scene), which `render` draws.
    pub fn from_render(r: &super::render::RenderArgs) -> Option<ViewArgs> {
        let list = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        Some(ViewArgs {
            shader: r.shader.clone()?,
            model: r.model.clone()?,
            normal_map: r.normal_map.clone().unwrap_or_else(|| "flat".into()),
            set: r
                .set
                .iter()
                .map(|(name, v)| format!("{name}={}", list(v)))
                .collect(),
            light: r.light.map(|v| list(&v)),
            camera: r.camera.map(|v| list(&v)),
            background: r.background.map(|v| list(&v)),
            size: r
                .size
                .map_or_else(|| "512x512".to_string(), |(w, h)| format!("{w}x{h}")),
            msaa: r.msaa.unwrap_or(1),
            frames: None,
            screenshot: None,
            script: None,
            shader_dir: r.shader_dir.clone(),
            validation: r.validation,
            no_vsync: false,
            device: r.device,
            compiler: r.compiler.map(|c| {
                match c {
                    super::render::CompilerArg::Naga => "naga",
                    super::render::CompilerArg::Glslang => "glslang",
                }
                .to_string()
            }),
            report_latency: false,
            timeout: r.timeout,
        })
    }
}

/// Parses `WxH` with both sides in 1..=16384.
pub fn parse_size(text: &str) -> Result<(u32, u32), UsageError> {
    let bad = || {
        UsageError(format!(
            "--size {text}: expected WxH, e.g. 800x600, each side 1..=16384"
        ))
    };
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Parses three comma-separated finite numbers for `flag`.
pub fn parse_triple(flag: &str, text: &str) -> Result<[f64; 3], UsageError> {
    let bad = || {
        UsageError(format!(
            "{flag} {text}: expected three numbers separated by commas"
        ))
    };
    let v: Vec<f64> = text
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(bad)
        })
        .collect::<Result<_, _>>()?;
    <[f64; 3]>::try_from(v).map_err(|_| bad())
}

/// Parses `NAME=V[,V...]` into a name and its scalar components.
pub fn parse_set(text: &str) -> Result<(String, Vec<f64>), UsageError> {
    let bad = || {
        UsageError(format!(
            "--set {text}: expected NAME=VALUE[,VALUE...], e.g. shininess=32"
        ))
    };
    let (name, values) = text.split_once('=').ok_or_else(bad)?;
    let name = name.trim();
    if name.is_empty() {
        return Err(bad());
    }
    let values = values
        .split(',')
        .map(|v| match v.trim() {
            "true" => Ok(1.0),
            "false" => Ok(0.0),
            v => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(bad),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((name.to_owned(), values))
}

impl ViewArgs {
    pub fn config(&self) -> anyhow::Result<ViewerConfig> {
        let size = parse_size(&self.size)?;
        let mut overrides = std::collections::BTreeMap::new();
        for s in &self.set {
            let (name, values) = parse_set(s)?;
            overrides.insert(name, values);
        }
        let script = match &self.script {
            Some(path) => script::load(path).map_err(|e| UsageError(e.to_string()))?,
            None => Vec::new(),
        };
        if self.msaa != 1 && self.msaa != 4 {
            return Err(UsageError(format!("--msaa {}: 1 or 4", self.msaa)).into());
        }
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
        let mut camera = shadelab::camera::OrbitCamera::default();
        if let Some(text) = &self.camera {
            let [azimuth, elevation, distance] = parse_triple("--camera", text)?;
            let (lo, hi) = viewer::DISTANCE_RANGE;
            if !(lo..=hi).contains(&distance) || elevation.abs() > viewer::MAX_ELEVATION_DEG {
                return Err(UsageError(format!(
                    "--camera {text}: the distance must be in {lo}..={hi} and the elevation \
                     within ±{} degrees",
                    viewer::MAX_ELEVATION_DEG
                ))
                .into());
            }
            camera.azimuth_deg = azimuth;
            camera.elevation_deg = elevation;
            camera.distance = distance;
        }
        let mut light = shadelab::camera::Light::default();
        if let Some(text) = &self.light {
            light.position = parse_triple("--light", text)?;
        }
        let background = match &self.background {
            Some(text) => parse_triple("--background", text)?.map(|c| c as f32),
            None => [0.0, 0.0, 0.0],
        };
        let force = match self.compiler.as_deref() {
            Some("glslang") => Some(CompilerKind::Glslang),
            Some(_) => Some(CompilerKind::Naga),
            None => None,
        };
        if !(self.timeout > 0.0 && self.timeout <= 3600.0) {
            return Err(UsageError(format!(
                "--timeout {}: between 0 and 3600 seconds",
                self.timeout
            ))
            .into());
        }
        let cwd = std::env::current_dir().context("reading the current folder")?;
        Ok(ViewerConfig {
            shader_dir: pair.0,
            pair: pair.1,
            models: viewer::models_in(&cwd),
            model: self.model.clone(),
            normal_maps: viewer::normal_maps_in(&cwd),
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
            validation: self.validation,
            vsync: !self.no_vsync,
            device: self.device,
            report_latency: self.report_latency,
            fence_timeout: std::time::Duration::from_secs_f64(self.timeout),
            msaa: self.msaa,
            // As `render` compiles, so the window draws the SPIR-V it would.
            compile: CompileOptions {
                glslang: force == Some(CompilerKind::Glslang),
                force,
                cache: shadelab::gpu::pipeline_cache::default_dir().map(|d| d.join("compile")),
                ..CompileOptions::default()
            },
        })
    }
}

pub fn run(args: &ViewArgs) -> anyhow::Result<ExitCode> {
    let config = args.config()?;
    let outcome = match viewer::window::run(config) {
        Ok(o) => o,
        Err(ViewerError::Gpu(e @ (GpuError::NoVulkan { .. } | GpuError::NoDevice { .. }))) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(exit::NO_VULKAN));
        }
        Err(e) => return Err(e.into()),
    };
    println!("{} frames drawn", outcome.frames);
    if args.report_latency {
        let ms = |v: &[std::time::Duration]| -> Vec<f64> {
            v.iter().map(|d| d.as_secs_f64() * 1e3).collect()
        };
        let (reloads, frames) = (ms(&outcome.reload_latencies), ms(&outcome.frame_times));
        if !reloads.is_empty() {
            println!(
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
            println!(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_absurd_ones_are_refused() {
        assert_eq!(parse_size("1280x720").unwrap(), (1280, 720));
        for bad in ["0x0", "100000x100000", "12", "axb", "-1x5"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn triples_parse_and_need_three_finite_numbers() {
        assert_eq!(
            parse_triple("--light", "1, 2,-3.5").unwrap(),
            [1.0, 2.0, -3.5]
        );
        for bad in ["1,2", "1,2,3,4", "1,x,3", "1,inf,3"] {
            assert!(parse_triple("--light", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn set_values_parse() {
        assert_eq!(
            parse_set("shininess=32").unwrap(),
            ("shininess".into(), vec![32.0])
        );
        assert_eq!(parse_set("tint=1,0.5,0").unwrap().1, vec![1.0, 0.5, 0.0]);
        assert_eq!(parse_set("on=true").unwrap().1, vec![1.0]);
        for bad in ["x", "=1", "x=", "x=nan", "x=1,,2"] {
            assert!(parse_set(bad).is_err(), "{bad}");
        }
    }
}
