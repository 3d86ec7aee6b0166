//! One compile path: the broken-shader corpus gets the same verdict and the
//! same messages from `check`, from `render` (and so the default command) and
//! from a reload in the viewer, because all of them compile through
//! `compiler::compile_pair` with the same options. Each corpus pair is put in
//! a student's folder as `glsl/vsSimple.txt` + `glsl/fsSimple.txt`, so every
//! command names the same files.

mod skip;
mod xvfb;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use xvfb::Xvfb;

const CORPUS: &[&str] = &[
    "BadSampler",
    "Empty",
    "FrameworkType",
    "MissingVarying",
    "NotUtf8",
    "StageMismatch",
    "Syntax",
    "Undeclared",
    "UnknownAttribute",
    "WrongVersion",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn shadelab(dir: &Path, args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    cmd.current_dir(dir)
        .args(args)
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .env_remove("SHADELAB_CACHE_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("DISPLAY");
    cmd
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A student's folder with the corpus pair `name` as the Simple pair, and the
/// good Simple pair kept beside it.
fn folder_with(name: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("glsl")).unwrap();
    for stage in ["vs", "fs"] {
        std::fs::copy(
            root().join(format!("tests/broken/{stage}{name}.txt")),
            dir.path().join(format!("glsl/{stage}Simple.txt")),
        )
        .unwrap();
    }
    dir
}

/// What `check` says about the pair: its diagnostics, before the verdict line.
fn check_says(dir: &Path) -> String {
    let out = shadelab(dir, &["check", "glsl/vsSimple.txt"])
        .output()
        .unwrap();
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    let (diagnostics, _) = stdout
        .split_once("Simple: FAILED\n")
        .unwrap_or_else(|| panic!("no verdict line in:\n{stdout}"));
    assert!(diagnostics.contains("error"), "{stdout}");
    diagnostics.to_string()
}

fn glslang_here() -> bool {
    Command::new("glslangValidator")
        .arg("--version")
        .output()
        .is_ok()
        || skip::missing("glslangValidator", "tools/setup installs glslang-tools")
}

#[test]
fn check_and_render_say_the_same_about_every_broken_pair() {
    if !glslang_here() {
        return;
    }
    for name in CORPUS {
        let dir = folder_with(name);
        let checked = check_says(dir.path());
        for args in [
            &["render", "simple", "cube", "-o", "x.png"][..],
            // The default command, without a display: it renders.
            &["simple", "cube"][..],
        ] {
            let out = shadelab(dir.path(), args).output().unwrap();
            let (stdout, stderr) = text(&out);
            assert_eq!(
                out.status.code(),
                Some(1),
                "{name} {args:?}: {stdout}{stderr}"
            );
            assert_eq!(
                stderr,
                format!("{checked}error: Simple did not compile\n"),
                "{name}: {args:?} and check differ"
            );
        }
        assert!(
            !dir.path().join("x.png").exists(),
            "{name}: nothing is drawn"
        );
    }
}

#[test]
fn a_missing_semicolon_reads_as_glslang_says_it_on_the_students_line() {
    if !glslang_here() {
        return;
    }
    let dir = folder_with("Syntax");
    let out = shadelab(dir.path(), &["render", "simple", "cube", "-o", "x.png"])
        .output()
        .unwrap();
    let (_, stderr) = text(&out);
    assert!(stderr.contains("glsl/vsSimple.txt:8:"), "{stderr}");
    assert!(stderr.contains("syntax error"), "{stderr}");
    assert!(
        !stderr.contains("TypeName"),
        "naga's internal text: {stderr}"
    );
}

#[test]
fn a_viewer_reload_says_what_check_says() {
    if !glslang_here() {
        return;
    }
    let Some(x) = Xvfb::start() else { return };
    // What check says of each corpus pair, in a folder of its own.
    let expected: Vec<String> = CORPUS
        .iter()
        .map(|name| check_says(folder_with(name).path()))
        .collect();

    // One viewer on the good Simple pair; the script saves each broken pair
    // over it, one file and then the other, waiting for each reload.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("glsl")).unwrap();
    std::fs::create_dir(dir.path().join("broken")).unwrap();
    for stage in ["vs", "fs"] {
        std::fs::copy(
            root().join(format!("glsl/{stage}Simple.txt")),
            dir.path().join(format!("glsl/{stage}Simple.txt")),
        )
        .unwrap();
        for name in CORPUS {
            std::fs::copy(
                root().join(format!("tests/broken/{stage}{name}.txt")),
                dir.path().join(format!("broken/{stage}{name}.txt")),
            )
            .unwrap();
        }
    }
    let mut script = String::from("frame 2\n");
    for name in CORPUS {
        script.push_str(&format!(
            "copy broken/vs{name}.txt glsl/vsSimple.txt\nwait-reload 20000\n\
             copy broken/fs{name}.txt glsl/fsSimple.txt\nwait-reload 20000\nframe 1\n"
        ));
    }
    script.push_str("quit\n");
    std::fs::write(dir.path().join("script.txt"), script).unwrap();
    let out = shadelab(
        dir.path(),
        &[
            "view",
            "simple",
            "cube",
            "--script",
            "script.txt",
            "--size",
            "64x64",
        ],
    )
    .env("DISPLAY", &x.display)
    .output()
    .unwrap();
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "{stdout}{stderr}");
    // Each pair's report appears whole, in order, as check printed it.
    let mut rest = stderr.as_str();
    for (name, checked) in CORPUS.iter().zip(&expected) {
        let report = format!("{checked}error: Simple did not compile\n");
        let at = rest
            .find(&report)
            .unwrap_or_else(|| panic!("{name}: the viewer did not say\n{report}\nin\n{stderr}"));
        rest = &rest[at + report.len()..];
    }
}
