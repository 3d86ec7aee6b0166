//! A student's starting folder, as `shadelab init DIR` writes it.
//!
//! In: a folder (created when it is not there). Out: the framework's simple
//! pair (`glsl/vsSimple.txt`, `glsl/fsSimple.txt`), a commented starting pair
//! for each problem with the framework's inputs and uniforms declared and no
//! solution, `.pre-commit-config.yaml`, the CI workflow
//! `.github/workflows/shadelab.yml`, a `README.md` saying what to do next
//! and a `.gitignore` (`bundled::STUDENT`),
//! each written only where no file is (`output::save_if_absent`), and which
//! were written and which kept. Refuses: a DIR that is a file, a folder that
//! cannot be written.

use crate::bundled::{self, File};
use crate::output::OutputError;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum InitError {
    #[error("{}: is a file, not a folder to start in", .0.display())]
    NotAFolder(PathBuf),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What `init` did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct InitReport {
    pub written: Vec<PathBuf>,
    /// Files that were there already, left as they were.
    pub kept: Vec<PathBuf>,
}

/// The starting folder's files: (path inside the folder, text), sorted by path.
pub fn files() -> Vec<(String, &'static str)> {
    let simple = ["glsl/vsSimple.txt", "glsl/fsSimple.txt"]
        .map(|path| bundled::find(bundled::SOLUTIONS, path).expect("the simple pair is built in"));
    let student = bundled::STUDENT.iter().map(|f: &File| {
        let inside = f.path.strip_prefix("assets/student/").unwrap_or(f.path);
        let inside = if inside == "gitignore" {
            ".gitignore"
        } else {
            inside
        };
        (inside.to_string(), f.text)
    });
    let mut all: Vec<(String, &'static str)> = simple
        .iter()
        .map(|f| (f.path.to_string(), f.text))
        .chain(student)
        .collect();
    all.sort();
    all
}

/// Writes the starting folder into `dir`, never replacing a file.
pub fn init(dir: &Path) -> Result<InitReport, InitError> {
    if dir.exists() && !dir.is_dir() {
        return Err(InitError::NotAFolder(dir.to_path_buf()));
    }
    let mut report = InitReport::default();
    for (inside, text) in files() {
        let path = dir.join(&inside);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| OutputError::Io {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        if crate::output::save_if_absent(&path, text.as_bytes())? {
            report.written.push(path);
        } else {
            report.kept.push(path);
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_folder_has_a_pair_per_problem_and_the_configuration() {
        let names: Vec<String> = files().into_iter().map(|(p, _)| p).collect();
        for problem in bundled::pair_names() {
            for stage in ["vs", "fs"] {
                let file = format!("glsl/{stage}{problem}.txt");
                assert!(names.contains(&file), "{file} in {names:?}");
            }
        }
        for file in [
            ".gitignore",
            ".pre-commit-config.yaml",
            ".github/workflows/shadelab.yml",
            "README.md",
        ] {
            assert!(names.contains(&file.to_string()), "{file}");
        }
        assert_eq!(names.len(), 2 * bundled::pair_names().len() + 4);
    }

    #[test]
    fn a_file_as_the_folder_is_refused() {
        let file = tempfile::NamedTempFile::new().unwrap();
        assert!(matches!(init(file.path()), Err(InitError::NotAFolder(_))));
    }
}
