//! `shadelab glslang-worker` (hidden): serves glslang jobs on stdin/stdout for
//! the pool in `shadelab::compiler::glslang_worker`, until stdin closes. Not a
//! command for people; it has no flags.

use std::process::ExitCode;

use shadelab::exit;

pub fn run() -> anyhow::Result<ExitCode> {
    shadelab::compiler::glslang_worker::serve::serve_stdio()?;
    Ok(ExitCode::from(exit::OK))
}
