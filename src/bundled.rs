//! The files built into shadelab, so that every command works from any folder
//! once the binary is installed: the scenes (`scenes/*.toml`) and the model
//! files they name (`scenes/models/`), the reference solutions (`glsl/`), the
//! variant shaders of `tradeoffs` (`assets/variants/`), the student's starting
//! folder that `init` writes (`assets/student/`) and the Debian package list
//! (`tools/packages.txt`).
//!
//! Each file is one `include_str!` in the lists below, so cargo rebuilds when
//! one changes, and a test compares every list with its folder, so a file added
//! to a folder and not here fails the tests instead of being left out of the
//! binary (the README says why this and not a crate that embeds folders).
//!
//! [`Folder`] is the rule for a user's folder that built-in files stand in for:
//! a folder the user named is the only place looked in; a default folder
//! (`glsl/`, `assets/variants/`) is looked in when it exists, and where it does
//! not, the built-in files are used. Scenes are merged instead: a scene file
//! in the scenes folder replaces the built-in scene of the same name
//! (`scene::Scene::find`).

use crate::compiler::discover::{self, DiscoverError};
use crate::compiler::{PairSources, ShaderSource, Stage};
use std::path::{Path, PathBuf};

/// One built-in file: its path in shadelab's source tree and its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct File {
    pub path: &'static str,
    pub text: &'static str,
}

impl File {
    /// The name messages give it: `<built-in>/glsl/vsPhong_b.txt`.
    pub fn display_path(&self) -> PathBuf {
        Path::new(PREFIX).join(self.path)
    }

    /// The last part of its path (`vsPhong_b.txt`).
    pub fn file_name(&self) -> &'static str {
        self.path.rsplit('/').next().unwrap_or(self.path)
    }
}

/// What stands before a built-in file's path in messages.
pub const PREFIX: &str = "<built-in>";

macro_rules! files {
    ($($path:literal),* $(,)?) => {
        &[$(File {
            path: $path,
            text: include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/", $path)),
        }),*]
    };
}

/// `scenes/*.toml`.
pub const SCENES: &[File] = files![
    "scenes/aniso.toml",
    "scenes/blinnphong.toml",
    "scenes/cooktorrance.toml",
    "scenes/halflife.toml",
    "scenes/phong_a.toml",
    "scenes/phong_b.toml",
    "scenes/simple.toml",
    "scenes/toon.toml",
    "scenes/uv.toml",
];

/// The model files the scenes name (`model = "models/coarse-sphere.obj"`).
pub const SCENE_FILES: &[File] = files!["scenes/models/coarse-sphere.obj"];

/// The reference solutions, and the framework's simple pair.
pub const SOLUTIONS: &[File] = files![
    "glsl/fsAniso.txt",
    "glsl/fsBlinnPhong.txt",
    "glsl/fsCookTorrance.txt",
    "glsl/fsHalflife.txt",
    "glsl/fsPhong_a.txt",
    "glsl/fsPhong_b.txt",
    "glsl/fsSimple.txt",
    "glsl/fsToon.txt",
    "glsl/fsUV.txt",
    "glsl/vsAniso.txt",
    "glsl/vsBlinnPhong.txt",
    "glsl/vsCookTorrance.txt",
    "glsl/vsHalflife.txt",
    "glsl/vsPhong_a.txt",
    "glsl/vsPhong_b.txt",
    "glsl/vsSimple.txt",
    "glsl/vsToon.txt",
    "glsl/vsUV.txt",
];

/// The fragment stages `tradeoffs` measures against the reference solutions.
pub const VARIANTS: &[File] = files![
    "assets/variants/fsCookTorrance_acos.txt",
    "assets/variants/fsPhong_b_unnormalized.txt",
];

/// The student's starting folder without the simple pair (which is
/// [`SOLUTIONS`]'): a starting pair per problem, the pre-commit configuration,
/// the CI workflow, a README saying what to do next and the `.gitignore` (kept as `gitignore`, so that it does
/// not apply to this folder of shadelab's own tree).
pub const STUDENT: &[File] = files![
    "assets/student/.github/workflows/shadelab.yml",
    "assets/student/.pre-commit-config.yaml",
    "assets/student/README.md",
    "assets/student/gitignore",
    "assets/student/glsl/fsAniso.txt",
    "assets/student/glsl/fsBlinnPhong.txt",
    "assets/student/glsl/fsCookTorrance.txt",
    "assets/student/glsl/fsHalflife.txt",
    "assets/student/glsl/fsPhong_a.txt",
    "assets/student/glsl/fsPhong_b.txt",
    "assets/student/glsl/fsToon.txt",
    "assets/student/glsl/fsUV.txt",
    "assets/student/glsl/vsAniso.txt",
    "assets/student/glsl/vsBlinnPhong.txt",
    "assets/student/glsl/vsCookTorrance.txt",
    "assets/student/glsl/vsHalflife.txt",
    "assets/student/glsl/vsPhong_a.txt",
    "assets/student/glsl/vsPhong_b.txt",
    "assets/student/glsl/vsToon.txt",
    "assets/student/glsl/vsUV.txt",
];

