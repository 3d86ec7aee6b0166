//! Finding shader pairs: command-line paths -> the pairs and single files to check.
//!
//! In: files, directories, or a problem name. A file's stage comes from its name,
//! which is exactly `vsNAME.txt` / `fsNAME.txt` (the course's convention) or
//! `NAME.vert` / `NAME.frag`, without regard to case (`VsX.TXT`, as Windows
//! hand-ins come); nothing else is a shader (an editor's backup `fsX.txt~` or
//! `fsX.txt.orig` is not). Every command finds pairs here. A file is checked
//! together with its partner when the partner exists (`vsX.txt` <-> `fsX.txt`,
//! `x.vert` <-> `x.frag`, names compared without case), and a framework file
//! whose partner is missing says so ([`CheckUnit::Single::missing_partner`]);
//! with [`Pairing::Standalone`] (generic GLSL, `--free-interface`) a file stands
//! alone unless both are named. A directory stands for every shader in it. Out:
//! [`CheckUnit`]s with the files' bytes, paths kept as given so messages stay
//! relative. Refuses a missing path, an unreadable file, a file whose stage
//! cannot be told from its name, and an unknown problem name (listing the names
//! there are and suggesting the closest).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::diagnostic::{Diagnostic, Origin};
use super::{PairSources, ShaderSource, Stage};

#[derive(Debug, thiserror::Error)]
pub enum DiscoverError {
    #[error("{}: no such file or directory", .0.display())]
    NotFound(PathBuf),
    #[error("{}: cannot be read: {source}", path.display())]
    Unreadable {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{}: cannot tell the stage from the name; name shaders vsNAME.txt / fsNAME.txt or NAME.vert / NAME.frag",
        .0.display()
    )]
    UnknownStage(PathBuf),
    #[error("{}: no shader files (vsNAME.txt, fsNAME.txt, *.vert, *.frag) in it", .0.display())]
    NoShaders(PathBuf),
    #[error("no shader pair named `{name}` in {}{}; available: {}",
        dir.display(),
        suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default(),
        if available.is_empty() { "none".to_string() } else { available.join(", ") })]
    UnknownName {
        name: String,
        dir: PathBuf,
        available: Vec<String>,
        suggestion: Option<String>,
    },
    #[error("{}: {}", path.display(), partner_words(partner))]
    NoPartner { path: PathBuf, partner: PathBuf },
    #[error(
        "{} and {} are both the {} shader of `{name}` (pairs are matched without regard to case); rename or remove one",
        first.display(), second.display(), stage.name()
    )]
    Ambiguous {
        name: String,
        stage: Stage,
        first: PathBuf,
        second: PathBuf,
    },
}

/// What `check` compiles: a pair, or a file checked alone.
#[derive(Debug, Clone)]
pub enum CheckUnit {
    Pair(PairSources),
    Single {
        name: String,
        source: ShaderSource,
        /// The partner a framework file needs and does not have (`vsX.txt`
        /// without `fsX.txt`); `None` for a file meant to stand alone.
        missing_partner: Option<PathBuf>,
    },
}

/// The error for a file whose partner does not exist, as every command says it.
pub fn missing_partner(file: &Path, partner: &Path) -> Diagnostic {
    Diagnostic::error(
        Origin::Io,
        file,
        format!(
            "{}; a shader pair needs both files to be drawn",
            partner_words(partner)
        ),
    )
}

/// What is wrong with a partner that is not a usable file: it is not there,
/// it is a link to nothing, or it is something else (a folder, a FIFO, a
/// device), said as what it is.
fn partner_words(partner: &Path) -> String {
    let name = partner.display();
    match (
        std::fs::symlink_metadata(partner),
        std::fs::metadata(partner),
    ) {
        (Ok(link), Err(_)) if link.file_type().is_symlink() => {
            let target = std::fs::read_link(partner).unwrap_or_default();
            format!(
                "its partner {name} is a link to {}, which does not exist",
                target.display()
            )
        }
        (_, Ok(meta)) => match crate::input::what_it_is(&meta) {
            Some(what) => format!("its partner {name} is {what}, not a file"),
            None => format!("its partner {name} cannot be read"),
        },
        _ => format!("its partner {name} does not exist"),
    }
}

