//! Files a user asked for: written whole or not at all, never raced, never
//! surprising. Every command that writes a picture, a report or a SPIR-V file
//! goes through here.
//!
//! In: a destination (a path the user named, or a folder and a stem for a name
//! shadelab picks) and the bytes or picture to write. Out: the file, complete.
//! The policy, the same for every command:
//! - A named output (`-o FILE`, `--float FILE`, `--diff FILE`, `build --out DIR`'s
//!   files) replaces what is there, by writing a temporary file beside it and
//!   renaming it into place: an interrupted run leaves the old file whole.
//! - A picked name (`STEM.png`, else `STEM-1.png`, `-2`, ...) never replaces a
//!   file: the finished temporary file is linked to the first free name
//!   exclusively, so concurrent runs in one folder each get their own file.
//! - Refused before any work ([`check_outputs`]): an output that is also an
//!   input, two outputs on one path, an extension that does not match the
//!   format written, an output path that is a folder.

use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

/// What is written, and the extensions it may carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Exr,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Exr => "exr",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Format::Png => "PNG",
            Format::Exr => "OpenEXR",
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(
        "{path}: a {format} file is written there, but its name does not end in .{ext}",
        path = path.display(),
        format = format.name(),
        ext = format.extension()
    )]
    Extension { path: PathBuf, format: Format },
    #[error("{path} is an input of this command and would be overwritten by its output", path = path.display())]
    SameAsInput { path: PathBuf },
    #[error("{path} is named for two outputs", path = path.display())]
    Twice { path: PathBuf },
    #[error("{path} is a folder; not replacing it", path = path.display())]
    IsFolder { path: PathBuf },
    #[error("cannot write {path}: {source}", path = path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {message}", path = path.display())]
    Encode { path: PathBuf, message: String },
}

/// Whether two paths name the same file: the same inode when both exist, else
/// the same absolute path (a missing file's folder resolved).
pub fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => absolute(a) == absolute(b),
    }
}

fn absolute(p: &Path) -> PathBuf {
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::canonicalize(&parent)
        .unwrap_or_else(|_| std::path::absolute(&parent).unwrap_or(parent))
        .join(name)
}

/// A command's picture outputs: an 8-bit PNG and an optional float EXR, as
/// [`check_outputs`] takes them.
pub fn picture_outputs<'a>(
    png: Option<&'a Path>,
    exr: Option<&'a Path>,
) -> Vec<(&'a Path, Format)> {
    png.map(|p| (p, Format::Png))
        .into_iter()
        .chain(exr.map(|p| (p, Format::Exr)))
        .collect()
}

/// Checks a command's outputs before it does any work: each has its format's
/// extension, none is an input, none is named twice, none is a folder.
pub fn check_outputs(outputs: &[(&Path, Format)], inputs: &[&Path]) -> Result<(), OutputError> {
    for (i, (path, format)) in outputs.iter().enumerate() {
        let ext_ok = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case(format.extension()));
        if !ext_ok {
            return Err(OutputError::Extension {
                path: path.to_path_buf(),
                format: *format,
            });
        }
        if path.is_dir() {
            return Err(OutputError::IsFolder {
                path: path.to_path_buf(),
            });
        }
        if inputs.iter().any(|input| same_file(path, input)) {
            return Err(OutputError::SameAsInput {
                path: path.to_path_buf(),
            });
        }
        if outputs[..i].iter().any(|(other, _)| same_file(path, other)) {
            return Err(OutputError::Twice {
                path: path.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// The file being written: a hidden temporary file in the destination's folder.
type Staged = BufWriter<tempfile::NamedTempFile>;

fn stage(dir: &Path, name: &str) -> Result<Staged, OutputError> {
    use std::os::unix::fs::PermissionsExt;
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        // What a plain create would give (the umask applies), not 0600.
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)
        .map(BufWriter::new)
        .map_err(|source| OutputError::Io {
            path: dir.join(name),
            source,
        })
}

fn finish(staged: Staged, path: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = staged.into_inner().map_err(|e| io(e.into_error()))?;
    file.as_file().sync_data().map_err(io)?;
    Ok(file)
}

/// Writes `path` whole or not at all, replacing what is there (a named output).
pub fn write_replacing(
    path: &Path,
    write: impl FnOnce(&mut Staged) -> Result<(), String>,
) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(OutputError::IsFolder {
            path: path.to_path_buf(),
        });
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let mut staged = stage(path.parent().unwrap_or(Path::new(".")), &name)?;
    write(&mut staged).map_err(|message| OutputError::Encode {
        path: path.to_path_buf(),
        message,
    })?;
    finish(staged, path)?
        .persist(path)
        .map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e.error,
        })?;
    Ok(())
}

