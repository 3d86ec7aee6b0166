//! The logical device: which physical device is picked and why, the graphics
//! queue, the memory allocator and object naming.
//!
//! In: an [`Instance`] and an optional `--device N`. Out: an `Arc<Device>` every
//! other wrapper holds. The choice prefers discrete > integrated > virtual > CPU
//! among devices that can run shadelab (Vulkan 1.3 with dynamic rendering and
//! synchronization2, a graphics queue); an index overrides it. Refuses: no usable
//! device, an index out of range or naming an unusable device. Optional
//! extensions are enabled where offered: VK_EXT_depth_clip_control (OpenGL's
//! depth range), VK_EXT_custom_border_color (GL's border colours),
//! VK_EXT_provoking_vertex (GL's flat values from the last vertex) and
//! VK_EXT_external_memory_host (readback without a copy); `device_features`
//! probes them.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, Allocator, AllocatorCreateDesc};
use serde::Serialize;
use std::ffi::{CStr, CString};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use super::device_features::{has_extension, Optional};
use super::instance::{Instance, API_VERSION};
use super::{vk_check, GpuError};

/// The kind of a physical device, in the order of preference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    Discrete,
    Integrated,
    Virtual,
    Cpu,
    Other,
}

impl DeviceKind {
    pub fn from_vk(ty: vk::PhysicalDeviceType) -> Self {
        match ty {
            vk::PhysicalDeviceType::DISCRETE_GPU => DeviceKind::Discrete,
            vk::PhysicalDeviceType::INTEGRATED_GPU => DeviceKind::Integrated,
            vk::PhysicalDeviceType::VIRTUAL_GPU => DeviceKind::Virtual,
            vk::PhysicalDeviceType::CPU => DeviceKind::Cpu,
            _ => DeviceKind::Other,
        }
    }

    /// Higher is preferred.
    pub fn score(self) -> u32 {
        match self {
            DeviceKind::Discrete => 4,
            DeviceKind::Integrated => 3,
            DeviceKind::Virtual => 2,
            DeviceKind::Cpu => 1,
            DeviceKind::Other => 0,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            DeviceKind::Discrete => "discrete GPU",
            DeviceKind::Integrated => "integrated GPU",
            DeviceKind::Virtual => "virtual GPU",
            DeviceKind::Cpu => "CPU",
            DeviceKind::Other => "other",
        }
    }
}

/// What `shadelab devices` shows about one physical device.
#[derive(Debug, Clone, Serialize)]
pub struct DeviceSummary {
    pub index: usize,
    pub name: String,
    pub kind: DeviceKind,
    pub api_version: String,
    /// `None` when the device can run shadelab, else why not.
    pub unusable: Option<String>,
}

/// The picked device and the reason, for `--verbose`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Choice {
    pub index: usize,
    pub reason: String,
}

/// Picks a device: the override when given (it must be usable), else the best
/// kind, the lowest index among equals.
pub fn choose(devices: &[DeviceSummary], index: Option<usize>) -> Result<Choice, GpuError> {
    if let Some(index) = index {
        let d = devices.get(index).ok_or(GpuError::DeviceIndex {
            index,
            count: devices.len(),
        })?;
        if let Some(why) = &d.unusable {
            return Err(GpuError::NoDevice {
                reason: format!("device {index} ('{}') cannot be used: {why}", d.name),
            });
        }
        return Ok(Choice {
            index,
            reason: format!(
                "device {index} '{}' ({}), chosen by index",
                d.name,
                d.kind.describe()
            ),
        });
    }
    let best = devices
        .iter()
        .filter(|d| d.unusable.is_none())
        .min_by_key(|d| (std::cmp::Reverse(d.kind.score()), d.index))
        .ok_or_else(|| GpuError::NoDevice {
            reason: if devices.is_empty() {
                "no physical devices".into()
            } else {
                devices
                    .iter()
                    .map(|d| format!("'{}': {}", d.name, d.unusable.as_deref().unwrap_or("")))
                    .collect::<Vec<_>>()
                    .join("; ")
            },
        })?;
    let others = devices.iter().filter(|d| d.index != best.index).count();
    Ok(Choice {
        index: best.index,
        reason: format!(
            "device {} '{}' ({}): the most preferred kind (discrete > integrated > virtual > CPU) of {} usable device(s){}",
            best.index,
            best.name,
            best.kind.describe(),
            devices.iter().filter(|d| d.unusable.is_none()).count(),
            if others > 0 { "; another can be chosen by index" } else { "" }
        ),
    })
}

