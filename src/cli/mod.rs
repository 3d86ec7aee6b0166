//! Command-line flags (clap) and their translation into the library's checked
//! configuration types. The library never sees clap.

mod compare;
mod devices;

use clap::{Parser, Subcommand};
use shadelab::{exit, UsageError};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "shadelab",
    version,
    about = "Compile, check and render GLSL 1.50 lighting shaders"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the framework interface: vertex inputs, uniforms, samplers, outputs.
    List,
    /// Compare two images: exit 0 within tolerance, 1 outside, 2 unreadable or mismatched.
    Compare(compare::CompareArgs),
    /// List the Vulkan devices and which one would be picked.
    Devices(devices::DevicesArgs),
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit::USAGE
            } else {
                exit::OK
            });
        }
    };
    let result = match cli.command {
        Command::List => {
            print!("{}", shadelab::interface::describe());
            Ok(ExitCode::from(exit::OK))
        }
        Command::Compare(args) => compare::run(args),
        Command::Devices(args) => devices::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(exit_code_for(&err))
        }
    }
}

/// The exit code for an error that reached the top.
fn exit_code_for(err: &anyhow::Error) -> u8 {
    use shadelab::gpu::GpuError;
    let no_vulkan =
        |e: &GpuError| matches!(e, GpuError::NoVulkan { .. } | GpuError::NoDevice { .. });
    if err
        .chain()
        .any(|e| e.downcast_ref::<UsageError>().is_some())
    {
        exit::USAGE
    } else if err.chain().any(|e| {
        e.downcast_ref::<GpuError>().is_some_and(no_vulkan)
            || matches!(e.downcast_ref(), Some(shadelab::render::RenderError::Gpu(g)) if no_vulkan(g))
    }) {
        exit::NO_VULKAN
    } else {
        exit::FAILURE
    }
}
