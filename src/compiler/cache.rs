//! Compile results by content hash, so a second `check` of unchanged files does
//! no compiling.
//!
//! In: the bytes and shown paths of the files compiled, the options that change
//! the result, and the identity of the tools (shadelab's and naga's versions,
//! glslangValidator's and spirv-val's resolved binaries, the glslang worker
//! program, this executable's build). Out: a blake3 key and,
//! for a key seen before, the stored result. Entries live as one JSON file each
//! in one folder per user, never in the folder being checked:
//! `$SHADELAB_CACHE_DIR`, else `$XDG_CACHE_HOME/shadelab/compile`, else
//! `~/.cache/shadelab/compile` (the commands' `--cache-dir` overrides it).
//! Refuses nothing: an unreadable, corrupt or unwritable entry is a cache miss,
//! never an error, because the cache only ever saves time; [`Cache::probe`]
//! tells a caller up front that a folder cannot be used, so it can say so once.

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};

use super::subprocess::tool_identity;

#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    #[error("cannot create the cache folder {}: {source}", path.display())]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write in the cache folder {}: {source}", path.display())]
    Unwritable {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// The folder used when none is given: `$SHADELAB_CACHE_DIR`, else `compile`
/// in the user's cache folder (`$XDG_CACHE_HOME/shadelab`, else
/// `~/.cache/shadelab`, where the pipeline cache lives too); `None` when none
/// of these is set.
pub fn default_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("SHADELAB_CACHE_DIR").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(dir));
    }
    crate::gpu::pipeline_cache::default_dir().map(|d| d.join("compile"))
}

/// A blake3 content key.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct CacheKey(String);

impl CacheKey {
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// Builds a key from everything a compile result depends on.
pub struct KeyBuilder {
    hasher: blake3::Hasher,
}

impl Default for KeyBuilder {
    fn default() -> Self {
        KeyBuilder::new()
    }
}

impl KeyBuilder {
    /// Starts a key with the identities of shadelab (with naga inside) and the external tools.
    pub fn new() -> KeyBuilder {
        let mut k = KeyBuilder {
            hasher: blake3::Hasher::new(),
        };
        k.field("shadelab", env!("CARGO_PKG_VERSION").as_bytes());
        // naga and the adapter are compiled into this executable: its size and
        // modification time change with every build, so a rebuilt shadelab never
        // reads results an older build stored.
        let exe = std::env::current_exe()
            .ok()
            .and_then(|p| tool_identity(&p.to_string_lossy()))
            .unwrap_or_default();
        k.field("executable", exe.as_bytes());
        for tool in [super::glslang::program(), super::spirv_val::program()] {
            let id = tool_identity(&tool).unwrap_or_else(|| format!("{tool}:missing"));
            k.field("tool", id.as_bytes());
        }
        // glslang in a worker is whatever program the worker is (usually this
        // executable again, but `SHADELAB_GLSLANG_WORKER` can name another).
        let worker = match super::glslang::Backend::current() {
            super::glslang::Backend::Worker(pool) => {
                let program = pool.program().to_string_lossy();
                tool_identity(&program).unwrap_or_else(|| format!("{program}:missing"))
            }
            super::glslang::Backend::Validator => "none".to_string(),
        };
        k.field("glslang-worker", worker.as_bytes());
        k
    }

    /// Adds one named, length-prefixed field, so that no two different inputs
    /// hash the same bytes.
    pub fn field(&mut self, name: &str, bytes: &[u8]) -> &mut Self {
        for part in [name.as_bytes(), bytes] {
            self.hasher.update(&(part.len() as u64).to_le_bytes());
            self.hasher.update(part);
        }
        self
    }

    pub fn finish(&self) -> CacheKey {
        CacheKey(self.hasher.finalize().to_hex().to_string())
    }
}

/// The cache folder.
#[derive(Debug, Clone)]
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    /// Opens (and creates) the folder.
    pub fn open(dir: &Path) -> Result<Cache, CacheError> {
        std::fs::create_dir_all(dir).map_err(|source| CacheError::Create {
            path: dir.to_path_buf(),
            source,
        })?;
        // Build tools and backups skip folders that carry this tag.
        let tag = dir.join("CACHEDIR.TAG");
        if !tag.exists() {
            let _ = std::fs::write(
                &tag,
                "Signature: 8a477f597d28d172789f06886806bc55\n# shadelab's compile cache; safe to delete.\n",
            );
        }
        Ok(Cache {
            dir: dir.to_path_buf(),
        })
    }

    /// Opens the folder and checks that an entry can be written there: a
    /// read-only or uncreatable folder is an error here, where the caller can
    /// warn once, and only a miss later.
    pub fn probe(dir: &Path) -> Result<Cache, CacheError> {
        let cache = Cache::open(dir)?;
        tempfile::NamedTempFile::new_in(dir).map_err(|source| CacheError::Unwritable {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(cache)
    }

    fn entry(&self, key: &CacheKey) -> PathBuf {
        self.dir.join(format!("{}.json", key.as_str()))
    }

    /// The stored value, or `None` on any miss (absent, unreadable, corrupt).
    pub fn get<T: DeserializeOwned>(&self, key: &CacheKey) -> Option<T> {
        let bytes = std::fs::read(self.entry(key)).ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    /// Stores a value; written to a temporary file and renamed, so a reader never
    /// sees half an entry and concurrent writers of one key do not mix.
    pub fn put<T: Serialize>(&self, key: &CacheKey, value: &T) {
        let Ok(bytes) = serde_json::to_vec(value) else {
            return;
        };
        let tmp = self
            .dir
            .join(format!("{}.{}.tmp", key.as_str(), std::process::id()));
        if std::fs::write(&tmp, bytes).is_ok() && std::fs::rename(&tmp, self.entry(key)).is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_depend_on_every_field_and_its_boundaries() {
        let key = |fields: &[(&str, &[u8])]| {
            let mut k = KeyBuilder::new();
            for (n, b) in fields {
                k.field(n, b);
            }
            k.finish()
        };
        let a = key(&[("v", b"abc"), ("f", b"def")]);
        assert_eq!(a, key(&[("v", b"abc"), ("f", b"def")]));
        assert_ne!(a, key(&[("v", b"abcd"), ("f", b"ef")]));
        assert_ne!(a, key(&[("v", b"abc"), ("f", b"deg")]));
        assert_eq!(a.as_str().len(), 64);
    }

    #[test]
    fn values_round_trip_and_corrupt_entries_are_misses() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::open(&dir.path().join("c")).unwrap();
        let key = KeyBuilder::new().field("x", b"1").finish();
        assert_eq!(cache.get::<Vec<u32>>(&key), None);
        cache.put(&key, &vec![1u32, 2, 3]);
        assert_eq!(cache.get::<Vec<u32>>(&key), Some(vec![1, 2, 3]));
        std::fs::write(cache.entry(&key), b"{not json").unwrap();
        assert_eq!(cache.get::<Vec<u32>>(&key), None);
        assert!(dir.path().join("c/CACHEDIR.TAG").is_file());
    }

    #[test]
    fn a_folder_that_cannot_be_made_is_refused_by_the_probe() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, b"x").unwrap();
        assert!(matches!(
            Cache::probe(&file.join("cache")),
            Err(CacheError::Create { .. })
        ));
        assert!(Cache::probe(&dir.path().join("ok")).is_ok());
    }
}