/// Lists the physical devices with what makes them usable or not.
pub fn list(instance: &Instance) -> Result<Vec<(vk::PhysicalDevice, DeviceSummary)>, GpuError> {
    // SAFETY: the instance is alive for the call.
    let physical = vk_check(
        unsafe { instance.raw.enumerate_physical_devices() },
        "vkEnumeratePhysicalDevices",
        "the instance",
    )?;
    Ok(physical
        .into_iter()
        .enumerate()
        .map(|(index, pd)| {
            // SAFETY: `pd` came from this instance.
            let props = unsafe { instance.raw.get_physical_device_properties(pd) };
            let name = props
                .device_name_as_c_str()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|_| format!("device {index}"));
            let unusable = why_unusable(instance, pd, &props);
            (
                pd,
                DeviceSummary {
                    index,
                    name,
                    kind: DeviceKind::from_vk(props.device_type),
                    api_version: format!(
                        "{}.{}.{}",
                        vk::api_version_major(props.api_version),
                        vk::api_version_minor(props.api_version),
                        vk::api_version_patch(props.api_version)
                    ),
                    unusable,
                },
            )
        })
        .collect())
}

fn why_unusable(
    instance: &Instance,
    pd: vk::PhysicalDevice,
    props: &vk::PhysicalDeviceProperties,
) -> Option<String> {
    if props.api_version < API_VERSION {
        return Some("Vulkan 1.3 is needed".into());
    }
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
    // SAFETY: `pd` came from this instance and the device supports 1.3.
    unsafe { instance.raw.get_physical_device_features2(pd, &mut f2) };
    if f13.dynamic_rendering == vk::FALSE
        || f13.synchronization2 == vk::FALSE
        || f13.maintenance4 == vk::FALSE
    {
        return Some("dynamic rendering, synchronization2 and maintenance4 are needed".into());
    }
    if graphics_queue_family(instance, pd).is_none() {
        return Some("no graphics queue".into());
    }
    None
}

fn graphics_queue_family(instance: &Instance, pd: vk::PhysicalDevice) -> Option<u32> {
    // SAFETY: `pd` came from this instance.
    let families = unsafe { instance.raw.get_physical_device_queue_family_properties(pd) };
    families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .map(|i| i as u32)
}

/// What the renderer needs to know about the device's limits.
#[derive(Debug, Clone)]
pub struct DeviceLimits {
    pub max_image_dimension_2d: u32,
    pub color_samples: vk::SampleCountFlags,
    pub depth_samples: vk::SampleCountFlags,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f64,
    /// 0 when the graphics queue has no timestamps.
    pub timestamp_valid_bits: u32,
}

/// Importing host memory as device memory (VK_EXT_external_memory_host).
pub struct HostImport {
    pub functions: ash::ext::external_memory_host::Device,
    /// Imported pointers and sizes are multiples of this.
    pub alignment: u64,
}

pub struct Device {
    // Field order is drop order after `Drop::drop`: the allocator is emptied there,
    // then the instance Arc is released last.
    allocator: Mutex<Option<Allocator>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    pub raw: ash::Device,
    pub physical: vk::PhysicalDevice,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub summary: DeviceSummary,
    pub choice: Choice,
    pub limits: DeviceLimits,
    /// VK_EXT_depth_clip_control is enabled: pipelines take OpenGL's [-w, w] depth
    /// directly (negativeOneToOne) instead of a fixed-up projection.
    pub depth_clip_control: bool,
    /// VK_EXT_custom_border_color is enabled: samplers take any border colour.
    pub custom_border_color: bool,
    /// VK_EXT_provoking_vertex is enabled: a pipeline may take its flat values
    /// from a primitive's last vertex, as GL does.
    pub provoking_vertex_last: bool,
    /// `fillModeNonSolid` is enabled: polygons may be drawn as lines or points.
    pub fill_mode_non_solid: bool,
    /// VK_EXT_external_memory_host, where offered: the readback copies straight
    /// into the pixels' own memory instead of a buffer they are copied out of.
    pub host_import: Option<HostImport>,
    lost: AtomicBool,
    pub instance: Arc<Instance>,
}