/// Whether files are paired with their partners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    /// The course's pairs: a file goes with its partner, and a missing partner
    /// is reported.
    Partners,
    /// Generic GLSL files (piglit's compiler tests): each file stands alone
    /// unless both files of a pair are named on the command line.
    Standalone,
}

/// How a file is named, which decides its partner's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Naming {
    /// `vsNAME.ext` / `fsNAME.ext`
    Prefix,
    /// `NAME.vert` / `NAME.frag`
    Ending,
}

/// A file's stage and pair name from its file name.
pub fn stage_of(path: &Path) -> Option<(Stage, String)> {
    stage_and_naming(path).map(|(s, n, _)| (s, n))
}

/// `file` without `suffix`, compared without case.
fn strip_suffix_nocase<'a>(file: &'a str, suffix: &str) -> Option<&'a str> {
    let cut = file.len().checked_sub(suffix.len())?;
    (file.is_char_boundary(cut) && file[cut..].eq_ignore_ascii_case(suffix)).then(|| &file[..cut])
}

fn stage_and_naming(path: &Path) -> Option<(Stage, String, Naming)> {
    let file = path.file_name()?.to_str()?;
    if let Some(stem) = strip_suffix_nocase(file, ".vert") {
        return (!stem.is_empty()).then(|| (Stage::Vertex, stem.to_string(), Naming::Ending));
    }
    if let Some(stem) = strip_suffix_nocase(file, ".frag") {
        return (!stem.is_empty()).then(|| (Stage::Fragment, stem.to_string(), Naming::Ending));
    }
    let prefix = file.get(..2)?;
    let stage = if prefix.eq_ignore_ascii_case("vs") {
        Stage::Vertex
    } else if prefix.eq_ignore_ascii_case("fs") {
        Stage::Fragment
    } else {
        return None;
    };
    // Exactly `vsNAME.txt`: an editor's backup (`fsX.txt~`), a copy
    // (`fsX.txt.orig`, `fsX.old.txt`) or a swap file is not a shader.
    let rest = &file[2..];
    let (name, ext) = rest.rsplit_once('.')?;
    let plain = !name.is_empty() && !name.contains('.') && ext.eq_ignore_ascii_case("txt");
    plain.then(|| (stage, name.to_string(), Naming::Prefix))
}

/// The partner file's path as the course names it (which may not exist).
pub fn partner_path(path: &Path) -> Option<PathBuf> {
    let (stage, name, naming) = stage_and_naming(path)?;
    let file = path.file_name()?.to_str()?;
    let partner = match (naming, stage) {
        (Naming::Ending, Stage::Vertex) => format!("{name}.frag"),
        (Naming::Ending, Stage::Fragment) => format!("{name}.vert"),
        (Naming::Prefix, Stage::Vertex) => format!("fs{}", &file[2..]),
        (Naming::Prefix, Stage::Fragment) => format!("vs{}", &file[2..]),
    };
    Some(path.with_file_name(partner))
}

/// The partner file that exists beside `path`: the course's spelling, or a
/// file of the other stage whose name differs only in case (`VsX.txt` with
/// `fsx.TXT`). Two such files (`VSDUP.txt` and `vsDup.txt` beside
/// `fsDup.txt`) are ambiguous: an error naming both.
pub fn existing_partner(path: &Path) -> Result<Option<PathBuf>, DiscoverError> {
    let Some(exact) = partner_path(path) else {
        return Ok(None);
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(exact.is_file().then_some(exact));
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| path.with_file_name(e.file_name()))
        .filter(|p| are_partners(path, p) && p.is_file())
        .collect();
    found.sort();
    if let [first, second, ..] = &found[..] {
        let (stage, name, _) =
            stage_and_naming(first).ok_or_else(|| DiscoverError::UnknownStage(first.clone()))?;
        return Err(DiscoverError::Ambiguous {
            name,
            stage,
            first: first.clone(),
            second: second.clone(),
        });
    }
    Ok(found.into_iter().next())
}

