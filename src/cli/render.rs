//! `shadelab render SHADER MODEL` and the default command `shadelab SHADER MODEL`:
//! the flags, their translation into [`RenderSettings`], the output-file policy,
//! and the report (path, timings, `--verbose` bindings, `--json`). Without MODEL,
//! SHADER names a scene in `--scene-dir` (docs/scenes.md), and the flags given
//! override it. `--scene NAME|FILE` lays the flags (MODEL included) over that
//! scene and draws SHADER's pair in it.
//!
//! Output policy (`shadelab::output`): `-o FILE` and `--float FILE` replace FILE
//! whole (the user named it); an interrupted run leaves the old file as it was.
//! Without `-o` the picture goes to `SHADER-MODEL.png` in the current folder, or
//! `SHADER-MODEL-1.png`, `-2`, ... when that is taken: a file is never replaced
//! without being named, even by runs at the same time. An output that is an
//! input, `-o` and `--float` on one path, or a name whose extension is not the
//! format's is a usage error.

use anyhow::Context;
use clap::Args;
use serde::Serialize;
use shadelab::bundled::find_pair;
use shadelab::compiler::{
    compile_pair, compile_pair_early, CompileFailure, Compiled, CompilerKind, EarlyCompile,
    PairSources,
};
use shadelab::gpu::uniforms::skipped_scene_parameters;
use shadelab::interface::NORMAL_MAP;
use shadelab::model::{self, Mesh, ModelOptions};
use shadelab::normal_map::NormalMap;
use shadelab::output::{check_outputs, picture_outputs, Destination, OutputError};
use shadelab::render::{RenderSettings, RenderTimings, Renderer};
use shadelab::scene::{Scene, SceneError, SceneOverrides};
use shadelab::{exit, normal_map, UsageError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use super::args::{parse_msaa, parse_size, PictureFlags, SceneRunFlags};

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// A problem name (`phong_b` -> vsPhong_b.txt + fsPhong_b.txt in the shader
    /// folder, any case) or the path of either file of a pair.
    pub shader: Option<String>,
    /// A model file (OBJ) or a built-in: bunny.obj, teapot.obj, sphere, torus,
    /// cube, plane, uv-torus. Without it, SHADER names a scene.
    pub model: Option<String>,
    /// The PNG to write (replaced if it exists). Default: SHADER-MODEL.png in the
    /// current folder, never replacing a file (-1, -2, ... are appended).
    #[arg(short, long, value_name = "PNG")]
    pub output: Option<PathBuf>,
    /// Image size [default: 512x512, or the scene's].
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Also write the unclamped RGBA32F picture as OpenEXR.
    #[arg(long = "float", value_name = "EXR")]
    pub float: Option<PathBuf>,
    /// The normal map bound to texNormalMap: a built-in name or a PNG file.
    #[arg(long, value_name = "NAME|FILE")]
    pub normal_map: Option<String>,
    #[command(flatten)]
    pub picture: PictureFlags,
    /// Samples per pixel: 1 or 4 [default: 1, or the scene's].
    #[arg(long, value_parser = parse_msaa)]
    pub msaa: Option<u32>,
    /// Draw SHADER in this scene (a name in --scene-dir or a .toml file), with
    /// MODEL and the other flags laid over it.
    #[arg(long, value_name = "NAME|FILE")]
    pub scene: Option<String>,
    #[command(flatten)]
    pub run: SceneRunFlags,
    /// Print the device choice and everything that was bound.
    #[arg(long)]
    pub verbose: bool,
    /// Print a JSON record of what was drawn and the timings on stdout.
    #[arg(long)]
    pub json: bool,
    /// Grid resolution of the uv-torus.
    #[arg(long, value_name = "N")]
    pub grid: Option<u32>,
    /// Render every scene (the built-in ones, and those of --scene-dir) in one process (one Vulkan device, one
    /// pipeline cache) into --out, and print what each picture cost.
    #[arg(long, conflicts_with_all = ["shader", "model", "output", "float", "scene", "json"])]
    pub all: bool,
    /// Where `--all` writes its pictures (never replacing a file).
    #[arg(
        long,
        visible_alias = "out-dir",
        value_name = "DIR",
        default_value = "renders"
    )]
    pub out: PathBuf,
}

