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
    /// A report (JUnit XML, Markdown, HTML): any name, `/dev/stdout` included.
    Report,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Exr => "exr",
            Format::Report => "txt",
        }
    }

    /// The extension a name must end in, where the format has one.
    fn required_extension(self) -> Option<&'static str> {
        match self {
            Format::Report => None,
            other => Some(other.extension()),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Format::Png => "PNG",
            Format::Exr => "OpenEXR",
            Format::Report => "report",
        }
    }
}

/// An output a command was told to write, as the user named it: a file, or a
/// folder the command replaces whole (`grade --out`).
#[derive(Debug, Clone, Copy)]
pub struct Output<'a> {
    /// The flag that named it, for the message (`-o`, `--junit`).
    pub flag: &'static str,
    pub path: &'a Path,
    pub kind: OutputKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    File(Format),
    /// A folder written beside its destination and renamed into place:
    /// whatever was in it is gone after the run.
    ReplacedFolder,
    /// A folder files are written into (made if missing), by names shadelab
    /// gives them (`build --out`, `render --all --out`).
    Folder,
}

impl<'a> Output<'a> {
    pub fn file(flag: &'static str, path: &'a Path, format: Format) -> Output<'a> {
        Output {
            flag,
            path,
            kind: OutputKind::File(format),
        }
    }

    pub fn replaced_folder(flag: &'static str, path: &'a Path) -> Output<'a> {
        Output {
            flag,
            path,
            kind: OutputKind::ReplacedFolder,
        }
    }

    pub fn folder(flag: &'static str, path: &'a Path) -> Output<'a> {
        Output {
            flag,
            path,
            kind: OutputKind::Folder,
        }
    }
}

/// Why an output is refused before any work.
#[derive(Debug, thiserror::Error)]
pub enum Refusal {
    #[error("a {} file is written there, but its name does not end in .{}", .0.name(), .0.extension())]
    Extension(Format),
    #[error("it is an input of this command and would be overwritten by its output")]
    Input,
    #[error("it is named for another output too ({0})")]
    Twice(&'static str),
    #[error("it is a folder; not replacing it")]
    Folder,
    #[error("it is a file, not a folder")]
    NotFolder,
    #[error("it is inside the {0} folder, which is replaced whole")]
    InsideFolder(&'static str),
    #[error("the input {} is inside it, and the folder is replaced whole", .0.display())]
    HoldsInput(PathBuf),
    #[error("it cannot be written: {0}")]
    Unwritable(std::io::Error),
}

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{flag} {path}: {why}", path = path.display())]
    Refused {
        flag: &'static str,
        path: PathBuf,
        why: Refusal,
    },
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

/// Whether `inner` is `folder` (an [`absolute`] path) or lies somewhere
/// under it.
fn within(inner: &Path, folder: &Path) -> bool {
    absolute(inner).ancestors().any(|p| p == folder)
}

fn absolute(p: &Path) -> PathBuf {
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    let parent = folder_of(p).to_path_buf();
    std::fs::canonicalize(&parent)
        .unwrap_or_else(|_| std::path::absolute(&parent).unwrap_or(parent))
        .join(name)
}

/// A command's picture outputs: an 8-bit PNG (`-o`) and an optional float EXR
/// (`--float`), as [`check_outputs`] takes them.
pub fn picture_outputs<'a>(png: Option<&'a Path>, exr: Option<&'a Path>) -> Vec<Output<'a>> {
    png.map(|p| Output::file("-o", p, Format::Png))
        .into_iter()
        .chain(exr.map(|p| Output::file("--float", p, Format::Exr)))
        .collect()
}

/// Checks a command's outputs before it does any work: each file has its
/// format's extension, none is an input, none is named twice, none is a folder
/// or inside a folder that is replaced, no replaced folder holds an input, and
/// each can be written (its folder exists and takes a file).
pub fn check_outputs(outputs: &[Output], inputs: &[&Path]) -> Result<(), OutputError> {
    for (i, out) in outputs.iter().enumerate() {
        let refuse = |why| OutputError::Refused {
            flag: out.flag,
            path: out.path.to_path_buf(),
            why,
        };
        let earlier = &outputs[..i];
        match out.kind {
            OutputKind::File(format) => {
                let ext_ok = format.required_extension().is_none_or(|want| {
                    out.path
                        .extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| e.eq_ignore_ascii_case(want))
                });
                if !ext_ok {
                    return Err(refuse(Refusal::Extension(format)));
                }
                if out.path.is_dir() {
                    return Err(refuse(Refusal::Folder));
                }
                if inputs.iter().any(|input| same_file(out.path, input)) {
                    return Err(refuse(Refusal::Input));
                }
                if let Some(other) = earlier
                    .iter()
                    .find(|o| o.kind != OutputKind::ReplacedFolder && same_file(out.path, o.path))
                {
                    return Err(refuse(Refusal::Twice(other.flag)));
                }
                if let Some(folder) = outputs.iter().find(|o| {
                    o.kind == OutputKind::ReplacedFolder && within(out.path, &absolute(o.path))
                }) {
                    return Err(refuse(Refusal::InsideFolder(folder.flag)));
                }
                writable_file(out.path).map_err(|e| refuse(Refusal::Unwritable(e)))?;
            }
            OutputKind::ReplacedFolder => {
                let folder = absolute(out.path);
                if let Some(input) = inputs.iter().find(|input| within(input, &folder)) {
                    return Err(refuse(Refusal::HoldsInput(input.to_path_buf())));
                }
                if let Some(other) = earlier.iter().find(|o| same_file(out.path, o.path)) {
                    return Err(refuse(Refusal::Twice(other.flag)));
                }
                // The new folder is made beside the old one and renamed.
                writable_folder(&folder_of(&absolute(out.path)))
                    .map_err(|e| refuse(Refusal::Unwritable(e)))?;
            }
            OutputKind::Folder => {
                if out.path.exists() && !out.path.is_dir() {
                    return Err(refuse(Refusal::NotFolder));
                }
                writable_folder(&absolute(out.path)).map_err(|e| refuse(Refusal::Unwritable(e)))?;
            }
        }
    }
    Ok(())
}

/// Whether a file can be written at `path`: a file that is not a regular one
/// (`/dev/stdout`, a FIFO) is opened as it will be; otherwise its folder must
/// exist and take a new file (the temporary file the output is staged in).
fn writable_file(path: &Path) -> std::io::Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => return writable_special(path),
        _ => {}
    }
    let target = resolved(path);
    let dir = folder_of(&target);
    probe(dir, false)
}