/// Reads one shader file.
pub fn read_source(path: &Path, stage: Stage) -> Result<ShaderSource, DiscoverError> {
    let bytes = crate::input::read(path, crate::input::Kind::Shader).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            DiscoverError::NotFound(path.to_path_buf())
        } else {
            DiscoverError::Unreadable {
                path: path.to_path_buf(),
                source,
            }
        }
    })?;
    Ok(ShaderSource::new(path, bytes, stage))
}

fn read_pair(name: String, vertex: &Path, fragment: &Path) -> Result<PairSources, DiscoverError> {
    Ok(PairSources {
        name,
        vertex: read_source(vertex, Stage::Vertex)?,
        fragment: read_source(fragment, Stage::Fragment)?,
    })
}

type ShaderFile = (PathBuf, Stage, String, Naming);

/// The shader files directly inside `dir`, sorted, as (path, stage, name,
/// naming); refuses a folder where two files of one stage differ only in
/// case ([`shader_files_apart`]).
fn shader_files(dir: &Path) -> Result<Vec<ShaderFile>, DiscoverError> {
    let (files, mut ambiguous) = shader_files_apart(dir)?;
    match ambiguous.is_empty() {
        true => Ok(files),
        false => Err(ambiguous.remove(0)),
    }
}

/// The shader files directly inside `dir`, and apart from them, as errors,
/// each group of files of one stage whose names differ only in case: which
/// one would be the pair's is a guess (`VSDUP.txt` and `vsDup.txt`).
fn shader_files_apart(dir: &Path) -> Result<(Vec<ShaderFile>, Vec<DiscoverError>), DiscoverError> {
    let entries = std::fs::read_dir(dir).map_err(|source| DiscoverError::Unreadable {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<ShaderFile> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file())
        .filter_map(|p| stage_and_naming(&p).map(|(s, n, k)| (p, s, n, k)))
        .collect();
    files.sort_by(|a, b| a.0.cmp(&b.0));
    let key = |f: &ShaderFile| (f.1, f.3, f.2.to_lowercase());
    let mut groups: BTreeMap<(Stage, Naming, String), Vec<&ShaderFile>> = BTreeMap::new();
    for f in &files {
        groups.entry(key(f)).or_default().push(f);
    }
    let ambiguous: Vec<DiscoverError> = groups
        .values()
        .filter(|g| g.len() > 1)
        .map(|g| DiscoverError::Ambiguous {
            name: g[1].2.clone(),
            stage: g[0].1,
            first: g[0].0.clone(),
            second: g[1].0.clone(),
        })
        .collect();
    // The name of a pair either of whose stages is ambiguous: none of its
    // files is read.
    let unclear: Vec<(Naming, String)> = groups
        .iter()
        .filter(|(_, g)| g.len() > 1)
        .map(|((_, naming, name), _)| (*naming, name.clone()))
        .collect();
    files.retain(|f| !unclear.contains(&(f.3, f.2.to_lowercase())));
    Ok((files, ambiguous))
}

/// The units of a folder as [`discover`] finds them, with the pairs whose
/// files are ambiguous left out and said apart (a class's folder is graded
/// with its other pairs).
pub fn discover_folder(dir: &Path) -> Result<(Vec<CheckUnit>, Vec<DiscoverError>), DiscoverError> {
    let (files, ambiguous) = shader_files_apart(dir)?;
    if files.is_empty() && ambiguous.is_empty() {
        return Err(DiscoverError::NoShaders(dir.to_path_buf()));
    }
    let files: Vec<PathBuf> = files.into_iter().map(|(p, ..)| p).collect();
    Ok((units(files, &[], Pairing::Partners)?, ambiguous))
}

/// The two files of a pair in a folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PairFiles {
    pub name: String,
    pub vertex: PathBuf,
    pub fragment: PathBuf,
}

