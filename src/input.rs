//! Files a user gave, read one way: only a regular file (a symlink to one
//! counts), and only up to the size [`crate::limits`] states for its kind.
//! A FIFO, a device or a folder named as a model, a shader or a map is an
//! error that says what it is, never a read that hangs or grows without end.
//!
//! In: a path and the kind of file. Out: its bytes, or an `io::Error` that the
//! caller's error names with the path (NotFound stays NotFound, so "no such
//! file" messages are unchanged).

use std::io::Read;
use std::path::Path;

/// What a file is read as, and the most bytes it may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Shader,
    ShaderTest,
    Model,
    Material,
    NormalMap,
    ComparedImage,
    Settings,
}

impl Kind {
    pub fn limit(self) -> u64 {
        use crate::limits::*;
        match self {
            Kind::Shader => MAX_SHADER_BYTES,
            Kind::ShaderTest => MAX_SHADER_TEST_BYTES,
            Kind::Model => MAX_MODEL_BYTES,
            Kind::Material => MAX_MATERIAL_BYTES,
            Kind::NormalMap => MAX_NORMAL_MAP_BYTES,
            Kind::ComparedImage => MAX_COMPARED_IMAGE_BYTES,
            Kind::Settings => MAX_SETTINGS_BYTES,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Kind::Shader => "a shader file",
            Kind::ShaderTest => "a .shader_test file",
            Kind::Model => "a model file",
            Kind::Material => "a material library",
            Kind::NormalMap => "a normal map",
            Kind::ComparedImage => "an image to compare",
            Kind::Settings => "a settings file",
        }
    }
}

/// What a path that is not a regular file is, in words.
pub fn what_it_is(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a folder")
    } else if t.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if t.is_char_device() {
        Some("a character device")
    } else if t.is_block_device() {
        Some("a block device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Checks that `path` is a regular file of at most `kind`'s size.
pub fn check(path: &Path, kind: Kind) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if let Some(what) = what_it_is(&meta) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is {what}, not a file"),
        ));
    }
    too_large(meta.len(), kind)?;
    Ok(meta.len())
}

fn too_large(len: u64, kind: Kind) -> std::io::Result<()> {
    if len > kind.limit() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "it is {}, and {} may be at most {}",
                bytes(len),
                kind.name(),
                bytes(kind.limit())
            ),
        ));
    }
    Ok(())
}

/// Reads `path` whole, when it is a regular file within `kind`'s limit (a
/// file that grows while it is read stops at the limit and is refused).
pub fn read(path: &Path, kind: Kind) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::OpenOptionsExt;
    // Not blocking on open: a path swapped for a FIFO after the check is
    // refused below, not waited on.
    let len = check(path, kind)?;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    if let Some(what) = what_it_is(&file.metadata()?) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is {what}, not a file"),
        ));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(kind.limit() + 1).read_to_end(&mut bytes)?;
    too_large(bytes.len() as u64, kind)?;
    Ok(bytes)
}

/// Reads `path` as UTF-8 text, as [`read`] does.
pub fn read_text(path: &Path, kind: Kind) -> std::io::Result<String> {
    String::from_utf8(read(path, kind)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// A size in words: `812 bytes`, `3.2 MB`, `1.5 GB`.
fn bytes(n: u64) -> String {
    const MIB: f64 = (1 << 20) as f64;
    match n {
        n if n < 1 << 10 => format!("{n} bytes"),
        n if n < 1 << 20 => format!("{:.0} KiB", n as f64 / 1024.0),
        n if n < 1 << 30 => format!("{:.1} MiB", n as f64 / MIB),
        n => format!("{:.1} GiB", n as f64 / MIB / 1024.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.txt");
        std::fs::write(&f, b"void main(){}").unwrap();
        assert_eq!(read(&f, Kind::Shader).unwrap(), b"void main(){}");
        let big = dir.path().join("big.txt");
        std::fs::write(&big, vec![b' '; (Kind::Shader.limit() + 1) as usize]).unwrap();
        let e = read(&big, Kind::Shader).unwrap_err();
        assert!(e.to_string().contains("may be at most 1.0 MiB"), "{e}");
        let e = read(dir.path(), Kind::Model).unwrap_err();
        assert_eq!(e.to_string(), "it is a folder, not a file");
        let e = read(Path::new("/dev/zero"), Kind::Model).unwrap_err();
        assert_eq!(e.to_string(), "it is a character device, not a file");
        let fifo = dir.path().join("p");
        assert!(std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        // No writer: a read would wait for ever.
        let e = read(&fifo, Kind::Settings).unwrap_err();
        assert!(e.to_string().contains("FIFO"), "{e}");
        let missing = read(&dir.path().join("none"), Kind::Shader).unwrap_err();
        assert_eq!(missing.kind(), std::io::ErrorKind::NotFound);
        let link = dir.path().join("link");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        assert!(read(&link, Kind::NormalMap)
            .unwrap_err()
            .to_string()
            .contains("device"));
    }
}