/// gpu-allocator on the new device; on failure the device, which nothing was
/// made from yet, is destroyed.
fn new_allocator(
    instance: &Instance,
    raw: &ash::Device,
    physical: vk::PhysicalDevice,
) -> Result<Allocator, GpuError> {
    Allocator::new(&AllocatorCreateDesc {
        instance: instance.raw.clone(),
        device: raw.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: Default::default(),
    })
    .map_err(|source| {
        // SAFETY: nothing was created from the device yet.
        unsafe { raw.destroy_device(None) };
        GpuError::Alloc {
            what: "the allocator".into(),
            size: 0,
            source,
        }
    })
}

/// The core features enabled, each where `physical` has it:
/// `shaderClipDistance` (user clip planes), `geometryShader` (the capability a
/// fragment shader reading `gl_PrimitiveID` declares) and `fillModeNonSolid`
/// (GL's line and point polygon modes).
fn core_features(instance: &Instance, physical: vk::PhysicalDevice) -> vk::PhysicalDeviceFeatures {
    // SAFETY: `physical` came from this instance.
    let supported = unsafe { instance.raw.get_physical_device_features(physical) };
    vk::PhysicalDeviceFeatures::default()
        .shader_clip_distance(supported.shader_clip_distance == vk::TRUE)
        .geometry_shader(supported.geometry_shader == vk::TRUE)
        .fill_mode_non_solid(supported.fill_mode_non_solid == vk::TRUE)
}

/// The logical device: one graphics queue in `queue_family`, Vulkan 1.3's
/// dynamic rendering and synchronization2, the `core` features
/// ([`core_features`]), the `extra` extensions and the optional ones chosen.
fn create_device(
    instance: &Instance,
    physical: vk::PhysicalDevice,
    queue_family: u32,
    extra: &[&CStr],
    optional: Optional,
    core: &vk::PhysicalDeviceFeatures,
    name: &str,
) -> Result<ash::Device, GpuError> {
    let priorities = [1.0f32];
    let queue_info = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(queue_family)
        .queue_priorities(&priorities)];
    let mut ext_names: Vec<*const std::ffi::c_char> = extra.iter().map(|e| e.as_ptr()).collect();
    // maintenance4 (required of every Vulkan 1.3 device): a vertex output the
    // fragment stage does not read is legal in GL and, with it, in Vulkan too.
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true)
        .maintenance4(true);
    let mut clip_enable =
        vk::PhysicalDeviceDepthClipControlFeaturesEXT::default().depth_clip_control(true);
    let mut border_enable =
        vk::PhysicalDeviceCustomBorderColorFeaturesEXT::default().custom_border_colors(true);
    let mut provoking_enable =
        vk::PhysicalDeviceProvokingVertexFeaturesEXT::default().provoking_vertex_last(true);
    let mut info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queue_info)
        .enabled_features(core)
        .push_next(&mut f13);
    if optional.depth_clip_control {
        ext_names.push(ash::ext::depth_clip_control::NAME.as_ptr());
        info = info.push_next(&mut clip_enable);
    }
    if optional.custom_border_color {
        ext_names.push(ash::ext::custom_border_color::NAME.as_ptr());
        info = info.push_next(&mut border_enable);
    }
    if optional.provoking_vertex_last {
        ext_names.push(ash::ext::provoking_vertex::NAME.as_ptr());
        info = info.push_next(&mut provoking_enable);
    }
    if optional.host_import {
        ext_names.push(ash::ext::external_memory_host::NAME.as_ptr());
    }
    let info = info.enabled_extension_names(&ext_names);
    // SAFETY: the features and extensions asked for were checked by the caller
    // (`why_unusable`, the extension list); pointers outlive the call.
    vk_check(
        unsafe { instance.raw.create_device(physical, &info, None) },
        "vkCreateDevice",
        name,
    )
}

impl DeviceLimits {
    /// The limits of a device with these properties, using the queue family `queue`.
    fn new(props: &vk::PhysicalDeviceProperties, queue: &vk::QueueFamilyProperties) -> Self {
        DeviceLimits {
            max_image_dimension_2d: props.limits.max_image_dimension2_d,
            color_samples: props.limits.framebuffer_color_sample_counts,
            depth_samples: props.limits.framebuffer_depth_sample_counts,
            timestamp_period: props.limits.timestamp_period as f64,
            timestamp_valid_bits: queue.timestamp_valid_bits,
        }
    }
}