/// A device or FIFO: whether this process may write it (access(2); opening
/// a FIFO to find out would end its reader's input).
fn writable_special(path: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes())
        .map_err(|_| std::io::Error::from(std::io::ErrorKind::InvalidInput))?;
    // SAFETY: `c` is a NUL-terminated path that outlives the call.
    if unsafe { libc::access(c.as_ptr(), libc::W_OK) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Whether a folder can be made at `path`, or files in it: the folder, or the
/// nearest one that exists above it, takes a new one.
fn writable_folder(path: &Path) -> std::io::Result<()> {
    let mut at = path.to_path_buf();
    while !at.exists() {
        match at.parent() {
            Some(p) => at = p.to_path_buf(),
            None => break,
        }
    }
    probe(&at, true)
}

/// Makes and removes a file (or a folder) in `dir`: whether `dir` takes one,
/// with the system's reason when not.
fn probe(dir: &Path, folder: bool) -> std::io::Result<()> {
    static COUNT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = dir.join(format!(".shadelab-probe-{}-{n}", std::process::id()));
    let made = if folder {
        std::fs::create_dir(&path)
    } else {
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map(drop)
    };
    made.map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
    let _tracked = crate::interrupt::track(&path);
    let _ = if folder {
        std::fs::remove_dir(&path)
    } else {
        std::fs::remove_file(&path)
    };
    Ok(())
}

/// The folder `path` is in: its parent, or `.` for a bare name.
pub fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Where a named output really goes: through a symlink to its target, so
/// that the link stays a link.
fn resolved(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

/// The file being written: a hidden temporary file in the destination's folder.
type Staged = BufWriter<StagedFile>;

/// The temporary file, written as a plain file: a write error is the
/// system's, said of the output's name (not of the temporary one), and is
/// kept, so that an encoder that words it as its own (the EXR encoder) is
/// still reported as the system's error it was.
struct StagedFile {
    file: tempfile::NamedTempFile,
    failed: Option<std::io::Error>,
}

impl StagedFile {
    fn kept<T>(&mut self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r {
            self.failed = Some(match e.raw_os_error() {
                Some(code) => std::io::Error::from_raw_os_error(code),
                None => std::io::Error::new(e.kind(), e.to_string()),
            });
        }
        r
    }
}

impl Write for StagedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.file.as_file_mut().write(buf);
        self.kept(r)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.file.as_file_mut().flush();
        self.kept(r)
    }
}

impl Seek for StagedFile {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        let r = self.file.as_file_mut().seek(pos);
        self.kept(r)
    }
}

/// Runs `write` on the staged file; a failure is the system's when the file
/// saw one.
fn write_staged(
    staged: &mut Staged,
    path: &Path,
    write: impl FnOnce(&mut dyn SeekWrite) -> Result<(), WriteFailure>,
) -> Result<(), OutputError> {
    write(staged).map_err(|e| match staged.get_mut().failed.take() {
        Some(io) => WriteFailure::Io(io).at(path),
        None => e.at(path),
    })
}

