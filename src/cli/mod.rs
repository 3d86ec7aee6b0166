//! Command-line flags (clap) and their translation into the library's checked
//! configuration types. The library never sees clap.

mod compare;
mod view;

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
    /// Open the interactive viewer: live reload, camera, light, parameters.
    View(Box<view::ViewArgs>),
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
        Command::View(args) => view::run(&args),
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
    if err
        .chain()
        .any(|e| e.downcast_ref::<UsageError>().is_some())
    {
        exit::USAGE
    } else {
        exit::FAILURE
    }
}