/// Writes `dir/STEM.EXT`, or `STEM-1.EXT`, `STEM-2.EXT`, ... when that is taken,
/// never replacing a file, even when another process picks names in the same
/// folder at the same time. Returns the name it got.
pub fn write_new(
    dir: &Path,
    stem: &str,
    format: Format,
    write: impl FnOnce(&mut Staged) -> Result<(), String>,
) -> Result<PathBuf, OutputError> {
    let ext = format.extension();
    let first = dir.join(format!("{stem}.{ext}"));
    let mut staged = stage(dir, &format!("{stem}.{ext}"))?;
    write(&mut staged).map_err(|message| OutputError::Encode {
        path: first.clone(),
        message,
    })?;
    let mut file = finish(staged, &first)?;
    for n in 0u64.. {
        let candidate = if n == 0 {
            first.clone()
        } else {
            dir.join(format!("{stem}-{n}.{ext}"))
        };
        match file.persist_noclobber(&candidate) {
            Ok(_) => return Ok(candidate),
            Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => file = e.file,
            Err(e) => {
                return Err(OutputError::Io {
                    path: candidate,
                    source: e.error,
                })
            }
        }
    }
    unreachable!("the numbered names never run out")
}

/// A picture in memory, in one of the layouts shadelab writes.
#[derive(Debug, Clone, Copy)]
pub enum Picture<'a> {
    /// 8-bit RGB, row 0 at the top.
    Rgb8 {
        width: u32,
        height: u32,
        data: &'a [u8],
    },
    /// 8-bit RGBA, row 0 at the top.
    Rgba8 {
        width: u32,
        height: u32,
        data: &'a [u8],
    },
    /// 32-bit float RGBA, unclamped.
    Rgba32F {
        width: u32,
        height: u32,
        data: &'a [f32],
    },
}

impl<'a> Picture<'a> {
    /// 8-bit RGB rows, as PNG.
    pub fn rgb8(width: u32, height: u32, data: &'a [u8]) -> Picture<'a> {
        Picture::Rgb8 {
            width,
            height,
            data,
        }
    }

    /// The format this picture is written in: floats as OpenEXR, bytes as PNG.
    pub fn format(&self) -> Format {
        match self {
            Picture::Rgba32F { .. } => Format::Exr,
            _ => Format::Png,
        }
    }

    fn encode(&self, w: &mut (impl Write + Seek)) -> Result<(), String> {
        use image::ExtendedColorType as C;
        let (width, height, bytes, color, format) = match *self {
            Picture::Rgb8 {
                width,
                height,
                data,
            } => (width, height, data, C::Rgb8, image::ImageFormat::Png),
            Picture::Rgba8 {
                width,
                height,
                data,
            } => (width, height, data, C::Rgba8, image::ImageFormat::Png),
            Picture::Rgba32F {
                width,
                height,
                data,
            } => (
                width,
                height,
                bytemuck::cast_slice(data),
                C::Rgba32F,
                image::ImageFormat::OpenExr,
            ),
        };
        image::write_buffer_with_format(w, bytes, width, height, color, format)
            .map_err(|e| e.to_string())?;
        w.flush().map_err(|e| e.to_string())
    }
}

/// Where a picture goes: a path the user named (replaced whole), or a name
/// shadelab picks from a stem in a folder (never replacing a file).
#[derive(Debug, Clone, Copy)]
pub enum Destination<'a> {
    Named(&'a Path),
    Picked { dir: &'a Path, stem: &'a str },
}

impl<'a> Destination<'a> {
    /// `named` when the user gave a path, else a name picked from `stem` in
    /// the current folder: the rule of every command's picture.
    pub fn named_or_picked(named: Option<&'a Path>, stem: &'a str) -> Destination<'a> {
        match named {
            Some(path) => Destination::Named(path),
            None => Destination::Picked {
                dir: Path::new("."),
                stem,
            },
        }
    }
}

/// Writes a picture where `to` says; returns the path written.
pub fn save_to(to: Destination, picture: &Picture) -> Result<PathBuf, OutputError> {
    match to {
        Destination::Named(path) => save(path, picture).map(|()| path.to_path_buf()),
        Destination::Picked { dir, stem } => save_new(dir, stem, picture),
    }
}

/// Writes a picture to a named path, replacing it (see the module's policy).
pub fn save(path: &Path, picture: &Picture) -> Result<(), OutputError> {
    write_replacing(path, |w| picture.encode(w))
}

