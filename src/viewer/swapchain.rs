//! The window's surface and swapchain, and the per-frame acquire / submit /
//! present cycle.
//!
//! In: a window (raw-window-handle), the Vulkan instance and device the runner
//! made (with [`instance_extensions`] and [`DEVICE_EXTENSIONS`] enabled) and the
//! window's size. Out: a [`Swapchain`] of UNORM images the finished frame is
//! copied into, presented FIFO (vsync) unless asked otherwise. A zero-sized
//! window (minimised) has no swapchain: [`Swapchain::new`] returns `None` and
//! nothing is drawn. `VK_ERROR_OUT_OF_DATE_KHR` and suboptimal presents are
//! reported as [`Presented::Recreate`] so the caller rebuilds the swapchain.
//! Refuses: a surface the device cannot present to, a surface without a UNORM
//! 8-bit format that can be copied into.
//!
//! The images are UNORM, not sRGB, so the window shows the shader's values as
//! they are, like the PNG that `render` writes and the course's OpenGL viewer.
//!
//! Ownership: [`Surface`] and [`Swapchain`] hold clones of the loaders and are
//! dropped by their owner before the device and instance (the window's
//! field order); the swapchain is destroyed after waiting for the device idle.

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::ffi::{c_char, CStr};

/// Extensions the device needs to present.
pub const DEVICE_EXTENSIONS: [&CStr; 1] = [ash::khr::swapchain::NAME];

#[derive(Debug, thiserror::Error)]
pub enum SwapchainError {
    #[error("the window has no usable native handle: {0}")]
    Handle(#[from] raw_window_handle::HandleError),
    #[error("{call} failed: {result}")]
    Vk {
        call: &'static str,
        result: vk::Result,
    },
    #[error("the Vulkan device cannot present to this window's surface")]
    NoPresent,
    #[error(
        "the window surface offers no 8-bit UNORM format that can be copied into \
         (offered: {0})"
    )]
    NoFormat(String),
}

fn check<T>(r: Result<T, vk::Result>, call: &'static str) -> Result<T, SwapchainError> {
    r.map_err(|result| SwapchainError::Vk { call, result })
}

/// The instance extensions a surface for this display needs.
pub fn instance_extensions(
    display: &impl HasDisplayHandle,
) -> Result<&'static [*const c_char], SwapchainError> {
    let raw = display.display_handle()?.as_raw();
    check(
        ash_window::enumerate_required_extensions(raw),
        "vkEnumerateInstanceExtensionProperties (surface)",
    )
}

/// A `VkSurfaceKHR` for one window.
pub struct Surface {
    loader: ash::khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
}

impl Surface {
    /// # Safety
    /// `window` must outlive the returned surface, and `instance` must have been
    /// created with [`instance_extensions`] for the window's display.
    pub unsafe fn new(
        entry: &ash::Entry,
        instance: &ash::Instance,
        window: &(impl HasDisplayHandle + HasWindowHandle),
    ) -> Result<Self, SwapchainError> {
        let display = window.display_handle()?.as_raw();
        let handle = window.window_handle()?.as_raw();
        // SAFETY: the caller guarantees the window outlives the surface and the
        // instance has the surface extensions.
        let raw = check(
            unsafe { ash_window::create_surface(entry, instance, display, handle, None) },
            "vkCreate*SurfaceKHR",
        )?;
        Ok(Surface {
            loader: ash::khr::surface::Instance::new(entry, instance),
            raw,
        })
    }

