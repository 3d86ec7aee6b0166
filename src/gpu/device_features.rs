//! The optional device extensions shadelab enables where a device offers them.
//!
//! In: a physical device and its extension list. Out: an [`Optional`] saying
//! which of VK_EXT_depth_clip_control, VK_EXT_custom_border_color,
//! VK_EXT_provoking_vertex and VK_EXT_external_memory_host to enable (an
//! extension counts only with its feature supported). Refuses nothing: what is
//! missing is left off.

use ash::vk;
use std::ffi::CStr;

use super::instance::Instance;

/// The optional extensions to enable.
#[derive(Debug, Clone, Copy, Default)]
pub struct Optional {
    pub depth_clip_control: bool,
    pub custom_border_color: bool,
    /// VK_EXT_provoking_vertex with `provokingVertexLast`: GL's convention.
    pub provoking_vertex_last: bool,
    pub host_import: bool,
}

/// Whether `extensions` offers `name`.
pub fn has_extension(extensions: &[vk::ExtensionProperties], name: &CStr) -> bool {
    extensions
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(name))
}

impl Optional {
    /// What `physical` offers; depth clip control only when `want_clip_control`.
    pub fn probe(
        instance: &Instance,
        physical: vk::PhysicalDevice,
        extensions: &[vk::ExtensionProperties],
        want_clip_control: bool,
    ) -> Optional {
        let clip =
            want_clip_control && has_extension(extensions, ash::ext::depth_clip_control::NAME);
        let border = has_extension(extensions, ash::ext::custom_border_color::NAME);
        let provoking = has_extension(extensions, ash::ext::provoking_vertex::NAME);
        let mut clip_features = vk::PhysicalDeviceDepthClipControlFeaturesEXT::default();
        let mut border_features = vk::PhysicalDeviceCustomBorderColorFeaturesEXT::default();
        let mut provoking_features = vk::PhysicalDeviceProvokingVertexFeaturesEXT::default();
        let mut f2 = vk::PhysicalDeviceFeatures2::default();
        if clip {
            f2 = f2.push_next(&mut clip_features);
        }
        if border {
            f2 = f2.push_next(&mut border_features);
        }
        if provoking {
            f2 = f2.push_next(&mut provoking_features);
        }
        // SAFETY: only the feature structs of offered extensions are chained.
        unsafe {
            instance
                .raw
                .get_physical_device_features2(physical, &mut f2)
        };
        Optional {
            depth_clip_control: clip && clip_features.depth_clip_control == vk::TRUE,
            custom_border_color: border && border_features.custom_border_colors == vk::TRUE,
            provoking_vertex_last: provoking
                && provoking_features.provoking_vertex_last == vk::TRUE,
            host_import: has_extension(extensions, ash::ext::external_memory_host::NAME),
        }
    }
}
