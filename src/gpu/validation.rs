//! The validation layer and the debug-utils messenger that collects what it says.
//!
//! In: an instance created with `VK_LAYER_KHRONOS_validation` and
//! `VK_EXT_debug_utils`. Out: a [`MessageLog`] holding every warning and error the
//! layer or driver reported, so tests can fail on any of them instead of letting
//! them scroll past. Info and verbose messages are not kept.

use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::{Arc, Mutex};

use super::{vk_check, GpuError};

pub const LAYER_NAME: &CStr = c"VK_LAYER_KHRONOS_validation";

/// The messages collected so far; shared between the messenger callback and the
/// renderer that reports them.
#[derive(Debug, Default)]
pub struct MessageLog {
    messages: Mutex<Vec<String>>,
}

impl MessageLog {
    pub fn messages(&self) -> Vec<String> {
        self.lock().clone()
    }

    fn push(&self, message: String) {
        self.lock().push(message);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<String>> {
        // A panic while holding the lock cannot leave the Vec half-written, so a
        // poisoned lock still holds valid messages.
        self.messages.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The severities and kinds that are collected.
pub fn messenger_info(log: &Arc<MessageLog>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(collect))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

/// The messenger: owns the `VkDebugUtilsMessengerEXT` and keeps the log alive for
/// as long as the callback may run.
pub struct Messenger {
    loader: ash::ext::debug_utils::Instance,
    raw: vk::DebugUtilsMessengerEXT,
    // The callback's user data points into this Arc; it must outlive `raw`.
    _log: Arc<MessageLog>,
}

impl Messenger {
    pub fn new(
        entry: &ash::Entry,
        instance: &ash::Instance,
        log: Arc<MessageLog>,
    ) -> Result<Self, GpuError> {
        let loader = ash::ext::debug_utils::Instance::new(entry, instance);
        let info = messenger_info(&log);
        // SAFETY: the instance was created with VK_EXT_debug_utils enabled, and the
        // user-data pointer stays valid because `log` is stored beside `raw`.
        let raw = vk_check(
            unsafe { loader.create_debug_utils_messenger(&info, None) },
            "vkCreateDebugUtilsMessengerEXT",
            "the validation messenger",
        )?;
        Ok(Messenger {
            loader,
            raw,
            _log: log,
        })
    }
}

impl Drop for Messenger {
    fn drop(&mut self) {
        // SAFETY: `raw` was created from `loader` and is destroyed once, before the
        // instance (the instance wrapper drops the messenger first).
        unsafe { self.loader.destroy_debug_utils_messenger(self.raw, None) };
    }
}

/// Appends warnings and errors to the [`MessageLog`] behind `user_data`.
unsafe extern "system" fn collect(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    if data.is_null() || user_data.is_null() {
        return vk::FALSE;
    }
    // SAFETY: the layer passes a valid callback-data struct for the duration of the
    // call, and `user_data` is the `Arc<MessageLog>` pointer kept alive by the
    // messenger (or by the instance for messages during vkCreateInstance).
    let (data, log) = unsafe { (&*data, &*(user_data as *const MessageLog)) };
    // SAFETY: p_message is null or a NUL-terminated string valid during the call.
    let text = unsafe { data.message_as_c_str() }
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    let level = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        "error"
    } else {
        "warning"
    };
    log.push(format!("{level}: {text}"));
    vk::FALSE
}
