//! The driver's pipeline cache, kept on disk between runs.
//!
//! In: a cache directory (or none, for a cache that lives only in memory). Out: a
//! [`PipelineCache`] primed from `pipelines-<device uuid>.bin` when that file
//! exists, and written back (atomically, through a temporary file) when it is
//! dropped, so a second run of the same shader skips the driver's compile. The
//! file name carries the driver's pipeline-cache UUID, so another driver or
//! version never reads it; the driver also checks the header itself. A cache that
//! cannot be read or written costs only speed: the reason is kept in
//! [`PipelineCache::note`] instead of failing the render.

use ash::vk;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::device::Device;
use super::{vk_check, GpuError};

pub struct PipelineCache {
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
    /// Bytes loaded from disk (0 when cold).
    pub loaded_bytes: usize,
    /// Why the disk cache was not used, when it was not.
    pub note: Option<String>,
    device: Arc<Device>,
}

/// The default cache directory: `$XDG_CACHE_HOME/shadelab`, else
/// `$HOME/.cache/shadelab`; `None` when neither is set.
pub fn default_dir() -> Option<PathBuf> {
    if let Some(x) = std::env::var_os("XDG_CACHE_HOME").filter(|x| !x.is_empty()) {
        return Some(PathBuf::from(x).join("shadelab"));
    }
    std::env::var_os("HOME")
        .filter(|h| !h.is_empty())
        .map(|h| PathBuf::from(h).join(".cache").join("shadelab"))
}

fn file_name(uuid: &[u8; vk::UUID_SIZE]) -> String {
    let hex: String = uuid.iter().map(|b| format!("{b:02x}")).collect();
    format!("pipelines-{hex}.bin")
}

impl PipelineCache {
    pub fn new(device: &Arc<Device>, dir: Option<&Path>) -> Result<Self, GpuError> {
        // SAFETY: the physical device belongs to the device's instance.
        let props = unsafe {
            device
                .instance
                .raw
                .get_physical_device_properties(device.physical)
        };
        let path = dir.map(|d| d.join(file_name(&props.pipeline_cache_uuid)));
        let mut note = None;
        let initial = match &path {
            Some(p) => match std::fs::read(p) {
                Ok(bytes) => bytes,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
                Err(e) => {
                    note = Some(format!("could not read {}: {e}", p.display()));
                    Vec::new()
                }
            },
            None => Vec::new(),
        };
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&initial);
        // SAFETY: the initial data is any byte string; the driver validates its
        // header and ignores data it does not recognise.
        let created = unsafe { device.raw.create_pipeline_cache(&info, None) };
        let (raw, loaded_bytes) = match created {
            Ok(raw) => (raw, initial.len()),
            Err(_) if !initial.is_empty() => {
                note = Some("the cache file was refused by the driver; starting cold".into());
                let empty = vk::PipelineCacheCreateInfo::default();
                // SAFETY: as above, with no initial data.
                let raw = vk_check(
                    unsafe { device.raw.create_pipeline_cache(&empty, None) },
                    "vkCreatePipelineCache",
                    "the pipeline cache",
                )?;
                (raw, 0)
            }
            Err(result) => {
                return Err(GpuError::Vk {
                    call: "vkCreatePipelineCache",
                    what: "the pipeline cache".into(),
                    result,
                })
            }
        };
        device.set_name(raw, "pipeline cache");
        Ok(PipelineCache {
            raw,
            path,
            loaded_bytes,
            note,
            device: device.clone(),
        })
    }

    /// Writes the cache to disk; returns the number of bytes written.
    pub fn save(&self) -> Result<usize, String> {
        let Some(path) = &self.path else {
            return Ok(0);
        };
        // SAFETY: the cache is alive; the driver copies its data out.
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }
            .map_err(|e| format!("vkGetPipelineCacheData: {e}"))?;
        if data.is_empty() {
            return Ok(0);
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        std::fs::write(&tmp, &data).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(data.len())
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        self.device.release(None, |raw| {
            // A cache that cannot be written only makes the next run slower.
            let _ = self.save();
            // SAFETY: no pipeline creation is in flight (creation is synchronous).
            unsafe { raw.destroy_pipeline_cache(self.raw, None) };
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_name_carries_the_driver_uuid() {
        let mut uuid = [0u8; vk::UUID_SIZE];
        uuid[0] = 0xab;
        uuid[15] = 0x01;
        assert_eq!(
            file_name(&uuid),
            "pipelines-ab000000000000000000000000000001.bin"
        );
    }
}