impl RenderArgs {
    /// The checked settings.
    pub fn settings(&self) -> Result<RenderSettings, UsageError> {
        let defaults = RenderSettings::default();
        let camera = self.picture.camera()?;
        let params = self.picture.params()?;
        Ok(RenderSettings {
            size: self.size.unwrap_or(defaults.size),
            msaa: self.msaa.unwrap_or(defaults.msaa),
            background: self.picture.background().unwrap_or(defaults.background),
            camera,
            light: self.picture.light(),
            params,
            scene_params: Default::default(),
            time: 0.0,
        })
    }
}

/// What one picture is made of, from the flags or from a scene under them.
struct Job {
    shader: String,
    mesh: Mesh,
    normal_map: Option<NormalMap>,
    settings: RenderSettings,
}

impl RenderArgs {
    /// SHADER; empty only with `--all`, which clap ensures takes none.
    pub fn shader(&self) -> &str {
        self.shader.as_deref().unwrap_or_default()
    }

    fn job(&self) -> anyhow::Result<Job> {
        let settings = self.settings()?;
        if let Some(scene) = &self.scene {
            return self.scene_job(settings, Some(scene));
        }
        let Some(model) = &self.model else {
            return self.scene_job(settings, None);
        };
        let mut model_options = ModelOptions::default();
        if let Some(grid) = self.grid {
            model_options.grid = grid;
        }
        let loaded = model::load_with_warnings(model, &model_options)?;
        super::print_model_warnings(&loaded.warnings);
        Ok(Job {
            shader: self.shader().to_string(),
            mesh: loaded.mesh,
            normal_map: match &self.normal_map {
                Some(name) => Some(normal_map::load_normal_map(name)?),
                None => None,
            },
            settings,
        })
    }

    /// The scene named SHADER, or the `--scene` one, with the given flags laid
    /// over it.
    fn scene_job(&self, flags: RenderSettings, explicit: Option<&str>) -> anyhow::Result<Job> {
        let found = match explicit {
            Some(arg) => Scene::open(arg, self.run.folders.scenes()),
            None => Scene::find(self.shader(), self.run.folders.scenes()),
        };
        let scene = found.map_err(|e| match e {
            e @ SceneError::NotFound { .. } => anyhow::Error::from(UsageError(format!(
                "{e} (give a MODEL to render a shader pair without a scene)"
            ))),
            e => e.into(),
        })?;
        if let Some(note) = scene.origin_note() {
            eprintln!("{note}");
        }
        let shader = explicit.map(|_| self.shader().to_string());
        self.job_in_scene(scene, shader, flags)
    }

    /// `scene` with the flags laid over it, drawn with `shader` or the scene's own
    /// pair.
    fn job_in_scene(
        &self,
        scene: Scene,
        shader: Option<String>,
        flags: RenderSettings,
    ) -> anyhow::Result<Job> {
        let overrides = SceneOverrides {
            model: self.model.clone(),
            normal_map: self.normal_map.clone(),
            grid: self.grid,
            light: self.picture.light,
            camera: self.picture.camera.map(|[a, e, d]| (a, e, d)),
            size: self.size,
            msaa: self.msaa,
            background: self.picture.background(),
            params: flags.params.clone(),
        };
        let scene = scene.with_overrides(&overrides).map_err(|e| match e {
            e @ SceneError::Override { .. } => anyhow::Error::from(UsageError(e.to_string())),
            e => e.into(),
        })?;
        let loaded = scene.load_model()?;
        super::print_model_warnings(&loaded.warnings);
        Ok(Job {
            shader: shader.unwrap_or_else(|| scene.shader.clone()),
            mesh: loaded.mesh,
            normal_map: scene.load_normal_map()?,
            settings: RenderSettings {
                size: scene.size,
                msaa: scene.msaa,
                background: scene.background,
                camera: scene.camera,
                light: scene.light,
                scene_params: scene.params.clone(),
                ..flags
            },
        })
    }

    /// SHADER's pair: a problem name in the shader folder (or built in, where
    /// there is none) or a file's path; says so when it is built in.
    fn sources(&self, shader: &str) -> anyhow::Result<PairSources> {
        let folder = self.run.folders.shaders();
        let found = find_pair(&folder, shader)?;
        if let Some(note) = found.note(&folder) {
            eprintln!("{note}");
        }
        Ok(found.sources)
    }

    /// Compiles a pair as every command does, printing its warnings; its
    /// diagnostics travel in the error when it does not compile.
    fn compile(&self, sources: &PairSources) -> Result<Compiled, CompileFailure> {
        let compiled = compile_pair(sources, &self.run.compile.options(false))?;
        if !self.json {
            eprint!("{}", compiled.warnings_report());
        }
        Ok(compiled)
    }

