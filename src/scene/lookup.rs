//! Scene names: the scene files of a scenes folder, laid over the built-in
//! scenes (`crate::bundled::SCENES`). A file replaces the built-in scene of the
//! same name (without case); a folder that is the default and does not exist
//! leaves the built-in scenes alone, one the user named must exist.

use super::{Scene, SceneError, SceneOrigin};
use crate::bundled::{self, Folder};
use std::path::{Path, PathBuf};

/// A scene that can be loaded by name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneEntry {
    /// The file stem (`phong_b`).
    pub name: String,
    pub source: SceneSource,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SceneSource {
    /// A file of the scenes folder, and the built-in scene it replaces.
    File {
        path: PathBuf,
        replaces: Option<&'static bundled::File>,
    },
    BuiltIn(&'static bundled::File),
}

impl SceneEntry {
    /// Reads and checks the scene.
    pub fn load(&self) -> Result<Scene, SceneError> {
        match &self.source {
            SceneSource::BuiltIn(file) => Scene::parse_built_in(file),
            SceneSource::File { path, replaces } => {
                let text = crate::input::read_text(path, crate::input::Kind::Settings).map_err(
                    |source| SceneError::Read {
                        path: path.clone(),
                        source,
                    },
                )?;
                let mut scene = Scene::parse(&text, path)?;
                // Only a replacement that differs is worth a word: the scenes
                // folder of shadelab's own tree is the built-in scenes.
                if replaces.is_some_and(|b| b.text != text) {
                    scene.origin = SceneOrigin::ReplacesBuiltIn;
                }
                Ok(scene)
            }
        }
    }

    /// The file's path, or the built-in scene's name for messages.
    pub fn path(&self) -> PathBuf {
        match &self.source {
            SceneSource::File { path, .. } => path.clone(),
            SceneSource::BuiltIn(file) => file.display_path(),
        }
    }
}

fn stem(path: &str) -> &str {
    let name = path.rsplit('/').next().unwrap_or(path);
    name.strip_suffix(".toml").unwrap_or(name)
}

/// The `*.toml` files directly in `dir`: (stem, path), sorted.
fn files_in(dir: &Path) -> Result<Vec<(String, PathBuf)>, SceneError> {
    let read_dir = |source| SceneError::ReadDir {
        dir: dir.to_path_buf(),
        source,
    };
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(read_dir)? {
        let path = entry.map_err(read_dir)?.path();
        if path.extension().is_some_and(|e| e == "toml") && path.is_file() {
            if let Some(stem) = path.file_stem() {
                found.push((stem.to_string_lossy().into_owned(), path));
            }
        }
    }
    Ok(found)
}

impl Scene {
    /// The scenes that names find: the built-in scenes, each replaced by the
    /// file of the same name in `dir`, and the other files of `dir`; sorted
    /// by name.
    pub fn available(dir: impl Into<Folder>) -> Result<Vec<SceneEntry>, SceneError> {
        let folder = dir.into();
        let files = if folder.uses_built_in() {
            Vec::new()
        } else {
            files_in(folder.path())?
        };
        let mut entries: Vec<SceneEntry> = bundled::SCENES
            .iter()
            .filter(|b| {
                !files
                    .iter()
                    .any(|(n, _)| n.eq_ignore_ascii_case(stem(b.path)))
            })
            .map(|b| SceneEntry {
                name: stem(b.path).to_string(),
                source: SceneSource::BuiltIn(b),
            })
            .collect();
        entries.extend(files.into_iter().map(|(name, path)| {
            let replaces = bundled::SCENES
                .iter()
                .find(|b| stem(b.path).eq_ignore_ascii_case(&name));
            SceneEntry {
                name,
                source: SceneSource::File { path, replaces },
            }
        }));
        entries.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(entries)
    }

    /// Finds the scene called `name` (case-insensitive) in `dir` or among the
    /// built-in scenes.
    pub fn find(name: &str, dir: impl Into<Folder>) -> Result<Scene, SceneError> {
        let folder = dir.into();
        let available = Scene::available(&folder)?;
        let wanted = name.to_lowercase();
        if let Some(entry) = available.iter().find(|e| e.name.to_lowercase() == wanted) {
            return entry.load();
        }
        let names: Vec<String> = available.into_iter().map(|e| e.name).collect();
        let suggestion =
            crate::suggest::closest(&wanted, names.iter().map(String::as_str)).map(str::to_string);
        Err(SceneError::NotFound {
            name: name.to_string(),
            dir: folder.path().to_path_buf(),
            available: names,
            suggestion,
        })
    }

    /// A scene given as a command-line argument: a file when `arg` is one (or ends
    /// in `.toml`), otherwise a scene name in `dir` or among the built-in scenes.
    pub fn open(arg: &str, dir: impl Into<Folder>) -> Result<Scene, SceneError> {
        let path = Path::new(arg);
        if path.is_file() || arg.ends_with(".toml") {
            Scene::load(path)
        } else {
            Scene::find(arg, dir)
        }
    }
}