/// `tools/packages.txt`: the Debian packages (`crate::packages`).
pub const PACKAGES: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tools/packages.txt"));

/// The built-in file at `path` (a path in shadelab's tree) in `files`.
pub fn find(files: &'static [File], path: &str) -> Option<&'static File> {
    files.iter().find(|f| f.path == path)
}

/// The built-in reference solution of problem `name` (any case), as the
/// compiler takes a pair.
pub fn reference_pair(name: &str) -> Option<PairSources> {
    let wanted = name.to_lowercase();
    let (vs, fs) = SOLUTIONS.iter().find_map(|vs| {
        let (Stage::Vertex, pair) = discover::stage_of(Path::new(vs.path))? else {
            return None;
        };
        if pair.to_lowercase() != wanted {
            return None;
        }
        let fs = find(SOLUTIONS, &format!("glsl/fs{pair}.txt"))?;
        Some((vs, fs))
    })?;
    let source = |f: &File, stage| ShaderSource {
        path: f.display_path(),
        bytes: f.text.as_bytes().to_vec(),
        stage,
    };
    Some(PairSources {
        name: discover::stage_of(Path::new(vs.path))?.1,
        vertex: source(vs, Stage::Vertex),
        fragment: source(fs, Stage::Fragment),
    })
}

/// The problem names of the built-in pairs, sorted.
pub fn pair_names() -> Vec<String> {
    let mut names: Vec<String> = SOLUTIONS
        .iter()
        .filter_map(|f| match discover::stage_of(Path::new(f.path))? {
            (Stage::Vertex, name) => Some(name),
            _ => None,
        })
        .collect();
    names.sort_by_key(|n| n.to_lowercase());
    names
}

/// A user's folder that built-in files can stand in for (see the module's
/// documentation).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Folder {
    /// The user named it: only it is looked in, and it must exist.
    Named(PathBuf),
    /// A default (`glsl`, `assets/variants`, `scenes`): looked in when it
    /// exists; where it does not, the built-in files stand in for it.
    Default(PathBuf),
}

impl Folder {
    pub fn path(&self) -> &Path {
        match self {
            Folder::Named(p) | Folder::Default(p) => p,
        }
    }

    /// Whether the built-in files are used instead of the folder: it is a
    /// default one and does not exist.
    pub fn uses_built_in(&self) -> bool {
        matches!(self, Folder::Default(p) if !p.exists())
    }
}

impl From<PathBuf> for Folder {
    fn from(path: PathBuf) -> Folder {
        Folder::Named(path)
    }
}

impl From<&Path> for Folder {
    fn from(path: &Path) -> Folder {
        Folder::Named(path.to_path_buf())
    }
}

impl From<&PathBuf> for Folder {
    fn from(path: &PathBuf) -> Folder {
        Folder::Named(path.clone())
    }
}

impl From<&Folder> for Folder {
    fn from(folder: &Folder) -> Folder {
        folder.clone()
    }
}

/// A pair found for a problem name or a file path, and whether it is the
/// built-in reference solution.
#[derive(Debug, Clone)]
pub struct FoundPair {
    pub sources: PairSources,
    pub built_in: bool,
}

impl FoundPair {
    /// What a command prints when it draws the built-in reference solution
    /// instead of a pair of the user's, so that nobody takes its picture for
    /// their own; `None` for the user's pair.
    pub fn note(&self, folder: &Folder) -> Option<String> {
        self.built_in.then(|| {
            format!(
                "note: using the built-in reference solution of {} (there is no {} folder here)",
                self.sources.name,
                folder.path().display()
            )
        })
    }
}

/// The pair `name_or_path` names: a path to either file of a pair, else a
/// problem name in `folder`, or among the built-in reference solutions where
/// [`Folder::uses_built_in`].
pub fn find_pair(folder: &Folder, name_or_path: &str) -> Result<FoundPair, DiscoverError> {
    let user = |sources| FoundPair {
        sources,
        built_in: false,
    };
    if !folder.uses_built_in() || Path::new(name_or_path).is_file() {
        return discover::find_pair(folder.path(), name_or_path).map(user);
    }
    if let Some(sources) = reference_pair(name_or_path) {
        return Ok(FoundPair {
            sources,
            built_in: true,
        });
    }
    let available = pair_names();
    let suggestion = crate::suggest::closest(
        &name_or_path.to_lowercase(),
        available.iter().map(String::as_str),
    )
    .map(str::to_string);
    Err(DiscoverError::UnknownName {
        name: name_or_path.to_string(),
        dir: PathBuf::from(PREFIX).join("glsl"),
        available,
        suggestion,
    })
}