    /// `-o` and `--float` against each other, their formats and the inputs:
    /// refused before anything is drawn.
    fn check_outputs(&self, sources: &PairSources) -> Result<(), OutputError> {
        let outputs = picture_outputs(self.output.as_deref(), self.float.as_deref());
        let mut inputs = vec![
            sources.vertex.path.as_path(),
            sources.fragment.path.as_path(),
        ];
        inputs.extend(self.model.iter().map(Path::new));
        inputs.extend(self.normal_map.iter().map(Path::new));
        inputs.extend(self.scene.iter().map(Path::new));
        check_outputs(&outputs, &inputs)
    }

    fn renderer(&self) -> anyhow::Result<Renderer> {
        Ok(Renderer::new(self.run.device.renderer_options())?)
    }

    /// Compiles the pair and starts Vulkan at the same time, and returns as
    /// soon as the pair can be drawn (`compiler::compile_pair_early`): on a
    /// cold cache glslang's compile of the adapted text finishes while the
    /// picture is drawn. Also returns how long the compile kept the draw
    /// waiting.
    fn compile_and_start(
        &self,
        sources: &PairSources,
    ) -> anyhow::Result<(EarlyCompile, Duration, Renderer)> {
        let (compiled, renderer) = std::thread::scope(|s| {
            let compiling = s.spawn(|| {
                let t = Instant::now();
                compile_pair_early(sources, &self.run.compile.options(false))
                    .map(|e| (e, t.elapsed()))
            });
            let renderer = self.renderer();
            let compiled = compiling
                .join()
                .map_err(|_| anyhow::anyhow!("the compile thread panicked"));
            (compiled, renderer)
        });
        // The student's mistake first: a pair that does not compile is reported
        // as such even on a machine without Vulkan.
        let (early, waited) = compiled??;
        Ok((early, waited, renderer?))
    }
}

/// Where a render's wall time went, phase after phase, so that the phases
/// add up to the total (`--verbose`): what `Instant`s around each step of
/// `run` measure, the draw split by the renderer's own timings, and the
/// process's start before `main` from /proc (10 ms ticks).
struct Phases {
    last: Instant,
    done: Vec<(&'static str, f64)>,
}

impl Phases {
    fn since(start: Instant) -> Phases {
        Phases {
            last: start,
            done: Vec::new(),
        }
    }

    /// The time since the last mark is `name`'s.
    fn mark(&mut self, name: &'static str) {
        let now = Instant::now();
        self.done
            .push((name, (now - self.last).as_secs_f64() * 1e3));
        self.last = now;
    }

    /// The draw's time, split as the renderer measured it; what it did not
    /// measure is "draw, other".
    fn split_draw(&mut self, t: &RenderTimings) {
        let now = Instant::now();
        let all = (now - self.last).as_secs_f64() * 1e3;
        let parts = [
            ("pipeline", t.pipeline_ms),
            ("setup", t.setup_ms),
            ("submit to fence", t.submit_wait_ms),
            ("readback", t.readback_ms),
        ];
        let named: f64 = parts.iter().map(|(_, ms)| ms).sum();
        self.done.extend(parts);
        self.done.push(("draw, other", (all - named).max(0.0)));
        self.last = now;
    }

    fn line(&self, total_ms: f64) -> String {
        let parts: Vec<String> = self
            .done
            .iter()
            .map(|(name, ms)| format!("{name} {ms:.1}"))
            .collect();
        let before = before_main_ms(total_ms)
            .map(|ms| format!("; before main (process start, from /proc): about {ms:.0} ms"))
            .unwrap_or_default();
        format!(
            "phases (ms): {} = {total_ms:.1} in the command{before}",
            parts.join(", ")
        )
    }
}

/// How long the process ran before `run` began: its age (from
/// /proc/self/stat's start time, in clock ticks of 10 ms) less `run`'s time.
fn before_main_ms(run_ms: f64) -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which may hold spaces), 3 onwards.
    let rest = stat.rsplit_once(')')?.1;
    let start_ticks: f64 = rest.split_whitespace().nth(19)?.parse().ok()?;
    let uptime: f64 = std::fs::read_to_string("/proc/uptime")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    let age_ms = (uptime - start_ticks / 100.0) * 1e3;
    Some((age_ms - run_ms).max(0.0))
}

