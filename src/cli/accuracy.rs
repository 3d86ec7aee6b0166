//! `shadelab accuracy SCENE`: a GPU render of a scene against its f64 reference.
//!
//! In: a scene name or file, optionally another shader pair to measure against the
//! scene's problem, output flags. Out: the figures (human or `--json`), a heat-map
//! PNG, exit 0 when the targets are met (at least 99.5 % of compared pixels
//! within 1/255, none beyond 4/255, no NaN), 1 when not. Refuses: unknown scenes,
//! shader pairs or sizes (exit 2), pairs that do not compile (exit 1), no Vulkan
//! (exit 3).

use super::args::{parse_size, SceneRunFlags};
use super::reference::load_scene;
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use shadelab::exit;
use shadelab::output::{check_outputs, Destination, Format, Output};
use shadelab::reference::accuracy::{AccuracyReport, TARGET_WITHIN_1};
use shadelab::reference::Effect;
use shadelab::render::Renderer;
use shadelab::scene_accuracy::{measure_scene, AccuracyError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// A scene name (`phong_b`, looked up in --scenes) or a scene file.
    pub scene: String,
    /// Measure this pair (a name in --shader-dir or a path) instead of the scene's.
    #[arg(long, value_name = "NAME|FILE")]
    pub shader: Option<String>,
    /// Where the error heat map goes (replaced if it exists); default
    /// `NAME-accuracy.png`, or `NAME-accuracy-1.png`, ... when that is taken.
    #[arg(short, long, value_name = "PNG")]
    pub output: Option<PathBuf>,
    /// Image size, overriding the scene's.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Also list the effects simulated and the resources the GPU bound.
    #[arg(long)]
    pub verbose: bool,
    #[command(flatten)]
    pub run: SceneRunFlags,
}

#[derive(Serialize)]
struct Json<'a> {
    scene: &'a str,
    shader: &'a str,
    model: &'a str,
    device: &'a str,
    width: u32,
    height: u32,
    heat_map: &'a Path,
    #[serde(flatten)]
    report: &'a AccuracyReport,
    gpu_nan_pixels: usize,
    gpu_inf_pixels: usize,
    effects: Vec<&'static str>,
    bound: &'a [String],
    /// The constants both sides drew with (the scene's parameters and the
    /// pair's own defaults).
    constants: &'a std::collections::BTreeMap<String, Vec<f64>>,
}

impl Json<'_> {
    /// The figures for a person.
    fn print(&self, verbose: bool) -> anyhow::Result<()> {
        let report = self.report;
        outln!(
            "{} ({} on {}, {}x{}, {}):",
            self.scene,
            self.shader,
            self.model,
            self.width,
            self.height,
            self.device
        );
        if report.compared_pixels == 0 {
            outln!("  compared 0 pixels: nothing to measure (every pixel is masked or background)");
        } else {
            outln!(
                "  compared {} pixels: {:.3} % within 1/255, {:.3} % within 4/255",
                report.compared_pixels,
                report.within_1_255 * 100.0,
                report.within_4_255 * 100.0
            );
        }
        if report.compared_pixels == 0 {
            // No error to state: "max error 0, PSNR infinite" would read as
            // a perfect picture.
        } else if report.non_finite_pixels > 0 {
            // The errors of the other pixels would read as if all were fine.
            outln!(
                "  max error NaN: {} compared pixels are not finite numbers",
                report.non_finite_pixels
            );
        } else {
            outln!(
                "  max error {:.3e} ({:.2}/255){}, mean {:.3e}, PSNR {}",
                report.max_abs_error,
                report.max_abs_error * 255.0,
                report
                    .worst_pixel
                    .map(|(x, y)| format!(" at ({x}, {y})"))
                    .unwrap_or_default(),
                report.mean_abs_error,
                report
                    .psnr_db
                    .map(|p| format!("{p:.1} dB"))
                    .unwrap_or_else(|| "infinite".into())
            );
        }
        if !self.constants.is_empty() {
            let list: Vec<String> = self
                .constants
                .iter()
                .map(|(name, v)| {
                    let v: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
                    format!("{name} = {}", v.join(", "))
                })
                .collect();
            outln!(
                "  constants (the GPU's and the reference's): {}",
                list.join("; ")
            );
        }
        outln!(
            "  masked {} pixels: {} at edges, {} at discontinuities; {} NaN/Inf compared",
            report.masked_pixels,
            report.masked_edge_pixels,
            report.masked_discontinuity_pixels,
            report.non_finite_pixels
        );
        outln!(
            "  targets ({:.1} % within 1/255, none beyond 4/255): {}; heat map {}",
            TARGET_WITHIN_1 * 100.0,
            if report.meets_targets {
                "met"
            } else {
                "NOT met"
            },
            self.heat_map.display()
        );
        if verbose {
            outln!("  simulated effects: {}", self.effects.join(", "));
            for line in self.bound {
                outln!("  bound: {line}");
            }
        }
        Ok(())
    }
}

pub fn run(args: &AccuracyArgs) -> anyhow::Result<ExitCode> {
    if let Some(heat) = &args.output {
        check_outputs(
            &[Output::file("-o", heat, Format::Png)],
            &[Path::new(&args.scene)],
        )?;
    }
    let mut scene = load_scene(&args.scene, args.run.folders.scenes())?;
    if let Some(size) = args.size {
        scene.size = size;
    }
    let mut renderer = Renderer::new(args.run.device.renderer_options())?;
    let measured = match measure_scene(
        &mut renderer,
        &scene,
        args.run.folders.shaders(),
        args.shader.as_deref(),
        &args.run.compile.options(false),
    ) {
        Ok(m) => m,
        Err(AccuracyError::Compile(failure)) => return Err(failure.into()),
        Err(AccuracyError::Discover(e)) => return Err(e.into()),
        Err(e) => return Err(e).with_context(|| format!("scene `{}`", scene.name)),
    };
    if let Some(note) = &measured.pair_note {
        eprintln!("{note}");
    }
    let stem = format!("{}-accuracy", scene.name);
    let heat = measured
        .accuracy
        .write_heat_map(Destination::named_or_picked(args.output.as_deref(), &stem))?;
    super::print_model_warnings(&measured.reference.model_warnings);
    let report = &measured.accuracy.report;
    let out = &measured.rendered;
    let effects: Vec<&'static str> = measured.simulated.named.iter().map(Effect::name).collect();
    let json = Json {
        scene: &scene.name,
        shader: &measured.pair,
        model: &measured.reference.mesh.name,
        device: renderer.device_name(),
        width: out.width,
        height: out.height,
        heat_map: &heat,
        report,
        gpu_nan_pixels: out.nan_pixels,
        gpu_inf_pixels: out.inf_pixels,
        effects,
        bound: &out.bound,
        constants: &measured.constants,
    };
    if args.json {
        super::json::print(&json)?;
    } else {
        json.print(args.verbose)?;
    }
    let messages = renderer.validation_messages();
    for m in &messages {
        eprintln!("validation: {m}");
    }
    Ok(ExitCode::from(
        if report.meets_targets && messages.is_empty() {
            exit::OK
        } else {
            exit::FAILURE
        },
    ))
}