/// Why writing an output's bytes failed: the system (a full disk, a closed
/// pipe), or the encoder.
#[derive(Debug)]
pub enum WriteFailure {
    Io(std::io::Error),
    Encode(String),
}

impl From<std::io::Error> for WriteFailure {
    fn from(e: std::io::Error) -> Self {
        WriteFailure::Io(e)
    }
}

impl WriteFailure {
    fn at(self, path: &Path) -> OutputError {
        match self {
            WriteFailure::Io(source) => OutputError::Io {
                path: path.to_path_buf(),
                source,
            },
            WriteFailure::Encode(message) => OutputError::Encode {
                path: path.to_path_buf(),
                message,
            },
        }
    }
}

/// A temporary file or folder being written: removed if the run is
/// interrupted ([`crate::interrupt`]) before it is renamed into place.
fn stage(dir: &Path, name: &str) -> Result<(Staged, crate::interrupt::Tracked), OutputError> {
    use std::os::unix::fs::PermissionsExt;
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let file = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        // What a plain create would give (the umask applies), not 0600.
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(dir)
        .map_err(|source| OutputError::Io {
            path: dir.join(name),
            source,
        })?;
    let tracked = crate::interrupt::track(file.path());
    Ok((BufWriter::new(StagedFile { file, failed: None }), tracked))
}

fn finish(staged: Staged, path: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = staged.into_inner().map_err(|e| io(e.into_error()))?.file;
    file.as_file().sync_data().map_err(io)?;
    Ok(file)
}

/// Writes `path` whole or not at all, replacing what is there (a named output).
/// A symlink is followed (the link stays, its target is replaced); a path that
/// is not a regular file (`/dev/stdout`, a FIFO) is written through, never
/// replaced.
pub fn write_replacing(
    path: &Path,
    write: impl FnOnce(&mut dyn SeekWrite) -> Result<(), WriteFailure>,
) -> Result<(), OutputError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            return Err(OutputError::IsFolder {
                path: path.to_path_buf(),
            })
        }
        Ok(m) if !m.is_file() => return write_through(path, write),
        _ => {}
    }
    let target = resolved(path);
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let (mut staged, _tracked) = stage(folder_of(&target), &name)?;
    write_staged(&mut staged, path, write)?;
    finish(staged, path)?
        .persist(&target)
        .map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e.error,
        })?;
    Ok(())
}

/// Writes into a device or FIFO as it is: the bytes are made first (an
/// encoder may seek), then written in one go.
fn write_through(
    path: &Path,
    write: impl FnOnce(&mut dyn SeekWrite) -> Result<(), WriteFailure>,
) -> Result<(), OutputError> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    write(&mut bytes).map_err(|e| e.at(path))?;
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io)?;
    file.write_all(bytes.get_ref()).map_err(io)?;
    file.flush().map_err(io)
}

/// What an output's bytes are written to: the staged file, or memory.
pub trait SeekWrite: Write + Seek {}
impl<T: Write + Seek> SeekWrite for T {}

/// Writes `dir/STEM.EXT`, or `STEM-1.EXT`, `STEM-2.EXT`, ... when that is taken,
/// never replacing a file, even when another process picks names in the same
/// folder at the same time. Returns the name it got.
pub fn write_new(
    dir: &Path,
    stem: &str,
    format: Format,
    write: impl FnOnce(&mut dyn SeekWrite) -> Result<(), WriteFailure>,
) -> Result<PathBuf, OutputError> {
    let ext = format.extension();
    let first = dir.join(format!("{stem}.{ext}"));
    let (mut staged, _tracked) = stage(dir, &format!("{stem}.{ext}"))?;
    write_staged(&mut staged, &first, write)?;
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

    fn encode(&self, mut w: &mut dyn SeekWrite) -> Result<(), WriteFailure> {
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
        image::write_buffer_with_format(&mut w, bytes, width, height, color, format)
            .map_err(encoder_failure)?;
        Ok(w.flush()?)
    }
}

