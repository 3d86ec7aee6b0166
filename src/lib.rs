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
//! Around it: `interface` (the framework contract), `camera` and `frame` (the
//! matrices and framework uniform values), `model` (OBJ and built-in meshes),
//! `texture` (normal maps), `scene` (what one picture needs), and `reference` (the
//! f64 simulation every GPU render can be measured against) with `accuracy` (a
//! render measured against it) and `tradeoffs` (what accuracy costs in GPU time).
#![warn(unsafe_op_in_unsafe_fn)]

pub mod accuracy;
pub mod camera;
pub mod compare;
pub mod compiler;
pub mod error;
pub mod frame;
pub mod gpu;
pub mod interface;
pub mod limits;
pub mod model;
pub mod output;
pub mod picture;
pub mod reference;
pub mod render;
pub mod scene;
pub mod suggest;
pub mod texture;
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
}
