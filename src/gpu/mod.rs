//! The Vulkan back end: instance, device, memory, the offscreen target, the
//! pipeline built from a compiled pair, uniform upload, the draw and the readback.
//!
//! In: a [`crate::compiler::CompiledPair`] (SPIR-V + reflected interface), a
//! [`crate::model::Mesh`] and the frame's values. Out: GPU objects and the image
//! read back as f32. Refuses: a machine without a Vulkan loader or device
//! ([`GpuError::NoVulkan`], exit code 3), sizes beyond the device's limits,
//! unknown user parameters, a draw that does not finish in time.
//!
//! # Ownership
//! - [`instance::Instance`] owns the loader, the `VkInstance` and the validation
//!   messenger. [`device::Device`] holds an `Arc<Instance>`; every other wrapper
//!   (buffer, image, pipeline, cache, query pool) holds an `Arc<Device>`, owns exactly
//!   one raw handle (plus its memory) and destroys it in `Drop`. So a device always
//!   outlives what was made from it and the instance outlives the device.
//! - The device waits idle before it is destroyed. After a fence timeout the GPU
//!   may still be running the shader: the device is then marked lost and
//!   everything that might still be in use is leaked on purpose (see
//!   `Device::mark_lost`), because destroying objects the driver still runs on, or
//!   waiting for a shader that never ends, is worse than leaking at exit.
//! - Memory comes from one `gpu_allocator::vulkan::Allocator` owned by the device.
//! - Every object is named through debug utils when validation is on, so a
//!   validation message says which buffer or image it is about.

pub mod buffer;
pub mod commands;
pub mod descriptors;
pub mod device;
pub mod device_features;
pub mod gl_texture;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod pipeline_cache;
pub mod readback;
pub mod target;
pub mod texture;
pub mod timing;
pub mod uniforms;
pub mod validation;

use ash::vk;
use std::time::Duration;

/// Everything that can go wrong in the Vulkan back end.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no Vulkan loader could be opened ({reason}); install the Debian packages \
         libvulkan1 and mesa-vulkan-drivers (lavapipe, a CPU Vulkan driver), \
         `shadelab setup` lists what is missing"
    )]
    NoVulkan { reason: String },
    #[error(
        "the Vulkan loader found no usable device ({reason}); install \
         mesa-vulkan-drivers for lavapipe (`shadelab setup` lists what is missing) or a GPU driver"
    )]
    NoDevice { reason: String },
    #[error(
        "there is no Vulkan device {index}: there are {count} (0..{count}); see `shadelab devices`"
    )]
    DeviceIndex { index: usize, count: usize },
    #[error(
        "validation was asked for but the layer VK_LAYER_KHRONOS_validation is not \
         installed; install the Debian package vulkan-validationlayers (`shadelab setup` lists what is missing)"
    )]
    NoValidationLayer,
    #[error("device '{device}' lacks {what}, which shadelab needs")]
    MissingFeature { device: String, what: String },
    #[error("{call} failed for {what}: {result}")]
    Vk {
        call: &'static str,
        what: String,
        result: vk::Result,
    },
    #[error("allocating {size} bytes of GPU memory for {what} failed: {source}")]
    Alloc {
        what: String,
        size: u64,
        source: gpu_allocator::AllocationError,
    },
    #[error("image size {width}x{height}: {reason}")]
    BadSize {
        width: u32,
        height: u32,
        reason: String,
    },
    #[error("{0} samples per pixel: the device offers {1}")]
    BadMsaa(u32, String),
    #[error("{}", timeout_words(*.0, .1.as_ref()))]
    Timeout(Duration, Option<DrawWork>),
    #[error("the GPU device was lost after an earlier timeout; start a new renderer")]
    DeviceLost,
    #[error("the shader has no user parameter `{name}`; {available}")]
    UnknownParameter { name: String, available: String },
    #[error("user parameter `{name}`: expected {expected} value(s) for a {ty} (or one, for every component of a vector), got {got}")]
    ParameterArity {
        name: String,
        ty: String,
        expected: usize,
        got: usize,
    },
    #[error("uniform '{name}' at offset {offset} ({ty}) does not fit the {size}-byte block")]
    BlockLayout {
        name: String,
        ty: String,
        offset: u32,
        size: u32,
    },
    #[error("SPIR-V of the {stage} shader: {reason}")]
    BadSpirv { stage: &'static str, reason: String },
}