/// The complete pairs directly inside `dir` (both files exist), sorted by
/// name without case: what `render NAME` can draw and the viewer cycles.
pub fn pairs_in(dir: &Path) -> Result<Vec<PairFiles>, DiscoverError> {
    // Keyed by the naming and the name without case (`vsX.txt` pairs with
    // `FSx.TXT`, not with `x.frag`); the vertex file's spelling names the pair.
    type Slot = (String, Option<PathBuf>, Option<PathBuf>);
    let mut pairs: BTreeMap<(Naming, String), Slot> = BTreeMap::new();
    for (path, stage, name, naming) in shader_files(dir)? {
        let slot = pairs
            .entry((naming, name.to_lowercase()))
            .or_insert_with(|| (name.clone(), None, None));
        match stage {
            Stage::Vertex => {
                slot.0 = name;
                slot.1.get_or_insert(path);
            }
            Stage::Fragment => {
                slot.2.get_or_insert(path);
            }
        }
    }
    let mut complete: Vec<PairFiles> = pairs
        .into_values()
        .filter_map(|(name, v, f)| {
            Some(PairFiles {
                name,
                vertex: v?,
                fragment: f?,
            })
        })
        .collect();
    complete.sort_by_key(|p| p.name.to_lowercase());
    Ok(complete)
}

/// Resolves command-line paths to the course's pairs ([`Pairing::Partners`]).
pub fn discover(paths: &[PathBuf]) -> Result<Vec<CheckUnit>, DiscoverError> {
    discover_with(paths, Pairing::Partners)
}

/// Resolves command-line paths to what `check` compiles. A pair named twice
/// (both files given, or a file and its directory) is checked once.
pub fn discover_with(paths: &[PathBuf], pairing: Pairing) -> Result<Vec<CheckUnit>, DiscoverError> {
    let mut files: Vec<PathBuf> = Vec::new();
    // The files named one by one (not found in a named folder).
    let mut named: Vec<PathBuf> = Vec::new();
    for path in paths {
        if path.is_dir() {
            let found = shader_files(path)?;
            if found.is_empty() {
                return Err(DiscoverError::NoShaders(path.clone()));
            }
            files.extend(found.into_iter().map(|(p, ..)| p));
        } else if path.is_file() {
            if stage_of(path).is_none() {
                return Err(DiscoverError::UnknownStage(path.clone()));
            }
            files.push(path.clone());
            named.push(path.clone());
        } else {
            return Err(DiscoverError::NotFound(path.clone()));
        }
    }

    units(files, &named, pairing)
}

/// The pairs and single files of `files` (`named`: the ones named one by
/// one), each once.
fn units(
    files: Vec<PathBuf>,
    named: &[PathBuf],
    pairing: Pairing,
) -> Result<Vec<CheckUnit>, DiscoverError> {
    // Group by the vertex file's path (a fragment file stands for its partner).
    let mut units: BTreeMap<PathBuf, CheckUnit> = BTreeMap::new();
    let mut order: Vec<PathBuf> = Vec::new();
    for file in files {
        let (stage, name) =
            stage_of(&file).ok_or_else(|| DiscoverError::UnknownStage(file.clone()))?;
        let partner = match pairing {
            Pairing::Partners => existing_partner(&file)?,
            Pairing::Standalone if named.contains(&file) => named_partner(&file, named),
            Pairing::Standalone => None,
        };
        let (vertex, fragment) = match (stage, partner.clone()) {
            (Stage::Vertex, Some(p)) => (file.clone(), Some(p)),
            (Stage::Fragment, Some(p)) => (p, Some(file.clone())),
            (_, None) => (file.clone(), None),
        };
        let key = std::fs::canonicalize(&vertex).unwrap_or_else(|_| vertex.clone());
        if units.contains_key(&key) {
            continue;
        }
        let unit = match fragment {
            Some(fragment) => CheckUnit::Pair(read_pair(name, &vertex, &fragment)?),
            None => CheckUnit::Single {
                name,
                source: read_source(&file, stage)?,
                missing_partner: match pairing {
                    Pairing::Partners => partner_path(&file),
                    Pairing::Standalone => None,
                },
            },
        };
        order.push(key.clone());
        units.insert(key, unit);
    }
    Ok(order.into_iter().filter_map(|k| units.remove(&k)).collect())
}

