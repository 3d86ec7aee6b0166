//! What kind of failure an error is. Every library error says its class; the
//! CLI maps classes to exit codes in one table (`cli::exit_code`) and words an
//! internal error as a bug in shadelab. The library names values, never flags.

/// The kinds of failure, from the user's point of view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorClass {
    /// How shadelab was called: a value out of range, an unknown name, two
    /// things that cannot go together.
    Usage,
    /// A file the user gave cannot be used: missing, unreadable, malformed, or
    /// an output that cannot be written.
    Input,
    /// The student's shader: it does not compile, or its draw runs past the
    /// time limit.
    Shader,
    /// The machine: no Vulkan loader or device, a device lost or out of memory,
    /// no display for a window.
    Device,
    /// A bug in shadelab: something it produced or expected did not hold.
    Internal,
}

// Usage and input errors both name a file or a value: "usage" when the command
// line is wrong (a name that matches nothing, a file that does not exist, a
// value out of range), "input" when a file exists but cannot be used.

/// An error that knows its class.
pub trait Classify {
    fn class(&self) -> ErrorClass;
}

impl Classify for crate::UsageError {
    fn class(&self) -> ErrorClass {
        ErrorClass::Usage
    }
}

impl Classify for crate::compiler::CompileFailure {
    fn class(&self) -> ErrorClass {
        ErrorClass::Shader
    }
}

impl Classify for crate::compiler::discover::DiscoverError {
    fn class(&self) -> ErrorClass {
        use crate::compiler::discover::DiscoverError as E;
        match self {
            E::Unreadable { .. } => ErrorClass::Input,
            _ => ErrorClass::Usage,
        }
    }
}

impl Classify for crate::compiler::cache::CacheError {
    fn class(&self) -> ErrorClass {
        ErrorClass::Input
    }
}

impl Classify for crate::gpu::GpuError {
    fn class(&self) -> ErrorClass {
        use crate::gpu::GpuError as E;
        use ash::vk;
        match self {
            E::NoVulkan { .. }
            | E::NoDevice { .. }
            | E::NoValidationLayer
            | E::MissingFeature { .. }
            | E::DeviceLost
            | E::Alloc { .. } => ErrorClass::Device,
            E::Vk { result, .. }
                if matches!(
                    *result,
                    vk::Result::ERROR_OUT_OF_HOST_MEMORY
                        | vk::Result::ERROR_OUT_OF_DEVICE_MEMORY
                        | vk::Result::ERROR_DEVICE_LOST
                        | vk::Result::ERROR_INITIALIZATION_FAILED
                ) =>
            {
                ErrorClass::Device
            }
            E::DeviceIndex { .. }
            | E::BadSize { .. }
            | E::BadMsaa(..)
            | E::UnknownParameter { .. }
            | E::ParameterArity { .. } => ErrorClass::Usage,
            E::Timeout(..) => ErrorClass::Shader,
            E::Vk { .. } | E::BlockLayout { .. } | E::BadSpirv { .. } => ErrorClass::Internal,
        }
    }
}

impl Classify for crate::render::RenderError {
    fn class(&self) -> ErrorClass {
        use crate::render::RenderError as E;
        match self {
            E::Gpu(e) => e.class(),
            E::BadMesh { .. } => ErrorClass::Input,
            E::Output(e) => e.class(),
        }
    }
}

impl Classify for crate::output::OutputError {
    fn class(&self) -> ErrorClass {
        use crate::output::OutputError as E;
        match self {
            E::Refused {
                why: crate::output::Refusal::Unwritable(_),
                ..
            } => ErrorClass::Input,
            E::Refused { .. } | E::IsFolder { .. } => ErrorClass::Usage,
            E::Io { .. } => ErrorClass::Input,
            E::Encode { .. } => ErrorClass::Internal,
        }
    }
}

impl Classify for crate::model::ModelError {
    fn class(&self) -> ErrorClass {
        use crate::model::ModelError as E;
        match self {
            // A name that is neither a built-in nor an existing file is a
            // mistake in the command line, as an unknown shader name is.
            E::GridOutOfRange { .. } | E::NotFound { .. } => ErrorClass::Usage,
            _ => ErrorClass::Input,
        }
    }
}