    /// Whether `family` of `physical` can present to this surface.
    pub fn supports(&self, physical: vk::PhysicalDevice, family: u32) -> bool {
        // SAFETY: the surface and the physical device belong to the same instance.
        unsafe {
            self.loader
                .get_physical_device_surface_support(physical, family, self.raw)
        }
        .unwrap_or(false)
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the owner drops the swapchain made from this surface first.
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// The surface format: 8-bit UNORM (no sRGB encoding), BGRA before RGBA.
pub fn choose_format(offered: &[vk::SurfaceFormatKHR]) -> Option<vk::SurfaceFormatKHR> {
    [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
        .iter()
        .find_map(|want| {
            offered
                .iter()
                .find(|f| f.format == *want && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
        })
        .copied()
}

/// FIFO (vsync, always offered) by default; without vsync MAILBOX, else
/// IMMEDIATE, else FIFO.
pub fn choose_present_mode(offered: &[vk::PresentModeKHR], vsync: bool) -> vk::PresentModeKHR {
    if vsync {
        return vk::PresentModeKHR::FIFO;
    }
    [vk::PresentModeKHR::MAILBOX, vk::PresentModeKHR::IMMEDIATE]
        .into_iter()
        .find(|m| offered.contains(m))
        .unwrap_or(vk::PresentModeKHR::FIFO)
}

/// The swapchain extent for a window of `wanted` pixels: the surface's own
/// extent when it has one, else `wanted` clamped to the limits. `None` when
/// either side is zero (a minimised window).
pub fn choose_extent(
    caps: &vk::SurfaceCapabilitiesKHR,
    wanted: (u32, u32),
) -> Option<vk::Extent2D> {
    if wanted.0 == 0 || wanted.1 == 0 {
        return None;
    }
    let extent = if caps.current_extent.width != u32::MAX {
        caps.current_extent
    } else {
        vk::Extent2D {
            width: wanted
                .0
                .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
            height: wanted
                .1
                .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
        }
    };
    (extent.width > 0 && extent.height > 0).then_some(extent)
}

/// One more image than the minimum, so the CPU can record while one is shown.
pub fn choose_image_count(caps: &vk::SurfaceCapabilitiesKHR) -> u32 {
    let want = caps.min_image_count + 1;
    if caps.max_image_count == 0 {
        want
    } else {
        want.min(caps.max_image_count)
    }
}

/// A surface's capabilities, formats and present modes on one physical device.
type SurfaceSupport = (
    vk::SurfaceCapabilitiesKHR,
    Vec<vk::SurfaceFormatKHR>,
    Vec<vk::PresentModeKHR>,
);

/// The surface's capabilities, formats and present modes on `physical`.
fn surface_support(
    surface: &Surface,
    physical: vk::PhysicalDevice,
) -> Result<SurfaceSupport, SwapchainError> {
    let sl = &surface.loader;
    // SAFETY: surface and physical device belong to the same instance.
    unsafe {
        Ok((
            check(
                sl.get_physical_device_surface_capabilities(physical, surface.raw),
                "vkGetPhysicalDeviceSurfaceCapabilitiesKHR",
            )?,
            check(
                sl.get_physical_device_surface_formats(physical, surface.raw),
                "vkGetPhysicalDeviceSurfaceFormatsKHR",
            )?,
            check(
                sl.get_physical_device_surface_present_modes(physical, surface.raw),
                "vkGetPhysicalDeviceSurfacePresentModesKHR",
            )?,
        ))
    }
}

/// The format to use, refusing a surface with no UNORM 8-bit format or whose
/// images cannot be copied into.
fn usable_format(
    caps: &vk::SurfaceCapabilitiesKHR,
    formats: &[vk::SurfaceFormatKHR],
) -> Result<vk::SurfaceFormatKHR, SwapchainError> {
    let format = choose_format(formats).ok_or_else(|| {
        SwapchainError::NoFormat(
            formats
                .iter()
                .map(|f| format!("{:?}", f.format))
                .collect::<Vec<_>>()
                .join(", "),
        )
    })?;
    if !caps
        .supported_usage_flags
        .contains(vk::ImageUsageFlags::TRANSFER_DST)
    {
        return Err(SwapchainError::NoFormat(
            "images that can be copied into (TRANSFER_DST)".into(),
        ));
    }
    Ok(format)
}

/// The first of opaque, inherit, pre- and post-multiplied the surface supports.
fn choose_composite_alpha(caps: &vk::SurfaceCapabilitiesKHR) -> vk::CompositeAlphaFlagsKHR {
    [
        vk::CompositeAlphaFlagsKHR::OPAQUE,
        vk::CompositeAlphaFlagsKHR::INHERIT,
        vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
        vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
    ]
    .into_iter()
    .find(|c| caps.supported_composite_alpha.contains(*c))
    .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE)
}

/// What presenting a frame said about the swapchain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presented {
    Fine,
    /// Out of date or suboptimal: rebuild before the next frame.
    Recreate,
}

pub struct Swapchain {
    loader: ash::khr::swapchain::Device,
    device: ash::Device,
    raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// Signalled by the submit that fills image i, waited on by its present; one
    /// per image, because a present may still hold its semaphore when the next
    /// frame is submitted.
    rendered: Vec<vk::Semaphore>,
}

impl Swapchain {
    /// A swapchain for the surface at `wanted` pixels, replacing `old` (which the
    /// caller drops afterwards). `Ok(None)` for a zero-sized window.
    pub fn new(
        instance: &ash::Instance,
        device: &ash::Device,
        physical: vk::PhysicalDevice,
        surface: &Surface,
        wanted: (u32, u32),
        vsync: bool,
        old: Option<&Swapchain>,
    ) -> Result<Option<Self>, SwapchainError> {
        let (caps, formats, modes) = surface_support(surface, physical)?;
        let Some(extent) = choose_extent(&caps, wanted) else {
            return Ok(None);
        };
        let format = usable_format(&caps, &formats)?;
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(choose_image_count(&caps))
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(choose_composite_alpha(&caps))
            .present_mode(choose_present_mode(&modes, vsync))
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let loader = ash::khr::swapchain::Device::new(instance, device);
        // SAFETY: the device was created with VK_KHR_swapchain; the old swapchain
        // (if any) belongs to the same surface and is retired by this call.
        let raw = check(
            unsafe { loader.create_swapchain(&info, None) },
            "vkCreateSwapchainKHR",
        )?;
        let mut chain = Swapchain {
            loader,
            device: device.clone(),
            raw,
            images: Vec::new(),
            format: format.format,
            extent,
            rendered: Vec::new(),
        };
        chain.add_images()?;
        Ok(Some(chain))
    }

    /// Fetches the swapchain's images and makes one `rendered` semaphore per
    /// image; what was made before an error is destroyed with the swapchain.
    fn add_images(&mut self) -> Result<(), SwapchainError> {
        // SAFETY: `self.raw` is the swapchain `new` just created.
        self.images = check(
            unsafe { self.loader.get_swapchain_images(self.raw) },
            "vkGetSwapchainImagesKHR",
        )?;
        for _ in 0..self.images.len() {
            // SAFETY: plain semaphore creation on a live device.
            let s = check(
                unsafe {
                    self.device
                        .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                },
                "vkCreateSemaphore",
            )?;
            self.rendered.push(s);
        }
        Ok(())
    }

    /// Acquires the next image, signalling `acquired`; `None` when the swapchain
    /// is out of date (rebuild, then try again).
    pub fn acquire(&self, acquired: vk::Semaphore) -> Result<Option<(u32, bool)>, SwapchainError> {
        // SAFETY: `acquired` is unsignalled: the previous frame's submit, which
        // waited on it, has finished (the caller waits for its fence first).
        match unsafe {
            self.loader
                .acquire_next_image(self.raw, u64::MAX, acquired, vk::Fence::null())
        } {
            Ok((index, suboptimal)) => Ok(Some((index, suboptimal))),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
            Err(result) => Err(SwapchainError::Vk {
                call: "vkAcquireNextImageKHR",
                result,
            }),
        }
    }

    /// The semaphore the submit filling image `index` signals.
    pub fn rendered(&self, index: u32) -> vk::Semaphore {
        self.rendered[index as usize]
    }

    /// Presents image `index` once its submit signalled [`Swapchain::rendered`].
    pub fn present(&self, queue: vk::Queue, index: u32) -> Result<Presented, SwapchainError> {
        let wait = [self.rendered(index)];
        let chains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&chains)
            .image_indices(&indices);
        // SAFETY: `index` was acquired from this swapchain and its submit signals
        // `wait`; the queue belongs to the device that made the swapchain.
        match unsafe { self.loader.queue_present(queue, &info) } {
            Ok(false) => Ok(Presented::Fine),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Presented::Recreate),
            Err(result) => Err(SwapchainError::Vk {
                call: "vkQueuePresentKHR",
                result,
            }),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // SAFETY: waiting idle first means no submit or present still uses the
        // semaphores or the images.
        unsafe {
            let _ = self.device.device_wait_idle();
            for s in &self.rendered {
                self.device.destroy_semaphore(*s, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caps(current: (u32, u32)) -> vk::SurfaceCapabilitiesKHR {
        vk::SurfaceCapabilitiesKHR {
            min_image_count: 2,
            max_image_count: 3,
            current_extent: vk::Extent2D {
                width: current.0,
                height: current.1,
            },
            min_image_extent: vk::Extent2D {
                width: 1,
                height: 1,
            },
            max_image_extent: vk::Extent2D {
                width: 4096,
                height: 4096,
            },
            ..Default::default()
        }
    }

    #[test]
    fn a_minimised_window_has_no_extent() {
        assert_eq!(choose_extent(&caps((0, 0)), (640, 480)), None);
        assert_eq!(choose_extent(&caps((u32::MAX, u32::MAX)), (0, 480)), None);
    }

    #[test]
    fn the_surface_extent_wins_else_the_window_size_clamped() {
        assert_eq!(
            choose_extent(&caps((800, 600)), (640, 480)),
            Some(vk::Extent2D {
                width: 800,
                height: 600
            })
        );
        assert_eq!(
            choose_extent(&caps((u32::MAX, u32::MAX)), (9000, 480)),
            Some(vk::Extent2D {
                width: 4096,
                height: 480
            })
        );
    }

    #[test]
    fn unorm_is_picked_over_srgb_and_nothing_else_is_accepted() {
        let f = |format| vk::SurfaceFormatKHR {
            format,
            color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR,
        };
        let offered = [f(vk::Format::B8G8R8A8_SRGB), f(vk::Format::R8G8B8A8_UNORM)];
        assert_eq!(choose_format(&offered), Some(f(vk::Format::R8G8B8A8_UNORM)));
        assert_eq!(choose_format(&[f(vk::Format::B8G8R8A8_SRGB)]), None);
    }

    #[test]
    fn vsync_means_fifo() {
        let all = [vk::PresentModeKHR::IMMEDIATE, vk::PresentModeKHR::FIFO];
        assert_eq!(choose_present_mode(&all, true), vk::PresentModeKHR::FIFO);
        assert_eq!(
            choose_present_mode(&all, false),
            vk::PresentModeKHR::IMMEDIATE
        );
        assert_eq!(
            choose_present_mode(&[vk::PresentModeKHR::FIFO], false),
            vk::PresentModeKHR::FIFO
        );
    }

    #[test]
    fn one_image_more_than_the_minimum_within_the_maximum() {
        assert_eq!(choose_image_count(&caps((1, 1))), 3);
        let mut c = caps((1, 1));
        c.max_image_count = 2;
        assert_eq!(choose_image_count(&c), 2);
        c.max_image_count = 0;
        assert_eq!(choose_image_count(&c), 3);
    }
}
