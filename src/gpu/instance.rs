//! The Vulkan instance, with the loader opened at run time.
//!
//! In: whether validation is wanted. Out: an [`Instance`] (Vulkan 1.3) that owns the
//! loader, the `VkInstance` and, with validation, the layer's messenger. Refuses: a
//! machine without a loader ([`GpuError::NoVulkan`]: the message names the Debian
//! packages) and validation without the layer installed.

use ash::vk;
use std::ffi::{c_char, CStr};
use std::sync::Arc;

use super::validation::{self, MessageLog, Messenger};
use super::{vk_check, GpuError};

/// The Vulkan version shadelab asks for: dynamic rendering and synchronization2
/// are core there, which keeps the draw free of render-pass objects.
pub const API_VERSION: u32 = vk::API_VERSION_1_3;

pub struct Instance {
    // Field order is drop order: the messenger goes before the instance is
    // destroyed in `Drop`, the entry (the loader library) after.
    messenger: Option<Messenger>,
    pub raw: ash::Instance,
    pub entry: ash::Entry,
    // Shared by the messenger and the create-info messenger chained into
    // vkCreateInstance (which may also report during vkDestroyInstance, so the
    // log is dropped only after `Drop::drop` has run).
    log: Arc<MessageLog>,
}

impl Instance {
    pub fn new(validation: bool) -> Result<Arc<Self>, GpuError> {
        Self::with_extensions(validation, &[])
    }

    /// An instance with `extra` extensions enabled besides the ones shadelab
    /// needs (the viewer's window-surface extensions).
    pub fn with_extensions(validation: bool, extra: &[&CStr]) -> Result<Arc<Self>, GpuError> {
        // SAFETY: loading the system's libvulkan runs its initialisers; the loader
        // is the library Vulkan applications are meant to load this way.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoVulkan {
            reason: e.to_string(),
        })?;
        // SAFETY: the entry is loaded; the call has no preconditions.
        let version = unsafe { entry.try_enumerate_instance_version() }
            .ok()
            .flatten()
            .unwrap_or(vk::API_VERSION_1_0);
        if version < API_VERSION {
            return Err(GpuError::NoVulkan {
                reason: format!(
                    "the loader offers Vulkan {}.{}, shadelab needs 1.3",
                    vk::api_version_major(version),
                    vk::api_version_minor(version)
                ),
            });
        }

        let log = Arc::new(MessageLog::default());
        let mut layers = Vec::new();
        let mut extensions: Vec<*const c_char> = extra.iter().map(|e| e.as_ptr()).collect();
        if validation {
            // SAFETY: the entry is loaded; the call has no preconditions.
            let available = vk_check(
                unsafe { entry.enumerate_instance_layer_properties() },
                "vkEnumerateInstanceLayerProperties",
                "the instance",
            )?;
            let found = available
                .iter()
                .any(|l| l.layer_name_as_c_str() == Ok(validation::LAYER_NAME));
            if !found {
                return Err(GpuError::NoValidationLayer);
            }
            layers.push(validation::LAYER_NAME.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }

        let app = vk::ApplicationInfo::default()
            .application_name(c"shadelab")
            .application_version(1)
            .engine_name(c"shadelab")
            .api_version(API_VERSION);
        // Chained so that messages emitted while the instance is created and
        // destroyed are collected too.
        let mut create_messenger = validation::messenger_info(&log);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validation {
            info = info.push_next(&mut create_messenger);
        }
        // SAFETY: every pointer in `info` refers to locals that outlive the call;
        // `log`, the messenger's user data, lives in the returned Instance.
        let raw = unsafe { entry.create_instance(&info, None) }.map_err(|result| match result {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => GpuError::NoDevice {
                reason: "vkCreateInstance: no compatible driver".into(),
            },
            result => GpuError::Vk {
                call: "vkCreateInstance",
                what: "the instance".into(),
                result,
            },
        })?;
        let messenger = if validation {
            match Messenger::new(&entry, &raw, log.clone()) {
                Ok(m) => Some(m),
                Err(e) => {
                    // SAFETY: nothing was created from the instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(e);
                }
            }
        } else {
            None
        };
        Ok(Arc::new(Instance {
            messenger,
            raw,
            entry,
            log,
        }))
    }

    pub fn validation(&self) -> bool {
        self.messenger.is_some()
    }

    /// Every warning and error the validation layer reported so far.
    pub fn messages(&self) -> Vec<String> {
        self.log.messages()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.messenger = None;
        // SAFETY: every device holds an Arc of this instance, so none is left; the
        // messenger was destroyed on the line above.
        unsafe { self.raw.destroy_instance(None) };
    }
}