#[derive(Serialize)]
struct Report<'a> {
    shader: &'a str,
    model: &'a str,
    output: &'a Path,
    float: Option<&'a Path>,
    width: u32,
    height: u32,
    msaa: u32,
    device: &'a str,
    compiler: CompilerKind,
    /// Why glslang's SPIR-V drew it, when it did.
    fallback_reason: Option<&'a str>,
    /// The compile's warnings, each with its file, line and column (empty
    /// for a clean pair).
    warnings: &'a [shadelab::compiler::Diagnostic],
    compile_ms: f64,
    compile_cached: bool,
    startup_ms: f64,
    timings: &'a RenderTimings,
    process_ms: f64,
    nan_pixels: usize,
    inf_pixels: usize,
    first_bad_pixel: Option<(u32, u32)>,
    bound: &'a [String],
    validation_messages: Vec<String>,
}

impl Report<'_> {
    /// The picture's path and where the time went, for a person.
    fn print(&self, verbose: bool) -> anyhow::Result<()> {
        if verbose {
            for line in self.bound {
                eprintln!("bound: {line}");
            }
        }
        outln!("{}", self.output.display());
        let t = self.timings;
        outln!(
            "compile {:.1} ms{}, vulkan start {:.1} ms, pipeline {:.1} ms, draw {} (GPU), \
             readback {:.1} ms, total {:.1} ms",
            self.compile_ms,
            if self.compile_cached { " (cached)" } else { "" },
            self.startup_ms,
            t.pipeline_ms,
            t.gpu_draw_ms
                .map(|d| format!("{d:.2} ms"))
                .unwrap_or_else(|| "n/a".into()),
            t.readback_ms,
            self.process_ms,
        );
        Ok(())
    }

    /// NaN and infinite pixels are the shader's, and the PNG cannot show them.
    fn warn_non_finite(&self) {
        if self.nan_pixels + self.inf_pixels > 0 {
            let (x, y) = self.first_bad_pixel.unwrap_or_default();
            eprintln!(
                "warning: {} pixel(s) are NaN and {} infinite (first at x {x}, y {y}); the PNG \
                 shows them as 0 or 1",
                self.nan_pixels, self.inf_pixels
            );
        }
    }
}

/// A note for each scene parameter the pair drawn does not take.
fn print_skipped_scene_parameters(
    pair: &shadelab::compiler::CompiledPair,
    settings: &RenderSettings,
) {
    let block = pair.interface.uniform_block.as_ref();
    for note in skipped_scene_parameters(block, &settings.scene_params, &settings.params) {
        eprintln!("note: {note}");
    }
}

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    if args.all {
        return run_all(&args);
    }
    if args.shader.is_none() {
        return Err(UsageError(
            "render needs SHADER (a problem name, a shader file or a scene), or --all".into(),
        )
        .into());
    }
    let started = Instant::now();
    let Job {
        shader,
        mesh,
        normal_map,
        settings,
    } = args.job()?;
    let mut phases = Phases::since(started);
    phases.mark("model and settings");

    let sources = args.sources(&shader)?;
    args.check_outputs(&sources)?;
    let (early, waited, mut renderer) = args.compile_and_start(&sources)?;
    phases.mark("compile beside vulkan start");
    let compile_ms = waited.as_secs_f64() * 1e3;
    let from_cache = early.from_cache();
    let pair = &early.pair;

    let samples_normal_map = pair.interface.textures.iter().any(|t| t.name == NORMAL_MAP);
    if normal_map.is_some() && !samples_normal_map && args.verbose {
        eprintln!(
            "note: --normal-map is not bound: {} does not sample {NORMAL_MAP}",
            pair.name
        );
    }

    if args.verbose {
        eprintln!("device: {}", renderer.device_choice());
    }
    print_skipped_scene_parameters(pair, &settings);
    let out = renderer.render(pair, &mesh, normal_map.as_ref(), &settings)?;
    phases.split_draw(&out.timings);
    let messages = renderer.validation_messages();
    let startup_ms = renderer.startup().as_secs_f64() * 1e3;
    let device = renderer.device_name().to_string();
    // The picture is on the host now: the device's memory (target, depth buffer,
    // the allocator's blocks) is released before the files are encoded, so the
    // encoders' buffers do not add to it at the process's peak.
    drop(renderer);
    phases.mark("device teardown");
    let stem = format!("{}-{}", pair.name, mesh.name);
    let output = out.write_png(Destination::named_or_picked(args.output.as_deref(), &stem))?;
    phases.mark("png");
    if let Some(exr) = &args.float {
        out.write_exr(exr)?;
        phases.mark("exr");
    }
    // The rest of the verdict: its warnings, and the cache entry. What is
    // drawn is what it keeps, so only warnings can come of it.
    let compiled = early.finish()?;
    if !args.json {
        eprint!("{}", compiled.warnings_report());
    }
    let pair = &compiled.pair;
    phases.mark("compile finish");
    let process_ms = started.elapsed().as_secs_f64() * 1e3;
    if args.verbose {
        eprintln!("{}", phases.line(process_ms));
    }

    let report = Report {
        shader: &pair.name,
        model: &mesh.name,
        output: &output,
        float: args.float.as_deref(),
        width: out.width,
        height: out.height,
        msaa: settings.msaa,
        device: &device,
        compiler: pair.interface.compiler,
        fallback_reason: pair.interface.fallback_reason.as_deref(),
        warnings: &compiled.warnings,
        compile_ms,
        compile_cached: from_cache,
        startup_ms,
        timings: &out.timings,
        process_ms,
        nan_pixels: out.nan_pixels,
        inf_pixels: out.inf_pixels,
        first_bad_pixel: out.first_bad_pixel,
        bound: &out.bound,
        validation_messages: messages.clone(),
    };
    if args.json {
        super::json::print(&report)?;
    } else {
        report.print(args.verbose)?;
    }
    report.warn_non_finite();
    if !messages.is_empty() {
        for m in &messages {
            eprintln!("validation {m}");
        }
        return Err(anyhow::anyhow!(
            "the validation layer reported {} message(s)",
            messages.len()
        ))
        .context(format!("rendering {} on {}", pair.name, mesh.name));
    }
    Ok(ExitCode::from(exit::OK))
}

