//! Finding the hand-ins: submissions and classes.
//!
//! In: the paths given to `grade`. Out: [`Submission`]s, each with one entry per
//! problem found (a pair, or the file whose partner is missing). A folder that
//! holds shader files is one submission; a folder that holds none but folders
//! is a class, one submission per subfolder (sorted by name; hidden folders,
//! `__MACOSX/` and the report folder `grade` writes left out). A student's
//! shader files are found where students put them ([`shader_folder`]): in
//! the folder itself, in its `glsl/` (what `shadelab init` lays out), in
//! `shaders/` (the course viewer's folder), or one folder deeper (an archive
//! extracted into a folder of its own name); the submission is named after
//! the student's folder. File names follow the assignment, case-insensitively
//! (`VsPhong_B.TXT` pairs with `fsphong_b.txt`), read as `check` reads them (a
//! BOM and CRLF are fine).
//! Refuses: paths that do not exist, files instead of folders, folders with
//! neither shader files nor subfolders.

use crate::compiler::discover::{discover_folder, CheckUnit, DiscoverError};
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
    /// The name of its report page and pictures' folder: unique in the
    /// class (see [`assign_pages`]).
    pub page: String,
    pub path: PathBuf,
    pub hand_ins: BTreeMap<ProblemKey, HandIn>,
    /// Shader pairs whose names are not problems of the assignment.
    pub ignored: Vec<String>,
    /// Where shader files were looked for, when none were found: the
    /// student gets one finding naming these, not one per problem.
    pub looked_in: Vec<PathBuf>,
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
        // The path itself is a student's folder when it (or its `glsl/` or
        // `shaders/`) holds shader files; else a class. A class of one
        // student is still a class, so no deeper look here.
        if let Some(found) = shader_folder_within(path, 0) {
            if let Some(mut s) = read_submission(&found)? {
                s.name = name_of(path);
                out.push(s);
                continue;
            }
        }
        let mut folders: Vec<PathBuf> =
            subfolders(path).map_err(|source| DiscoverError::Unreadable {
                path: path.clone(),
                source,
            })?;
        if folders.is_empty() {
            return Err(SubmissionError::Empty(path.clone()));
        }
        folders.sort();
        for folder in folders {
            let found = match shader_folder(&folder) {
                Some(f) => read_submission(&f)?,
                None => None,
            };
            out.push(match found {
                Some(s) => Submission {
                    name: name_of(&folder),
                    ..s
                },
                None => Submission {
                    name: name_of(&folder),
                    page: String::new(),
                    path: folder.clone(),
                    hand_ins: BTreeMap::new(),
                    ignored: Vec::new(),
                    looked_in: places_looked(&folder, 1),
                },
            });
        }
    }
    assign_pages(&mut out);
    Ok(out)
}

/// The submission of one student in `path` (a Gradescope upload), as
/// [`find_submissions`] reads it; where no shader files are found in it at
/// all, the student's submission without shaders (its one finding says
/// where they were looked for), not a class of empty folders or a usage
/// error: the student gets a result that says what is wrong.
pub fn find_one_submission(path: &Path) -> Result<Vec<Submission>, SubmissionError> {
    let nothing = || {
        let mut one = vec![Submission {
            name: name_of(path),
            page: String::new(),
            path: path.to_path_buf(),
            hand_ins: BTreeMap::new(),
            ignored: Vec::new(),
            looked_in: places_looked(path, 1),
        }];
        assign_pages(&mut one);
        one
    };
    match find_submissions(&[path.to_path_buf()]) {
        Ok(subs)
            if subs
                .iter()
                .all(|s| s.hand_ins.is_empty() && !s.looked_in.is_empty()) =>
        {
            Ok(nothing())
        }
        Err(SubmissionError::Empty(_)) => Ok(nothing()),
        other => other,
    }
}