/// Writes a picture under a picked name that replaces nothing; returns it.
pub fn save_new(dir: &Path, stem: &str, picture: &Picture) -> Result<PathBuf, OutputError> {
    write_new(dir, stem, picture.format(), |w| picture.encode(w))
}

/// Writes bytes to a named path, replacing it (see the module's policy).
pub fn save_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_replacing(path, |w| w.write_all(bytes).map_err(|e| e.to_string()))
}

/// Writes `path` whole, only when nothing is there (`init`'s files): the
/// finished temporary file is linked to the name exclusively, as
/// [`write_new`] takes a picked name, so a file that exists, or appears
/// meanwhile, is never replaced. Returns whether it was written.
pub fn save_if_absent(path: &Path, bytes: &[u8]) -> Result<bool, OutputError> {
    if path.symlink_metadata().is_ok() {
        return Ok(false);
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let mut staged = stage(path.parent().unwrap_or(Path::new(".")), &name)?;
    staged.write_all(bytes).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    match finish(staged, path)?.persist_noclobber(path) {
        Ok(_) => Ok(true),
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(OutputError::Io {
            path: path.to_path_buf(),
            source: e.error,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn save_if_absent_leaves_what_is_there() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        assert!(save_if_absent(&path, b"new").unwrap());
        assert!(!save_if_absent(&path, b"other").unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        std::fs::create_dir(dir.path().join("d")).unwrap();
        assert!(!save_if_absent(&dir.path().join("d"), b"x").unwrap());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "no temporary file is left"
        );
    }

    fn pixel() -> Vec<u8> {
        vec![10, 20, 30]
    }

    #[test]
    fn picked_names_never_replace_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let data = pixel();
        let pic = Picture::Rgb8 {
            width: 1,
            height: 1,
            data: &data,
        };
        std::fs::write(dir.path().join("a.png"), b"mine").unwrap();
        let got = save_new(dir.path(), "a", &pic).unwrap();
        assert_eq!(got, dir.path().join("a-1.png"));
        assert_eq!(std::fs::read(dir.path().join("a.png")).unwrap(), b"mine");
        let again = save_new(dir.path(), "a", &pic).unwrap();
        assert_eq!(again, dir.path().join("a-2.png"));
        assert!(image::open(&again).is_ok());
        // No temporary file is left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
    }

    #[test]
    fn concurrent_picks_get_distinct_names() {
        let dir = tempfile::tempdir().unwrap();
        let data = pixel();
        let got: Vec<PathBuf> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| {
                    s.spawn(|| {
                        let pic = Picture::Rgb8 {
                            width: 1,
                            height: 1,
                            data: &data,
                        };
                        save_new(dir.path(), "x", &pic).unwrap()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut unique = got.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 8, "{got:?}");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keep.png");
        std::fs::write(&path, b"old picture").unwrap();
        let err = write_replacing(&path, |w| {
            w.write_all(b"half a").unwrap();
            Err("interrupted".into())
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Encode { .. }));
        assert_eq!(std::fs::read(&path).unwrap(), b"old picture");
        save_bytes(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn outputs_are_checked_against_inputs_each_other_and_their_format() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.png");
        std::fs::write(&a, b"x").unwrap();
        let b = dir.path().join("b.png");
        let exr = dir.path().join("b.exr");
        assert!(check_outputs(&[(&b, Format::Png), (&exr, Format::Exr)], &[&a]).is_ok());
        assert!(matches!(
            check_outputs(&[(&a, Format::Png)], &[&a]),
            Err(OutputError::SameAsInput { .. })
        ));
        // The same file by another spelling.
        let a_again = dir.path().join(".").join("a.png");
        assert!(matches!(
            check_outputs(&[(&a_again, Format::Png)], &[&a]),
            Err(OutputError::SameAsInput { .. })
        ));
        let y = dir.path().join("y.png");
        assert!(matches!(
            check_outputs(&[(&y, Format::Png), (&y, Format::Exr)], &[]),
            Err(OutputError::Extension { .. })
        ));
        assert!(matches!(
            check_outputs(&[(&y, Format::Png), (&y, Format::Png)], &[]),
            Err(OutputError::Twice { .. })
        ));
        let jpg = dir.path().join("x.jpg");
        assert!(matches!(
            check_outputs(&[(&jpg, Format::Png)], &[]),
            Err(OutputError::Extension { .. })
        ));
        let upper = dir.path().join("X.PNG");
        assert!(check_outputs(&[(&upper, Format::Png)], &[]).is_ok());
        let folder = dir.path().join("f.png");
        std::fs::create_dir(&folder).unwrap();
        assert!(matches!(
            check_outputs(&[(&folder, Format::Png)], &[]),
            Err(OutputError::IsFolder { .. })
        ));
    }
}
