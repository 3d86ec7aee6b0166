//! The validation log catches real mistakes, so `assert_clean` in the rendering
//! tests can fail.

use ash::vk;
use shadelab::gpu::buffer::{Buffer, BufferDesc};
use shadelab::gpu::device::Device;
use shadelab::gpu::instance::Instance;

#[test]
fn a_buffer_without_usage_flags_is_reported() {
    let instance = Instance::new(true).unwrap();
    let device = Device::new(instance.clone(), None, true).unwrap();
    assert!(instance.messages().is_empty(), "{:?}", instance.messages());
    // A buffer must have at least one usage flag (VUID-VkBufferCreateInfo-usage).
    let bad = Buffer::new(
        &device,
        BufferDesc::cpu_to_gpu("no usage", 64, vk::BufferUsageFlags::empty()),
    );
    drop(bad);
    let messages = instance.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.starts_with("error:") && m.contains("usage")),
        "{messages:?}"
    );
}