/// `render --all`: every scene in one process, reusing the instance, the device,
/// the pipeline cache and the compiler's cache; one line per picture.
fn run_all(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let flags = args.settings()?;
    let scenes = Scene::available(args.run.folders.scenes())?;
    check_outputs(&[shadelab::output::Output::folder("--out", &args.out)], &[])?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut renderer = args.renderer()?;
    let started = Instant::now();
    let mut failed = 0;
    for entry in &scenes {
        let name = &entry.name;
        let picture = Instant::now();
        let scene = entry.load()?;
        if let Some(note) = scene.origin_note() {
            eprintln!("{note}");
        }
        let job = args.job_in_scene(scene, None, flags.clone())?;
        let compiled = match args.compile(&args.sources(&job.shader)?) {
            Ok(c) => c,
            Err(failure) => {
                super::print_compile_failure(&failure);
                failed += 1;
                continue;
            }
        };
        print_skipped_scene_parameters(&compiled.pair, &job.settings);
        let out = renderer
            .render(
                &compiled.pair,
                &job.mesh,
                job.normal_map.as_ref(),
                &job.settings,
            )
            .with_context(|| format!("scene {name}"))?;
        let output = out.write_png(Destination::Picked {
            dir: &args.out,
            stem: name,
        })?;
        outln!(
            "{}  {:.1} ms (compile {:.1} ms{}, pipeline {:.1} ms, readback {:.1} ms)",
            output.display(),
            picture.elapsed().as_secs_f64() * 1e3,
            compiled.timings.total.as_secs_f64() * 1e3,
            if compiled.from_cache { ", cached" } else { "" },
            out.timings.pipeline_ms,
            out.timings.readback_ms,
        );
    }
    let drawn = scenes.len() - failed;
    outln!(
        "{drawn} pictures in {:.1} ms after a {:.1} ms Vulkan start: {:.1} ms per picture",
        started.elapsed().as_secs_f64() * 1e3,
        renderer.startup().as_secs_f64() * 1e3,
        started.elapsed().as_secs_f64() * 1e3 / drawn.max(1) as f64,
    );
    let messages = renderer.validation_messages();
    for m in &messages {
        eprintln!("validation {m}");
    }
    if !messages.is_empty() {
        anyhow::bail!(
            "the validation layer reported {} message(s)",
            messages.len()
        );
    }
    Ok(ExitCode::from(if failed > 0 {
        exit::FAILURE
    } else {
        exit::OK
    }))
}
