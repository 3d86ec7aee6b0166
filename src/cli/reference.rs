//! `shadelab reference SCENE`: the f64 simulation of a scene, written as PNG and
//! float image.
//!
//! In: a scene name (looked up in the scenes folder) or a scene file, and the
//! output flags. Out: the PNG (clamped), optionally the EXR (f32, unclamped), and
//! with `--verbose` the effects the scene names and how often each was evaluated.
//! Refuses: unknown scenes and malformed sizes (usage errors, exit 2); scenes whose
//! shader is not one of the problems, broken models (exit 1).

use anyhow::Context;

use super::args::parse_size;
use clap::Args;
use shadelab::bundled::Folder;
use shadelab::output::{check_outputs, picture_outputs, Destination};
use shadelab::reference::{self, Effect, ReferenceScene};
use shadelab::scene::{Scene, SceneError};
use shadelab::{exit, UsageError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct ReferenceArgs {
    /// A scene name (`phong_b`, looked up in --scenes) or a scene file (`x.toml`).
    pub scene: String,
    /// The PNG to write (clamped to [0, 1]; replaced if it exists); default
    /// `NAME-reference.png`, or `NAME-reference-1.png`, ... when that is taken.
    #[arg(short, long, value_name = "PNG")]
    pub output: Option<PathBuf>,
    /// Also write the unclamped image as OpenEXR (f32 RGBA, alpha = coverage).
    #[arg(long = "float", value_name = "EXR")]
    pub float: Option<PathBuf>,
    /// Image size, overriding the scene's.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Print the effects the scene names and how often each was evaluated.
    #[arg(long)]
    pub verbose: bool,
    /// Where scene names are looked up; a scene file there replaces the
    /// built-in scene of the same name [default: scenes].
    #[arg(long = "scene-dir", visible_alias = "scenes", value_name = "DIR")]
    pub scenes: Option<PathBuf>,
}

/// Reads the scene a SCENE argument means (`Scene::open`: a file when it is one
/// or ends in `.toml`, otherwise a name in `dir` or among the built-in scenes),
/// and says so when a scene file replaces a different built-in scene.
pub fn load_scene(arg: &str, dir: Folder) -> anyhow::Result<Scene> {
    let path = Path::new(arg);
    let scene = Scene::open(arg, dir).map_err(|e| match e {
        SceneError::NotFound { .. } | SceneError::ReadDir { .. } => {
            anyhow::Error::new(UsageError(e.to_string()))
        }
        SceneError::Read { .. } if !path.exists() => anyhow::Error::new(UsageError(e.to_string())),
        other => anyhow::Error::new(other),
    })?;
    if let Some(note) = scene.origin_note() {
        eprintln!("{note}");
    }
    Ok(scene)
}

pub fn run(args: &ReferenceArgs) -> anyhow::Result<ExitCode> {
    let outputs = picture_outputs(args.output.as_deref(), args.float.as_deref());
    check_outputs(&outputs, &[Path::new(&args.scene)])?;
    let mut scene = load_scene(&args.scene, super::folder(args.scenes.as_ref(), "scenes"))?;
    if let Some(size) = args.size {
        scene.size = size;
    }
    let refscene =
        ReferenceScene::from_scene(&scene).with_context(|| format!("scene `{}`", scene.name))?;
    super::print_model_warnings(&refscene.model_warnings);
    let start = Instant::now();
    let rendering = reference::render(&refscene).map_err(|e| match e {
        reference::ReferenceError::Size { .. } => anyhow::Error::new(UsageError(e.to_string())),
        other => anyhow::Error::new(other),
    })?;
    let elapsed = start.elapsed();

    let stem = format!("{}-reference", scene.name);
    let png = rendering
        .image
        .write_png(Destination::named_or_picked(args.output.as_deref(), &stem))?;
    if let Some(exr) = &args.float {
        rendering.image.write_exr(exr)?;
    }
    let img = &rendering.image;
    let covered = img.covered.iter().filter(|c| **c).count();
    outln!(
        "{}: {} on {} ({} triangles), {}x{}, {} covered pixels, {:.1} ms -> {}{}",
        scene.name,
        refscene.problem,
        refscene.mesh.name,
        refscene.mesh.triangle_count(),
        img.width,
        img.height,
        covered,
        elapsed.as_secs_f64() * 1e3,
        png.display(),
        args.float
            .as_ref()
            .map(|p| format!(", {}", p.display()))
            .unwrap_or_default()
    );
    let (nan, inf) = img.non_finite_counts();
    if nan + inf > 0 {
        eprintln!("warning: {nan} NaN and {inf} infinite pixels in the simulation");
    }
    if args.verbose {
        outln!("effects the scene names, and evaluations:");
        for effect in Effect::ALL {
            let named = rendering.named.contains(effect);
            let count = rendering.evaluated.get(effect);
            if named || count > 0 {
                outln!("  {:<34} {count}", effect.name());
            }
        }
        let unused: Vec<&str> = Effect::ALL
            .into_iter()
            .filter(|e| rendering.evaluated.get(*e) == 0)
            .map(Effect::name)
            .collect();
        outln!("not evaluated: {}", unused.join(", "));
    }
    Ok(ExitCode::from(exit::OK))
}
