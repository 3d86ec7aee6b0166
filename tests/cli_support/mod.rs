//! Shared by the tests that run the `shadelab` binary in a folder of their
//! own: the command with an isolated cache and no display, a student's folder
//! with the repository's shaders, and a snapshot of a folder's files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `shadelab ARGS` in `dir`, with its cache in `dir/.cache-home` and no
/// display (the default command renders to a file).
pub fn shadelab(dir: &Path, args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    cmd.current_dir(dir)
        .args(args)
        .env("XDG_CACHE_HOME", dir.join(".cache-home"))
        .env_remove("SHADELAB_CACHE_DIR")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY");
    cmd
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A folder with the repository's shaders in `glsl/`.
pub fn student_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("glsl")).unwrap();
    for entry in std::fs::read_dir(root().join("glsl")).unwrap().flatten() {
        std::fs::copy(
            entry.path(),
            dir.path().join("glsl").join(entry.file_name()),
        )
        .unwrap();
    }
    dir
}

/// Every file under `dir` (but the cache) with its bytes.
pub fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.file_name().is_some_and(|n| n == ".cache-home") {
                continue;
            }
            if p.is_dir() {
                todo.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

pub fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}