/// Gives each submission its report page's name: its name as a file name
/// ([`super::slug`]), numbered where that is taken (`gr__e`, `gr__e-2` for
/// `grüße` and `größe`; two folders named `alice`), unique ignoring case (a
/// report copied to a case-insensitive disk keeps them apart), never the
/// report's own `index`.
pub fn assign_pages(subs: &mut [Submission]) {
    let mut taken = std::collections::HashSet::from(["index".to_string()]);
    for s in subs {
        let base = super::slug(&s.name);
        let mut page = base.clone();
        let mut n = 2;
        while !taken.insert(page.to_lowercase()) {
            page = format!("{base}-{n}");
            n += 1;
        }
        s.page = page;
    }
}

/// The folders of `dir` that can be students or hold their files: not
/// hidden (`.git`, `.github`), not a macOS archive's `__MACOSX`, and not a
/// report `grade` wrote (it carries `report::html::MARKER`).
fn subfolders(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    Ok(std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .filter(|p| !p.join(super::report::html::MARKER).is_file())
        .filter(|p| {
            !p.file_name().is_some_and(|n| {
                let n = n.to_string_lossy();
                n.starts_with('.') || n == "__MACOSX"
            })
        })
        .collect())
}

/// Whether `dir` holds shader files of its own (not in subfolders).
fn holds_shaders(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|e| {
            let path = e.path();
            path.is_file() && crate::compiler::discover::stage_of(&path).is_some()
        })
    })
}

/// The folders a student's shader files are looked for in, from `dir`, in
/// order: `dir` itself, its `glsl/` and `shaders/` (any case), and the same
/// one folder deeper (`depth` times) when a folder holds a single folder
/// (an extracted archive).
fn places_looked(dir: &Path, depth: u32) -> Vec<PathBuf> {
    fn within(dir: &Path, depth: u32, out: &mut Vec<PathBuf>) {
        out.push(dir.to_path_buf());
        let folders = subfolders(dir).unwrap_or_default();
        for want in ["glsl", "shaders"] {
            out.extend(folders.iter().cloned().filter(|f| {
                f.file_name()
                    .is_some_and(|n| n.to_string_lossy().eq_ignore_ascii_case(want))
            }));
        }
        if let ([only], true) = (folders.as_slice(), depth > 0) {
            within(only, depth - 1, out);
        }
    }
    let mut out = Vec::new();
    within(dir, depth, &mut out);
    out.dedup();
    out
}

/// Where a student's shader files are, from their folder `dir`: the first
/// of [`places_looked`] that holds any.
pub fn shader_folder(dir: &Path) -> Option<PathBuf> {
    shader_folder_within(dir, 1)
}

fn shader_folder_within(dir: &Path, depth: u32) -> Option<PathBuf> {
    places_looked(dir, depth)
        .into_iter()
        .find(|p| holds_shaders(p))
}