/// An encoder's error: the system's, or the encoder's own (see
/// [`write_staged`] for a system error an encoder words as its own).
fn encoder_failure(e: image::ImageError) -> WriteFailure {
    match e {
        image::ImageError::IoError(e) => WriteFailure::Io(e),
        other => WriteFailure::Encode(other.to_string()),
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
    write_replacing(path, |w| Ok(w.write_all(bytes)?))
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
    let (mut staged, _tracked) = stage(folder_of(path), &name)?;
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
            Err(WriteFailure::Encode("interrupted".into()))
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Encode { .. }));
        assert_eq!(std::fs::read(&path).unwrap(), b"old picture");
        save_bytes(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    fn refusal(outputs: &[Output], inputs: &[&Path]) -> Option<Refusal> {
        match check_outputs(outputs, inputs) {
            Ok(()) => None,
            Err(OutputError::Refused { why, .. }) => Some(why),
            Err(other) => panic!("{other}"),
        }
    }

    #[test]
    fn outputs_are_checked_against_inputs_each_other_and_their_format() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.png");
        std::fs::write(&a, b"x").unwrap();
        let b = dir.path().join("b.png");
        let exr = dir.path().join("b.exr");
        let png = |p| Output::file("-o", p, Format::Png);
        assert!(refusal(
            &[png(&b), Output::file("--float", &exr, Format::Exr)],
            &[&a]
        )
        .is_none());
        assert!(matches!(refusal(&[png(&a)], &[&a]), Some(Refusal::Input)));
        // The same file by another spelling, and through a link.
        let a_again = dir.path().join(".").join("a.png");
        assert!(matches!(
            refusal(&[png(&a_again)], &[&a]),
            Some(Refusal::Input)
        ));
        let link = dir.path().join("link.png");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        assert!(matches!(
            refusal(&[png(&link)], &[&a]),
            Some(Refusal::Input)
        ));
        let y = dir.path().join("y.png");
        assert!(matches!(
            refusal(&[png(&y), Output::file("--float", &y, Format::Exr)], &[]),
            Some(Refusal::Extension(Format::Exr))
        ));
        assert!(matches!(
            refusal(&[png(&y), Output::file("--diff", &y, Format::Png)], &[]),
            Some(Refusal::Twice("-o"))
        ));
        let jpg = dir.path().join("x.jpg");
        assert!(matches!(
            refusal(&[png(&jpg)], &[]),
            Some(Refusal::Extension(_))
        ));
        let upper = dir.path().join("X.PNG");
        assert!(refusal(&[png(&upper)], &[]).is_none());
        // A report takes any name.
        assert!(refusal(&[Output::file("--junit", &jpg, Format::Report)], &[]).is_none());
        let folder = dir.path().join("f.png");
        std::fs::create_dir(&folder).unwrap();
        assert!(matches!(
            refusal(&[png(&folder)], &[]),
            Some(Refusal::Folder)
        ));
        assert!(matches!(
            refusal(&[Output::folder("--out", &a)], &[]),
            Some(Refusal::NotFolder)
        ));
    }

    #[test]
    fn a_replaced_folder_holds_no_input_and_no_other_output() {
        let dir = tempfile::tempdir().unwrap();
        let report = dir.path().join("report");
        let rubric = report.join("rubric.toml");
        std::fs::create_dir(&report).unwrap();
        std::fs::write(&rubric, b"").unwrap();
        let out = Output::replaced_folder("--out", &report);
        assert!(matches!(
            refusal(&[out], &[&rubric]),
            Some(Refusal::HoldsInput(p)) if p == rubric
        ));
        let junit = report.join("index.html");
        assert!(matches!(
            refusal(&[out, Output::file("--junit", &junit, Format::Report)], &[]),
            Some(Refusal::InsideFolder("--out"))
        ));
        // Beside it is fine, and so is a folder that is not there yet.
        let beside = dir.path().join("junit.xml");
        let later = dir.path().join("new/deeper");
        assert!(refusal(
            &[out, Output::file("--junit", &beside, Format::Report)],
            &[]
        )
        .is_none());
        assert!(refusal(&[Output::replaced_folder("--out", &later)], &[]).is_none());
        assert!(!later.exists(), "the check makes nothing");
    }

    #[test]
    fn an_output_that_cannot_be_written_is_refused_with_the_systems_reason() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such/r.xml");
        let why = refusal(&[Output::file("--junit", &missing, Format::Report)], &[]);
        assert!(
            matches!(&why, Some(Refusal::Unwritable(e)) if e.kind() == std::io::ErrorKind::NotFound),
            "{why:?}"
        );
        // The probe leaves nothing behind.
        let ok = dir.path().join("r.xml");
        assert!(refusal(&[Output::file("--junit", &ok, Format::Report)], &[]).is_none());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        // A device is checked as it is written: through.
        let null = Path::new("/dev/null");
        assert!(refusal(&[Output::file("--junit", null, Format::Report)], &[]).is_none());
        save_bytes(null, b"through").unwrap();
        assert!(std::fs::metadata(null)
            .unwrap()
            .file_type()
            .is_char_device_like());
    }

    trait CharDevice {
        fn is_char_device_like(&self) -> bool;
    }

    impl CharDevice for std::fs::FileType {
        fn is_char_device_like(&self) -> bool {
            std::os::unix::fs::FileTypeExt::is_char_device(self)
        }
    }

    #[test]
    fn a_named_output_through_a_link_keeps_the_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("t.xml");
        let link = dir.path().join("l.xml");
        std::fs::write(&target, b"old").unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        save_bytes(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }
}
