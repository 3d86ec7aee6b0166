//! `spirv-val` on every SPIR-V module the driver produces.
//!
//! In: SPIR-V words. Out: `Ok(())`, or spirv-val's message when the module is
//! invalid for Vulkan 1.0. Refuses nothing itself: a missing or crashing spirv-val
//! is a [`ToolError`] that the driver reports as a warning, never as a failure of
//! the shader.
//!
//! Where it runs: in the glslang worker (SPIRV-Tools linked in, the same
//! validator and options, spirv-val's message format) when there is one and
//! `SHADELAB_SPIRV_VAL` is not set; else one spirv-val process per module.

use std::time::Duration;

use super::glslang::Backend;
use super::glslang_worker::{self, JobKind};
use super::subprocess::{run_tool, ToolError};

/// The program run; `SHADELAB_SPIRV_VAL` overrides it.
pub fn program() -> String {
    std::env::var("SHADELAB_SPIRV_VAL").unwrap_or_else(|_| "spirv-val".to_string())
}

const TIME_LIMIT: Duration = Duration::from_secs(20);

/// The worker pool unless `SHADELAB_SPIRV_VAL` names a spirv-val to run.
pub fn backend() -> Backend<'static> {
    if std::env::var_os("SHADELAB_SPIRV_VAL").is_some() {
        return Backend::Validator;
    }
    glslang_worker::shared().map_or(Backend::Validator, Backend::Worker)
}

/// Validates `words` for the Vulkan 1.0 environment; `Ok(Err(message))` is an
/// invalid module.
pub fn validate(words: &[u32]) -> Result<Result<(), String>, ToolError> {
    validate_with(backend(), words)
}

/// [`validate`] on the given backend (`Validator` means the spirv-val program).
pub fn validate_with(backend: Backend, words: &[u32]) -> Result<Result<(), String>, ToolError> {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    if let Backend::Worker(pool) = backend {
        // The stage tag is not used by a validation.
        let job = glslang_worker::job(JobKind::Validate, &[(super::Stage::Vertex, &bytes)]);
        let out = pool.run(&job)?;
        return Ok(if out.code == 0 {
            Ok(())
        } else {
            Err(out.log.trim().to_string())
        });
    }
    let out = run_tool(
        &program(),
        &["--target-env", "vulkan1.0", "-"],
        None,
        Some(&bytes),
        TIME_LIMIT,
    )?;
    if out.success() {
        Ok(Ok(()))
    } else {
        Ok(Err(out.text().trim().to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_and_invalid_modules_are_told_apart() {
        let text =
            "#version 450\nlayout(location = 0) out vec4 o;\nvoid main() { o = vec4(1.0); }\n";
        let words =
            crate::compiler::naga_path::compile_stage(text, crate::compiler::Stage::Fragment)
                .unwrap();
        match validate(&words) {
            Err(ToolError::Missing { .. }) => {
                eprintln!("note: spirv-val not found, test skipped");
            }
            Err(e) => panic!("{e}"),
            Ok(verdict) => {
                assert_eq!(verdict, Ok(()));
                // A header with a wrong magic number is not SPIR-V.
                let mut broken = words.clone();
                broken[0] = 0xdead_beef;
                assert!(validate(&broken).unwrap().is_err());
            }
        }
    }
}