/// The file `name` in `folder`, or the built-in one of that name in `files`
/// where [`Folder::uses_built_in`]: its path (for messages) and bytes.
pub fn read_in(
    folder: &Folder,
    files: &'static [File],
    name: &str,
) -> std::io::Result<(PathBuf, Vec<u8>)> {
    if folder.uses_built_in() {
        if let Some(file) = files.iter().find(|f| f.file_name() == name) {
            return Ok((file.display_path(), file.text.as_bytes().to_vec()));
        }
    }
    let path = folder.path().join(name);
    std::fs::read(&path).map(|bytes| (path, bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every file under `dir` (relative to the repository), recursively.
    fn files_under(dir: &str, keep: impl Fn(&Path) -> bool) -> Vec<String> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut found = Vec::new();
        let mut todo = vec![root.join(dir)];
        while let Some(d) = todo.pop() {
            for entry in std::fs::read_dir(&d).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    todo.push(path);
                } else if keep(&path) {
                    let rel = path.strip_prefix(root).unwrap();
                    found.push(rel.to_string_lossy().into_owned());
                }
            }
        }
        found.sort();
        found
    }

    fn paths(files: &[File]) -> Vec<String> {
        files.iter().map(|f| f.path.to_string()).collect()
    }

    #[test]
    fn every_file_of_the_folders_is_built_in() {
        let toml = |p: &Path| p.extension().is_some_and(|e| e == "toml");
        let top_level_toml =
            |p: &Path| toml(p) && p.parent().is_some_and(|d| d.ends_with("scenes"));
        assert_eq!(paths(SCENES), files_under("scenes", top_level_toml));
        assert_eq!(paths(SCENE_FILES), files_under("scenes", |p| !toml(p)));
        assert_eq!(paths(SOLUTIONS), files_under("glsl", |_| true));
        assert_eq!(paths(VARIANTS), files_under("assets/variants", |_| true));
        assert_eq!(paths(STUDENT), files_under("assets/student", |_| true));
    }

    #[test]
    fn reference_pairs_are_found_by_any_case() {
        let pair = reference_pair("phong_B").unwrap();
        assert_eq!(pair.name, "Phong_b");
        assert_eq!(
            pair.vertex.path,
            PathBuf::from("<built-in>/glsl/vsPhong_b.txt")
        );
        assert_eq!(pair.fragment.stage, Stage::Fragment);
        assert!(reference_pair("nosuch").is_none());
        assert_eq!(pair_names().len(), 9);
        assert!(pair_names().contains(&"Simple".to_string()));
    }

    #[test]
    fn a_named_folder_is_never_replaced_by_built_in_files() {
        let missing = PathBuf::from("/no/such/folder");
        assert!(!Folder::Named(missing.clone()).uses_built_in());
        assert!(Folder::Default(missing.clone()).uses_built_in());
        let err = find_pair(&Folder::Named(missing.clone()), "phong_b").unwrap_err();
        assert!(matches!(err, DiscoverError::NotFound(_)), "{err}");
        let found = find_pair(&Folder::Default(missing.clone()), "phong_b").unwrap();
        assert!(found.built_in);
        assert!(found
            .note(&Folder::Default(missing.clone()))
            .unwrap()
            .contains("built-in reference solution of Phong_b"));
        let err = find_pair(&Folder::Default(missing), "phong_c").unwrap_err();
        assert!(err.to_string().contains("did you mean `Phong_a`"), "{err}");
    }

    #[test]
    fn an_existing_default_folder_is_the_only_one_looked_in() {
        let dir = tempfile::tempdir().unwrap();
        let err = find_pair(&Folder::Default(dir.path().to_path_buf()), "phong_b").unwrap_err();
        assert!(matches!(err, DiscoverError::UnknownName { .. }), "{err}");
        let (path, _) = read_in(
            &Folder::Default(PathBuf::from("/no/such/folder")),
            VARIANTS,
            "fsCookTorrance_acos.txt",
        )
        .unwrap();
        assert_eq!(
            path,
            PathBuf::from("<built-in>/assets/variants/fsCookTorrance_acos.txt")
        );
        let err = read_in(
            &Folder::Default(dir.path().to_path_buf()),
            VARIANTS,
            "fsCookTorrance_acos.txt",
        )
        .unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::NotFound);
    }
}