/// The submission in `dir`, or `None` when it holds no shader files.
fn read_submission(dir: &Path) -> Result<Option<Submission>, SubmissionError> {
    // A pair whose files are ambiguous (`VSTOON.txt` beside `vsToon.txt`)
    // is that problem's finding; the student's other problems are graded.
    let (units, ambiguous) = match discover_folder(dir) {
        Ok(found) => found,
        Err(DiscoverError::NoShaders(_)) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let mut s = Submission {
        name: name_of(dir),
        page: String::new(),
        path: dir.to_path_buf(),
        hand_ins: BTreeMap::new(),
        ignored: Vec::new(),
        looked_in: Vec::new(),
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
    for e in ambiguous {
        if let DiscoverError::Ambiguous { name, .. } = &e {
            match Problem::from_name(name) {
                Ok(p) => {
                    s.hand_ins
                        .insert(ProblemKey::of(p), HandIn::Partial(e.to_string()));
                }
                Err(_) => s.ignored.push(name.clone()),
            }
        }
    }
    Ok(Some(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(dir: &Path, name: &str) {
        std::fs::create_dir_all(dir).unwrap();
        for stage in ["vs", "fs"] {
            std::fs::write(dir.join(format!("{stage}{name}.txt")), "#version 150\n").unwrap();
        }
    }

    #[test]
    fn every_submission_gets_its_own_page() {
        let class = tempfile::tempdir().unwrap();
        let other = tempfile::tempdir().unwrap();
        for name in ["grüße", "größe", "gr__e", "Alice", "index", "gr__e-2"] {
            pair(&class.path().join(name).join("glsl"), "Phong_b");
        }
        pair(&other.path().join("alice"), "Phong_b");
        let subs = find_submissions(&[class.path().into(), other.path().join("alice")]).unwrap();
        let pages: Vec<&str> = subs.iter().map(|s| s.page.as_str()).collect();
        let mut unique: Vec<String> = pages.iter().map(|p| p.to_lowercase()).collect();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), subs.len(), "{pages:?}");
        assert!(!unique.contains(&"index".to_string()), "{pages:?}");
        // Names that are already file names keep them where they come first.
        assert_eq!(
            subs.iter().find(|s| s.name == "Alice").unwrap().page,
            "Alice"
        );
        assert_eq!(
            subs.iter().find(|s| s.name == "alice").unwrap().page,
            "alice-2"
        );
    }

    fn problems(s: &Submission) -> Vec<&'static str> {
        s.hand_ins.keys().map(|k| k.problem().name()).collect()
    }

    #[test]
    fn a_class_is_read_in_every_layout_students_hand_in() {
        let class = tempfile::tempdir().unwrap();
        let c = class.path();
        pair(&c.join("anna"), "Phong_b");
        pair(&c.join("ben/glsl"), "Toon");
        pair(&c.join("cleo/Shaders"), "Halflife");
        pair(&c.join("dev/dev-lab3/glsl"), "UV");
        pair(&c.join("eve/eve"), "Aniso");
        pair(&c.join("__MACOSX/anna"), "Phong_b");
        pair(&c.join(".git/x"), "Phong_b");
        std::fs::create_dir_all(c.join("grade-report")).unwrap();
        std::fs::write(
            c.join("grade-report")
                .join(super::super::report::html::MARKER),
            "",
        )
        .unwrap();
        std::fs::create_dir_all(c.join("fred/notes")).unwrap();
        let subs = find_submissions(&[c.to_path_buf()]).unwrap();
        let names: Vec<&str> = subs.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["anna", "ben", "cleo", "dev", "eve", "fred"]);
        let found: Vec<Vec<&str>> = subs.iter().map(problems).collect();
        assert_eq!(found[0], ["Phong_b"]);
        assert_eq!(found[1], ["Toon"]);
        assert_eq!(found[2], ["Halflife"]);
        assert_eq!(found[3], ["UV"]);
        assert_eq!(found[4], ["Aniso"]);
        assert!(found[5].is_empty());
        // fred has no shader files: where they were looked for, for his one
        // finding; the others were found.
        assert_eq!(subs[5].looked_in, [c.join("fred"), c.join("fred/notes")]);
        assert!(subs[..5].iter().all(|s| s.looked_in.is_empty()));
    }

    #[test]
    fn a_class_of_one_student_is_still_a_class() {
        let class = tempfile::tempdir().unwrap();
        pair(&class.path().join("anna/glsl"), "Toon");
        let subs = find_submissions(&[class.path().to_path_buf()]).unwrap();
        assert_eq!(subs.len(), 1);
        assert_eq!(subs[0].name, "anna");
        assert_eq!(problems(&subs[0]), ["Toon"]);
        // The student's own folder, given alone, is that student.
        let subs = find_submissions(&[class.path().join("anna")]).unwrap();
        assert_eq!(
            (subs[0].name.as_str(), problems(&subs[0])),
            ("anna", vec!["Toon"])
        );
    }
}