/// `file`'s partner among the files named on the command line.
fn named_partner(file: &Path, named: &[PathBuf]) -> Option<PathBuf> {
    named
        .iter()
        .find(|p| p.parent() == file.parent() && are_partners(file, p))
        .cloned()
}

/// Whether two file names are the two stages of one pair: the other stage,
/// the same naming, the same name without case.
fn are_partners(a: &Path, b: &Path) -> bool {
    match (stage_and_naming(a), stage_and_naming(b)) {
        (Some((sa, na, ka)), Some((sb, nb, kb))) => {
            sa != sb && ka == kb && na.eq_ignore_ascii_case(&nb)
        }
        _ => false,
    }
}

/// The pair the runner draws: `name_or_path` is a problem name, matched
/// case-insensitively in `shader_dir` (`phong_b` -> `vsPhong_b.txt` +
/// `fsPhong_b.txt`), or a path to either file of a pair.
pub fn find_pair(shader_dir: &Path, name_or_path: &str) -> Result<PairSources, DiscoverError> {
    let as_path = Path::new(name_or_path);
    if as_path.is_file() {
        let (stage, name) =
            stage_of(as_path).ok_or_else(|| DiscoverError::UnknownStage(as_path.to_path_buf()))?;
        let Some(partner) = existing_partner(as_path)? else {
            return Err(DiscoverError::NoPartner {
                path: as_path.to_path_buf(),
                partner: partner_path(as_path)
                    .ok_or_else(|| DiscoverError::UnknownStage(as_path.to_path_buf()))?,
            });
        };
        return match stage {
            Stage::Vertex => read_pair(name, as_path, &partner),
            Stage::Fragment => read_pair(name, &partner, as_path),
        };
    }
    if !shader_dir.is_dir() {
        return Err(DiscoverError::NotFound(shader_dir.to_path_buf()));
    }
    let complete = pairs_in(shader_dir)?;
    let wanted = name_or_path.to_lowercase();
    if let Some(p) = complete.iter().find(|p| p.name.to_lowercase() == wanted) {
        return read_pair(p.name.clone(), &p.vertex, &p.fragment);
    }
    let available: Vec<String> = complete.iter().map(|p| p.name.clone()).collect();
    let suggestion =
        crate::suggest::closest(&wanted, available.iter().map(String::as_str)).map(str::to_string);
    Err(DiscoverError::UnknownName {
        name: name_or_path.to_string(),
        dir: shader_dir.to_path_buf(),
        available,
        suggestion,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_partner_that_is_not_a_file_is_said_as_what_it_is() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir(d.join("fsA.txt")).unwrap();
        std::os::unix::fs::symlink("nowhere.txt", d.join("fsB.txt")).unwrap();
        let words = |name: &str| partner_words(&d.join(name));
        assert!(words("fsA.txt").ends_with("is a folder, not a file"));
        assert!(words("fsB.txt").ends_with("is a link to nowhere.txt, which does not exist"));
        assert!(words("fsC.txt").ends_with("does not exist"));
    }

    fn touch(dir: &Path, name: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, format!("// {name}\n")).unwrap();
        p
    }

    #[test]
    fn two_files_of_one_stage_differing_only_in_case_are_ambiguous() {
        let dir = tempfile::tempdir().unwrap();
        let upper = touch(dir.path(), "VSDUP.txt");
        let lower = touch(dir.path(), "vsDup.txt");
        let fragment = touch(dir.path(), "fsDup.txt");
        for err in [
            discover(&[dir.path().to_path_buf()]).unwrap_err(),
            discover(std::slice::from_ref(&fragment)).unwrap_err(),
            find_pair(dir.path(), "dup").unwrap_err(),
        ] {
            let DiscoverError::Ambiguous {
                first,
                second,
                stage,
                ..
            } = &err
            else {
                panic!("{err}");
            };
            assert_eq!(*stage, Stage::Vertex);
            assert_eq!((first, second), (&upper, &lower), "{err}");
        }
        // A class's folder: the other pairs, and the ambiguous one apart.
        touch(dir.path(), "vsOther.txt");
        touch(dir.path(), "fsOther.txt");
        let (units, ambiguous) = discover_folder(dir.path()).unwrap();
        assert_eq!(units.len(), 1);
        assert!(matches!(&units[0], CheckUnit::Pair(p) if p.name == "Other"));
        assert!(matches!(&ambiguous[..], [DiscoverError::Ambiguous { name, .. }] if name == "Dup"));
        // With one of them gone, the pair is found again.
        std::fs::remove_file(&upper).unwrap();
        assert_eq!(discover(&[fragment]).unwrap().len(), 1);
    }

    #[test]
    fn stages_and_partners_follow_the_file_name() {
        assert_eq!(
            stage_of(Path::new("glsl/vsPhong_b.txt")),
            Some((Stage::Vertex, "Phong_b".to_string()))
        );
        assert_eq!(
            stage_of(Path::new("x/toon.frag")),
            Some((Stage::Fragment, "toon".to_string()))
        );
        assert_eq!(stage_of(Path::new("notes.txt")), None);
        assert_eq!(stage_of(Path::new(".vert")), None);
        assert_eq!(
            partner_path(Path::new("glsl/fsPhong_b.txt")),
            Some(PathBuf::from("glsl/vsPhong_b.txt"))
        );
        assert_eq!(
            partner_path(Path::new("a/toon.vert")),
            Some(PathBuf::from("a/toon.frag"))
        );
    }

    #[test]
    fn a_directory_yields_pairs_and_lone_files_once_each() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let vs = touch(d, "vsA.txt");
        touch(d, "fsA.txt");
        touch(d, "fsLone.txt");
        touch(d, "b.vert");
        touch(d, "b.frag");
        touch(d, "README.md");
        let units = discover(&[d.to_path_buf(), vs]).unwrap();
        let names: Vec<String> = units
            .iter()
            .map(|u| match u {
                CheckUnit::Pair(p) => format!("pair {}", p.name),
                CheckUnit::Single { name, source, .. } => {
                    format!("single {name} {:?}", source.stage)
                }
            })
            .collect();
        assert_eq!(names, vec!["pair b", "pair A", "single Lone Fragment"]);
    }

    #[test]
    fn missing_paths_and_nameless_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let err = discover(&[dir.path().join("nope")]).unwrap_err();
        assert!(matches!(err, DiscoverError::NotFound(_)));
        let notes = touch(dir.path(), "notes.txt");
        let err = discover(&[notes]).unwrap_err();
        assert!(err.to_string().contains("cannot tell the stage"), "{err}");
        let err = discover(&[dir.path().to_path_buf()]).unwrap_err();
        assert!(matches!(err, DiscoverError::NoShaders(_)), "{err}");
    }

    #[test]
    fn find_pair_matches_names_case_insensitively_and_suggests() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        touch(d, "vsPhong_b.txt");
        touch(d, "fsPhong_b.txt");
        touch(d, "vsToon.txt");
        touch(d, "fsToon.txt");
        touch(d, "vsHalf.txt");
        let pair = find_pair(d, "phong_b").unwrap();
        assert_eq!(pair.name, "Phong_b");
        assert!(pair.vertex.path.ends_with("vsPhong_b.txt"));
        assert!(pair.fragment.path.ends_with("fsPhong_b.txt"));
        let by_path = find_pair(d, d.join("fsToon.txt").to_str().unwrap()).unwrap();
        assert_eq!(by_path.name, "Toon");
        let err = find_pair(d, "phong_c").unwrap_err();
        let text = err.to_string();
        assert!(text.contains("did you mean `Phong_b`?"), "{text}");
        assert!(text.contains("available: Phong_b, Toon"), "{text}");
        let err = find_pair(d, d.join("vsHalf.txt").to_str().unwrap()).unwrap_err();
        assert!(matches!(err, DiscoverError::NoPartner { .. }), "{err}");
    }
}
