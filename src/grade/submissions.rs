//! Finding the hand-ins: submissions and classes.
//!
//! In: the paths given to `grade`. Out: [`Submission`]s, each with one entry per
//! problem found (a pair, or the file whose partner is missing). A folder that
//! holds shader files is one submission; a folder that holds none but folders
//! is a class, one submission per subfolder (sorted by name, hidden folders
//! left out); a folder whose `glsl/` holds shader files (a student's
//! repository) is one submission named after it. File names follow
//! the assignment, case-insensitively (`VsPhong_B.TXT` pairs with
//! `fsphong_b.txt`), read as `check` reads them (a BOM and CRLF are fine).
//! Refuses: paths that do not exist, files instead of folders, folders with
//! neither shader files nor subfolders.

use crate::compiler::discover::{discover, CheckUnit, DiscoverError};
use crate::compiler::PairSources;
use crate::reference::Problem;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a submission holds for one problem.
#[derive(Debug, Clone)]
pub enum HandIn {
    Pair(PairSources),
    /// One file of the pair is absent; the sentence says which.
    Partial(String),
}

/// One student's folder.
#[derive(Debug, Clone)]
pub struct Submission {
    /// The folder's name.
    pub name: String,
    pub path: PathBuf,
    pub hand_ins: BTreeMap<ProblemKey, HandIn>,
    /// Shader pairs whose names are not problems of the assignment.
    pub ignored: Vec<String>,
}

/// A problem as a map key, in the assignment's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct ProblemKey(pub usize);

impl ProblemKey {
    pub fn of(p: Problem) -> ProblemKey {
        ProblemKey(Problem::ALL.iter().position(|q| *q == p).unwrap_or(0))
    }
    pub fn problem(self) -> Problem {
        Problem::ALL[self.0]
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SubmissionError {
    #[error("{}: no such folder", .0.display())]
    NotFound(PathBuf),
    #[error("{}: is a file; give the folder of a submission or of a class", .0.display())]
    NotAFolder(PathBuf),
    #[error("{}: holds neither shader files (vsNAME.txt, fsNAME.txt) nor submission folders", .0.display())]
    Empty(PathBuf),
    #[error(transparent)]
    Discover(#[from] DiscoverError),
}

impl crate::Classify for SubmissionError {
    fn class(&self) -> crate::ErrorClass {
        match self {
            SubmissionError::Discover(e) => e.class(),
            _ => crate::ErrorClass::Usage,
        }
    }
}

fn name_of(path: &Path) -> String {
    std::fs::canonicalize(path)
        .ok()
        .as_deref()
        .unwrap_or(path)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// The submissions the paths stand for.
pub fn find_submissions(paths: &[PathBuf]) -> Result<Vec<Submission>, SubmissionError> {
    let mut out = Vec::new();
    for path in paths {
        if !path.exists() {
            return Err(SubmissionError::NotFound(path.clone()));
        }
        if !path.is_dir() {
            return Err(SubmissionError::NotAFolder(path.clone()));
        }
        if let Some(s) = read_submission(path)? {
            out.push(s);
            continue;
        }
        // A student's repository (what `shadelab init` writes) keeps its
        // pairs in `glsl/`: one submission, named after the repository.
        if let Some(mut s) = read_submission(&path.join("glsl")).ok().flatten() {
            s.name = name_of(path);
            out.push(s);
            continue;
        }
        // Hidden folders (`.git`, `.github`) are not students.
        let mut folders: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|source| DiscoverError::Unreadable {
                path: path.clone(),
                source,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .filter(|p| {
                !p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
            })
            .collect();
        if folders.is_empty() {
            return Err(SubmissionError::Empty(path.clone()));
        }
        folders.sort();
        for folder in folders {
            out.push(read_submission(&folder)?.unwrap_or_else(|| Submission {
                name: name_of(&folder),
                path: folder.clone(),
                hand_ins: BTreeMap::new(),
                ignored: Vec::new(),
            }));
        }
    }
    Ok(out)
}

/// The submission in `dir`, or `None` when it holds no shader files.
fn read_submission(dir: &Path) -> Result<Option<Submission>, SubmissionError> {
    let units = match discover(&[dir.to_path_buf()]) {
        Ok(units) => units,
        Err(DiscoverError::NoShaders(_)) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let mut s = Submission {
        name: name_of(dir),
        path: dir.to_path_buf(),
        hand_ins: BTreeMap::new(),
        ignored: Vec::new(),
    };
    for unit in units {
        let (name, hand_in) = match unit {
            CheckUnit::Pair(pair) => (pair.name.clone(), HandIn::Pair(pair)),
            CheckUnit::Single {
                name,
                source,
                missing_partner,
            } => {
                let found = source
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned());
                let missing = missing_partner
                    .as_deref()
                    .and_then(Path::file_name)
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "its partner".into());
                let text = format!(
                    "{missing} is missing ({} is there)",
                    found.unwrap_or_default()
                );
                (name, HandIn::Partial(text))
            }
        };
        match Problem::from_name(&name) {
            Ok(p) => {
                s.hand_ins.insert(ProblemKey::of(p), hand_in);
            }
            Err(_) => s.ignored.push(name),
        }
    }
    Ok(Some(s))
}