impl Classify for crate::normal_map::TextureError {
    fn class(&self) -> ErrorClass {
        match self {
            crate::normal_map::TextureError::NotFound { .. } => ErrorClass::Usage,
            _ => ErrorClass::Input,
        }
    }
}

impl Classify for crate::scene::SceneError {
    fn class(&self) -> ErrorClass {
        use crate::scene::SceneError as E;
        match self {
            E::NotFound { .. } | E::Override { .. } => ErrorClass::Usage,
            E::Read { path, .. } if !path.exists() => ErrorClass::Usage,
            // A scenes folder named on the command line that is not there.
            E::ReadDir { dir, .. } if !dir.exists() => ErrorClass::Usage,
            E::Model { source, .. } => source.class(),
            E::NormalMap { source, .. } => source.class(),
            _ => ErrorClass::Input,
        }
    }
}

impl Classify for crate::reference::ReferenceError {
    fn class(&self) -> ErrorClass {
        use crate::reference::ReferenceError as E;
        match self {
            E::Size { .. } | E::UnknownProblem(_) | E::Parameter { .. } => ErrorClass::Usage,
            E::Model(e) => e.class(),
            E::Texture(e) => e.class(),
            E::Output(e) => e.class(),
            E::SizeMismatch { .. } | E::NormalMapSize { .. } | E::Legend(_) => ErrorClass::Internal,
            _ => ErrorClass::Input,
        }
    }
}

impl Classify for crate::compare::CompareError {
    fn class(&self) -> ErrorClass {
        use crate::compare::CompareError as E;
        match self {
            E::Output(e) => e.class(),
            E::BufferSize { .. } => ErrorClass::Internal,
            _ => ErrorClass::Input,
        }
    }
}

impl Classify for crate::scene_accuracy::AccuracyError {
    fn class(&self) -> ErrorClass {
        use crate::scene_accuracy::AccuracyError as E;
        match self {
            E::Reference(e) => e.class(),
            E::Discover(e) => e.class(),
            E::Compile(e) => e.class(),
            E::Render(e) => e.class(),
        }
    }
}

impl Classify for crate::tradeoffs::TradeoffsError {
    fn class(&self) -> ErrorClass {
        use crate::tradeoffs::TradeoffsError as E;
        match self {
            E::Scene(e) => e.class(),
            E::Discover(e) => e.class(),
            E::Compile(e) => e.class(),
            E::Reference(e) => e.class(),
            E::Render(e) => e.class(),
            E::Output(e) => e.class(),
            // A variant file that is not there: a folder named on the command
            // line that lacks it, as a missing file is a usage error.
            E::Variant { path, .. } if !path.exists() => ErrorClass::Usage,
            E::Variant { .. } | E::Write { .. } => ErrorClass::Input,
            E::NoDraws | E::Size { .. } | E::Grid(_) | E::Resolution(_) => ErrorClass::Usage,
        }
    }
}

impl Classify for crate::init::InitError {
    fn class(&self) -> ErrorClass {
        use crate::init::InitError as E;
        match self {
            E::NotAFolder(_) => ErrorClass::Usage,
            E::Output(e) => e.class(),
        }
    }
}

impl Classify for crate::viewer::ViewerError {
    fn class(&self) -> ErrorClass {
        use crate::viewer::ViewerError as E;
        match self {
            E::NoDisplay(_) => ErrorClass::Device,
            E::Swapchain(_) => ErrorClass::Device,
            E::Watch(_) | E::Scene(_) => ErrorClass::Input,
            E::Gpu(e) => e.class(),
            E::Render(e) => e.class(),
            E::Script(_) => ErrorClass::Usage,
            E::NothingDrawn => ErrorClass::Shader,
            E::Validation(_) => ErrorClass::Internal,
        }
    }
}

impl Classify for crate::compiler::glslang_worker::protocol::ProtocolError {
    fn class(&self) -> ErrorClass {
        ErrorClass::Internal
    }
}

impl Classify for crate::compiler::glslang_worker::serve::ServeError {
    fn class(&self) -> ErrorClass {
        ErrorClass::Internal
    }
}

impl Classify for crate::compiler::reflect::ReflectError {
    fn class(&self) -> ErrorClass {
        ErrorClass::Internal
    }
}