impl GpuError {
    /// Whether this error left the device abandoned (a draw past the fence limit,
    /// or a device already lost by one): nothing more can run on it, so whoever
    /// drew with it makes a fresh one (`grade`, `shader-test`, the viewer).
    pub fn abandons_device(&self) -> bool {
        matches!(self, GpuError::Timeout(..) | GpuError::DeviceLost)
    }

    /// A timeout said with the work it cut short.
    pub fn of_work(self, work: DrawWork) -> GpuError {
        match self {
            GpuError::Timeout(limit, None) => GpuError::Timeout(limit, Some(work)),
            other => other,
        }
    }
}

/// What a draw was asked to do: said when it runs past the time limit, so a
/// large picture is not taken for an endless loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawWork {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub triangles: usize,
}

fn timeout_words(limit: Duration, work: Option<&DrawWork>) -> String {
    match work {
        Some(w) => {
            let samples = if w.samples > 1 {
                format!(", {} samples a pixel", w.samples)
            } else {
                String::new()
            };
            format!(
                "the time limit was reached: the draw of {} triangles at {}x{}{samples} did not \
                 finish within {limit:?} (--timeout), and the GPU was abandoned; a picture or \
                 model that large may need a longer --timeout, else the shader loops without end",
                w.triangles, w.width, w.height
            )
        }
        None => format!(
            "the draw did not finish within {limit:?}, the time limit (--timeout; an endless \
             loop in the shader?), and the GPU was abandoned"
        ),
    }
}

/// The one mapper from `vk::Result` to [`GpuError`]: keeps which call failed and
/// for which object.
pub(crate) fn vk_check<T>(
    result: Result<T, vk::Result>,
    call: &'static str,
    what: impl Into<String>,
) -> Result<T, GpuError> {
    result.map_err(|result| vk_error(result, call, what))
}

/// The error of a failed call, as [`vk_check`] makes it.
pub(crate) fn vk_error(
    result: vk::Result,
    call: &'static str,
    what: impl Into<String>,
) -> GpuError {
    match result {
        // Whichever call reports it, a lost device is the one error every
        // caller recognises (`abandons_device`): nothing more runs on it.
        vk::Result::ERROR_DEVICE_LOST => GpuError::DeviceLost,
        result => GpuError::Vk {
            call,
            what: what.into(),
            result,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lost_device_is_recognised_from_any_call() {
        let e = vk_check::<()>(Err(vk::Result::ERROR_DEVICE_LOST), "vkQueueSubmit", "draw");
        assert!(matches!(e, Err(GpuError::DeviceLost)));
        assert!(e.unwrap_err().abandons_device());
        let other = vk_error(
            vk::Result::ERROR_OUT_OF_HOST_MEMORY,
            "vkCreateBuffer",
            "vertices",
        );
        assert!(matches!(other, GpuError::Vk { .. }) && !other.abandons_device());
    }

    #[test]
    fn no_vulkan_names_the_packages_and_the_setup_tool() {
        let msg = GpuError::NoVulkan {
            reason: "libvulkan.so.1: cannot open shared object file".into(),
        }
        .to_string();
        for needle in [
            "libvulkan1",
            "mesa-vulkan-drivers",
            "shadelab setup",
            "libvulkan.so.1",
        ] {
            assert!(msg.contains(needle), "{msg}");
        }
    }

    #[test]
    fn vk_errors_keep_the_call_and_the_object() {
        let err = vk_check::<()>(
            Err(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY),
            "vkCreateImage",
            "colour target",
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("vkCreateImage") && err.contains("colour target"),
            "{err}"
        );
    }
}
