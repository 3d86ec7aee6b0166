//! shadelab: a toolchain and Vulkan runner for GLSL 1.50 lighting shaders.
//!
//! The data goes one way, one module per arrow:
//!
//! ```text
//! GLSL 1.50 text --compiler::adapt--> Vulkan GLSL 450 + source map
//!   --compiler (naga, glslang)--> SPIR-V --compiler::reflect--> PairInterface
//!   --gpu (pipeline, bindings, draw, readback)--> image --compare--> verdict
//! ```
//!
//! Around it: `interface` (the framework contract), `camera` and
//! `framework_values` (the matrices and framework uniform values), `model` (OBJ
//! and built-in meshes), `normal_map`, `picture` and `scene` (what one picture
//! needs), `reference` (the f64 simulation every GPU render can be measured
//! against) with `scene_accuracy` (a render measured against it) and `tradeoffs`
//! (what accuracy costs in GPU time); `bundled` (the files built into the
//! binary), `init` (a student's starting folder), `packages` (the Debian
//! packages shadelab needs); `shader_test` (piglit's `.shader_test`
//! files through the same compile path, drawn on Vulkan); `input` (every file read: regular files within
//! their limits), `output` (every file written) with `interrupt` (what an interrupted
//! run leaves: nothing), `error`
//! (the class of every error), `limits` and `suggest` (one rule each for every
//! command).
#![warn(unsafe_op_in_unsafe_fn)]

pub mod bundled;
pub mod camera;
pub mod compare;
pub mod compiler;
pub mod error;
pub mod framework_values;
pub mod gpu;
pub mod grade;
pub mod heat;
pub mod init;
pub mod input;
pub mod interface;
pub mod interrupt;
pub mod limits;
pub mod model;
pub mod normal_map;
pub mod output;
pub mod packages;
pub mod picture;
pub mod plot;
pub mod reference;
pub mod render;
pub mod scene;
pub mod scene_accuracy;
pub mod shader_test;
pub mod suggest;
pub mod tradeoffs;
pub mod viewer;

pub use error::{Classify, ErrorClass};

/// A mistake in how shadelab was called (bad flag value, unknown name): exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Process exit codes shared by every command.
pub mod exit {
    /// Success; images within tolerance; shaders clean.
    pub const OK: u8 = 0;
    /// Shader errors, images outside tolerance, bad input files.
    pub const FAILURE: u8 = 1;
    /// Usage errors (flags, names), unreadable or mismatched images in `compare`.
    pub const USAGE: u8 = 2;
    /// No Vulkan loader or no device, a device lost, no display for a window.
    pub const NO_VULKAN: u8 = 3;
    /// An internal error: a bug in shadelab.
    pub const INTERNAL: u8 = 4;
    /// Standard output was closed by its reader (`shadelab shader-test |
    /// head -1`): the command ends quietly, with the status a command killed
    /// by SIGPIPE has (128 + 13), as other command-line tools end.
    pub const CLOSED_PIPE: u8 = 141;
}
