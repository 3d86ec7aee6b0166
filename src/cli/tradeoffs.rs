//! `shadelab tradeoffs`: GPU time and error against the f64 reference for each
//! shading choice (per-vertex or per-pixel Phong, normalising or not, arccos or
//! dot-product Cook-Torrance, MSAA, uv-torus grid, render size).
//!
//! In: an output folder, draws per choice, an image size, the input folders.
//! Out: `DIR/tradeoffs.md` (the table) and `DIR/tradeoffs.png` (error against
//! time), and the table on stdout. Refuses: zero draws or unreadable sizes
//! (exit 2), pairs that do not compile (exit 1), no Vulkan (exit 3).

use super::args::{parse_size, SceneRunFlags};
use clap::Args;
use shadelab::render::Renderer;
use shadelab::tradeoffs::{self, TradeoffsConfig, TradeoffsError};
use shadelab::{exit, UsageError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct TradeoffsArgs {
    /// Where tradeoffs.md and tradeoffs.png go.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Submissions of each recorded draw; the median GPU time is reported.
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub draws: usize,
    /// Image size of every choice but the resolution sweep (128..1024).
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "512x512")]
    pub size: (u32, u32),
    #[command(flatten)]
    pub run: SceneRunFlags,
    /// Where the variant fragment shaders are [default: assets/variants;
    /// where there is no such folder, the built-in ones].
    #[arg(long, value_name = "DIR")]
    pub variants: Option<PathBuf>,
    /// uv-torus grids measured, quads per side [default: 8,16,32,64,128,256,512].
    #[arg(long, value_name = "N,N,...", value_delimiter = ',')]
    pub grids: Option<Vec<u32>>,
    /// The grid of the reference the uv-torus grids are compared with
    /// [default: 1024].
    #[arg(long, value_name = "N")]
    pub reference_grid: Option<u32>,
    /// Square image sides of the resolution sweep [default: 128,256,512,1024].
    #[arg(long, value_name = "N,N,...", value_delimiter = ',')]
    pub resolutions: Option<Vec<u32>>,
}

pub fn run(args: &TradeoffsArgs) -> anyhow::Result<ExitCode> {
    // Before the minutes of measuring: a folder the table cannot be written to.
    shadelab::output::check_outputs(&[shadelab::output::Output::folder("--out", &args.out)], &[])?;
    let defaults = TradeoffsConfig::new(std::path::Path::new("."));
    let config = TradeoffsConfig {
        size: args.size,
        draws: args.draws,
        grids: args.grids.clone().unwrap_or(defaults.grids),
        reference_grid: args.reference_grid.unwrap_or(defaults.reference_grid),
        resolutions: args.resolutions.clone().unwrap_or(defaults.resolutions),
        scenes: args.run.folders.scenes(),
        shader_dir: args.run.folders.shaders(),
        variants: super::folder(args.variants.as_ref(), "assets/variants"),
        compile: args.run.compile.options(false),
    };
    for (folder, what) in [
        (&config.shader_dir, "reference solutions"),
        (&config.variants, "variant shaders"),
    ] {
        if folder.uses_built_in() {
            eprintln!(
                "note: using the built-in {what} (there is no {} folder here)",
                folder.path().display()
            );
        }
    }
    config.check().map_err(|e| {
        let flag = match e {
            TradeoffsError::NoDraws => format!("--draws {}", args.draws),
            TradeoffsError::Grid(_) => "--grids / --reference-grid".to_string(),
            TradeoffsError::Resolution(_) => "--resolutions".to_string(),
            _ => format!("--size {}x{}", args.size.0, args.size.1),
        };
        anyhow::Error::new(UsageError(format!("{flag}: {e}")))
    })?;
    let mut renderer = Renderer::new(args.run.device.renderer_options())?;
    let measured = match tradeoffs::measure(&mut renderer, &config) {
        Ok(m) => m,
        Err(TradeoffsError::Compile(failure)) => return Err(failure.into()),
        Err(e @ (TradeoffsError::Scene(_) | TradeoffsError::Discover(_))) => {
            return Err(UsageError(e.to_string()).into())
        }
        Err(e) => return Err(e.into()),
    };
    let (md, png) = measured.write(&args.out)?;
    out!("{}", measured.to_markdown());
    outln!("\nwrote {} and {}", md.display(), png.display());
    let messages = renderer.validation_messages();
    if !messages.is_empty() {
        eprintln!("{} validation messages:", messages.len());
        for m in &messages {
            eprintln!("  {m}");
        }
        return Ok(ExitCode::from(exit::FAILURE));
    }
    Ok(ExitCode::SUCCESS)
}
