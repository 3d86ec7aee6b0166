//! `shadelab tradeoffs`: GPU time and error against the f64 reference for each
//! shading choice (per-vertex or per-pixel Phong, normalising or not, arccos or
//! dot-product Cook-Torrance, MSAA, uv-torus grid, render size).
//!
//! In: an output folder, draws per choice, an image size, the input folders.
//! Out: `DIR/tradeoffs.md` (the table) and `DIR/tradeoffs.png` (error against
//! time), and the table on stdout. Refuses: zero draws or unreadable sizes
//! (exit 2), pairs that do not compile (exit 1), no Vulkan (exit 3).

use super::args::{parse_size, CompileFlags, DeviceFlags};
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
    pub folders: super::SceneFolders,
    #[command(flatten)]
    pub compile: CompileFlags,
    #[command(flatten)]
    pub device: DeviceFlags,
    /// Where the variant fragment shaders are.
    #[arg(long, value_name = "DIR", default_value = "assets/variants")]
    pub variants: PathBuf,
}

pub fn run(args: &TradeoffsArgs) -> anyhow::Result<ExitCode> {
    let config = TradeoffsConfig {
        size: args.size,
        draws: args.draws,
        scenes: args.folders.scenes.clone(),
        shader_dir: args.folders.shader_dir.clone(),
        variants: args.variants.clone(),
        compile: args.compile.options(false),
        ..TradeoffsConfig::new(std::path::Path::new("."))
    };
    config.check().map_err(|e| {
        let flag = match e {
            TradeoffsError::NoDraws => format!("--draws {}", args.draws),
            _ => format!("--size {}x{}", args.size.0, args.size.1),
        };
        anyhow::Error::new(UsageError(format!("{flag}: {e}")))
    })?;
    let mut renderer = Renderer::new(args.device.renderer_options())?;
    let measured = match tradeoffs::measure(&mut renderer, &config) {
        Ok(m) => m,
        Err(TradeoffsError::Compile(failure)) => return Err(failure.into()),
        Err(e @ (TradeoffsError::Scene(_) | TradeoffsError::Discover(_))) => {
            return Err(UsageError(e.to_string()).into())
        }
        Err(e) => return Err(e.into()),
    };
    let (md, png) = measured.write(&args.out)?;
    print!("{}", measured.to_markdown());
    println!("\nwrote {} and {}", md.display(), png.display());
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