impl HostImport {
    /// VK_EXT_external_memory_host's functions and the alignment it needs.
    fn new(instance: &Instance, physical: vk::PhysicalDevice, raw: &ash::Device) -> HostImport {
        let mut host_props = vk::PhysicalDeviceExternalMemoryHostPropertiesEXT::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut host_props);
        // SAFETY: the extension is offered (the caller checked), so its
        // properties struct may be chained.
        unsafe {
            instance
                .raw
                .get_physical_device_properties2(physical, &mut props2)
        };
        HostImport {
            functions: ash::ext::external_memory_host::Device::new(&instance.raw, raw),
            alignment: host_props.min_imported_host_pointer_alignment.max(1),
        }
    }
}

impl Device {
    /// `depth_clip_control: false` leaves VK_EXT_depth_clip_control off even where
    /// the device offers it (the projection fix-up is used instead).
    pub fn new(
        instance: Arc<Instance>,
        index: Option<usize>,
        depth_clip_control: bool,
    ) -> Result<Arc<Self>, GpuError> {
        Self::with_extensions(instance, index, depth_clip_control, &[])
    }

    /// A device with `extra` extensions enabled besides the ones shadelab needs
    /// (the viewer's VK_KHR_swapchain); a device that lacks one is refused.
    pub fn with_extensions(
        instance: Arc<Instance>,
        index: Option<usize>,
        depth_clip_control: bool,
        extra: &[&CStr],
    ) -> Result<Arc<Self>, GpuError> {
        let wanted_clip_control = depth_clip_control;
        let devices = list(&instance)?;
        let summaries: Vec<DeviceSummary> = devices.iter().map(|(_, s)| s.clone()).collect();
        let choice = choose(&summaries, index)?;
        let (physical, summary) = devices[choice.index].clone();
        let queue_family =
            graphics_queue_family(&instance, physical).ok_or_else(|| GpuError::NoDevice {
                reason: "no graphics queue".into(),
            })?;

        // SAFETY: `physical` came from this instance.
        let (props, extensions, families) = unsafe {
            (
                instance.raw.get_physical_device_properties(physical),
                instance
                    .raw
                    .enumerate_device_extension_properties(physical)
                    .unwrap_or_default(),
                instance
                    .raw
                    .get_physical_device_queue_family_properties(physical),
            )
        };
        let optional = Optional::probe(&instance, physical, &extensions, wanted_clip_control);

        if let Some(missing) = extra.iter().find(|want| !has_extension(&extensions, want)) {
            return Err(GpuError::MissingFeature {
                device: summary.name.clone(),
                what: missing.to_string_lossy().into_owned(),
            });
        }
        let core = core_features(&instance, physical);
        let raw = create_device(
            &instance,
            physical,
            queue_family,
            extra,
            optional,
            &core,
            &summary.name,
        )?;
        // SAFETY: one queue was created in `queue_family`.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };

        let allocator = new_allocator(&instance, &raw, physical)?;
        let host_import = optional
            .host_import
            .then(|| HostImport::new(&instance, physical, &raw));
        let debug_utils = instance
            .validation()
            .then(|| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let limits = DeviceLimits::new(&props, &families[queue_family as usize]);
        let fill_mode_non_solid = core.fill_mode_non_solid == vk::TRUE;
        let device = Arc::new(Device {
            allocator: Mutex::new(Some(allocator)),
            debug_utils,
            raw,
            physical,
            queue,
            queue_family,
            summary,
            choice,
            limits,
            depth_clip_control: optional.depth_clip_control,
            custom_border_color: optional.custom_border_color,
            provoking_vertex_last: optional.provoking_vertex_last,
            fill_mode_non_solid,
            host_import,
            lost: AtomicBool::new(false),
            instance,
        });
        device.set_name(device.queue, "graphics queue");
        Ok(device)
    }

    /// Names a Vulkan object for validation messages; a no-op without validation.
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(name) = CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: `handle` is a live object of this device; naming has no other
        // effect, so a failure is ignored.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }

    pub fn allocate(&self, desc: &AllocationCreateDesc<'_>) -> Result<Allocation, GpuError> {
        let mut guard = self.allocator.lock().unwrap_or_else(|p| p.into_inner());
        let allocator = guard.as_mut().ok_or(GpuError::DeviceLost)?;
        allocator.allocate(desc).map_err(|source| GpuError::Alloc {
            what: desc.name.to_string(),
            size: desc.requirements.size,
            source,
        })
    }

    pub fn free(&self, allocation: Allocation) {
        let mut guard = self.allocator.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(allocator) = guard.as_mut() {
            // Freeing can only fail for an allocation of another allocator.
            let _ = allocator.free(allocation);
        }
    }

    /// Marks the device as abandoned after a fence timeout: from now on nothing is
    /// waited for or destroyed, because the GPU may still run the shader.
    pub fn mark_lost(&self) {
        self.lost.store(true, Ordering::SeqCst);
    }

    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::SeqCst)
    }

    /// What a dropped object owns, given back: `destroy` gets the raw device to
    /// destroy its handles, then `allocation` returns to the allocator. On a lost
    /// device neither happens, since the GPU may still be using them (the
    /// device's own drop leaks everything then).
    pub fn release(&self, allocation: Option<Allocation>, destroy: impl FnOnce(&ash::Device)) {
        if self.is_lost() {
            return;
        }
        destroy(&self.raw);
        if let Some(a) = allocation {
            self.free(a);
        }
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        if self.is_lost() {
            // Leak the device, its memory and the instance: waiting would hang and
            // destroying objects the driver still runs on could crash the process.
            if let Ok(mut a) = self.allocator.lock() {
                std::mem::forget(a.take());
            }
            std::mem::forget(self.instance.clone());
            return;
        }
        // SAFETY: every wrapper made from this device holds an Arc of it, so all of
        // them are gone; waiting idle first makes destruction safe.
        unsafe {
            let _ = self.raw.device_wait_idle();
        }
        if let Ok(mut a) = self.allocator.lock() {
            drop(a.take());
        }
        // SAFETY: the allocator (which frees its memory blocks) is gone and no child
        // object is left.
        unsafe { self.raw.destroy_device(None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dev(index: usize, kind: DeviceKind, usable: bool) -> DeviceSummary {
        DeviceSummary {
            index,
            name: format!("d{index}"),
            kind,
            api_version: "1.3.0".into(),
            unusable: (!usable).then(|| "too old".into()),
        }
    }

    #[test]
    fn discrete_beats_integrated_beats_virtual_beats_cpu() {
        let all = [
            dev(0, DeviceKind::Cpu, true),
            dev(1, DeviceKind::Virtual, true),
            dev(2, DeviceKind::Integrated, true),
            dev(3, DeviceKind::Discrete, true),
        ];
        assert_eq!(choose(&all, None).unwrap().index, 3);
        assert_eq!(choose(&all[..3], None).unwrap().index, 2);
        assert_eq!(choose(&all[..2], None).unwrap().index, 1);
        assert_eq!(choose(&all[..1], None).unwrap().index, 0);
    }

    #[test]
    fn unusable_devices_are_skipped_and_equals_keep_the_lower_index() {
        let all = [
            dev(0, DeviceKind::Discrete, false),
            dev(1, DeviceKind::Cpu, true),
            dev(2, DeviceKind::Cpu, true),
        ];
        let c = choose(&all, None).unwrap();
        assert_eq!(c.index, 1);
        assert!(c.reason.contains("CPU"), "{}", c.reason);
    }

    #[test]
    fn an_index_overrides_the_preference() {
        let all = [
            dev(0, DeviceKind::Discrete, true),
            dev(1, DeviceKind::Cpu, true),
        ];
        let c = choose(&all, Some(1)).unwrap();
        assert_eq!(c.index, 1);
        assert!(c.reason.contains("chosen by index"));
    }

    #[test]
    fn bad_indices_and_no_usable_device_are_errors() {
        let all = [dev(0, DeviceKind::Discrete, false)];
        assert!(matches!(
            choose(&all, Some(5)),
            Err(GpuError::DeviceIndex { index: 5, count: 1 })
        ));
        assert!(matches!(
            choose(&all, Some(0)),
            Err(GpuError::NoDevice { .. })
        ));
        let err = choose(&all, None).unwrap_err().to_string();
        assert!(
            err.contains("too old") && err.contains("mesa-vulkan-drivers"),
            "{err}"
        );
        assert!(matches!(choose(&[], None), Err(GpuError::NoDevice { .. })));
    }
}
