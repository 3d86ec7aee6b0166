//! Every flag that names an output goes through the one output policy
//! (`src/output.rs`): an output that is an input, a folder where a file goes
//! or a file where a folder goes, is a usage error before anything runs, and
//! nothing in the folder changes. The table below names every such flag;
//! a new flag that takes a path and is in neither table fails the test that
//! reads the commands' own help, so it cannot be forgotten.

mod cli_support;

use cli_support::{mkfifo, root, shadelab, snapshot, stderr, student_folder};
use std::process::{Command, Stdio};

/// Each output flag, by command (`""` is the default command), with a command
/// line in [`folder`] that names one of the command's inputs (or a file where
/// a folder goes) as that output.
const OUTPUTS: &[(&str, &str, &[&str])] = &[
    ("", "--output", &["simple", "cube", "-o", "in.png"]),
    ("", "--float", &["simple", "cube", "--float", "in.exr"]),
    ("", "--out", &["--all", "--out", "glsl/vsSimple.txt"]),
    (
        "render",
        "--output",
        &["render", "simple", "cube", "-o", "in.png"],
    ),
    (
        "render",
        "--float",
        &["render", "simple", "cube", "--float", "in.exr"],
    ),
    (
        "render",
        "--out",
        &["render", "--all", "--out", "glsl/vsSimple.txt"],
    ),
    (
        "reference",
        "--output",
        &["reference", "s.toml", "-o", "s.png"],
    ),
    (
        "reference",
        "--float",
        &["reference", "s.toml", "--float", "s.exr"],
    ),
    (
        "accuracy",
        "--output",
        &["accuracy", "s.toml", "-o", "s.png"],
    ),
    (
        "compare",
        "--diff",
        &["compare", "in.png", "in.png", "--diff", "in.png"],
    ),
    ("build", "--out", &["build", "--out", "glsl/vsSimple.txt"]),
    ("grade", "--out", &["grade", ".", "--out", "glsl"]),
    ("grade", "--junit", &["grade", ".", "--junit", "in.xml"]),
    (
        "grade",
        "--junit",
        &["grade", ".", "--junit", "glsl/fsPhong_b.txt"],
    ),
    (
        "grade",
        "--junit",
        &[
            "grade",
            ".",
            "--no-html",
            "--junit",
            "rubric.toml",
            "--rubric",
            "rubric.toml",
        ],
    ),
    (
        "grade",
        "--junit",
        &["grade", ".", "--junit", "grade-report/index.html"],
    ),
    (
        "grade",
        "--gradescope",
        &["grade", ".", "--gradescope", "glsl/fsPhong_b.txt"],
    ),
    (
        "shader-test",
        "--junit",
        &["shader-test", "t.shader_test", "--junit", "t.shader_test"],
    ),
    (
        "tradeoffs",
        "--out",
        &["tradeoffs", "--out", "glsl/vsSimple.txt"],
    ),
    (
        "view",
        "--screenshot",
        &[
            "view",
            "simple",
            "cube",
            "--frames",
            "1",
            "--screenshot",
            "in.png",
        ],
    ),
];

/// Flags that take a path and name what is read (or a cache, which is
/// shadelab's own and never the user's file).
const NOT_OUTPUTS: &[(&str, &str)] = &[
    ("*", "--scene-dir"),
    ("*", "--shader-dir"),
    ("*", "--cache-dir"),
    ("grade", "--rubric"),
    ("grade", "--reference"),
    ("tradeoffs", "--variants"),
    ("view", "--script"),
];

/// A student's folder with the repository's shaders, a scene file, a rubric,
/// a `.shader_test`, and links named like outputs to some of them.
fn folder() -> tempfile::TempDir {
    let dir = student_folder();
    let d = dir.path();
    std::fs::copy(root().join("scenes/phong_b.toml"), d.join("s.toml")).unwrap();
    std::fs::write(d.join("rubric.toml"), "").unwrap();
    std::fs::copy(
        root().join("tests/shader_tests/pass/clear.shader_test"),
        d.join("t.shader_test"),
    )
    .unwrap();
    for (link, target) in [
        ("in.png", "glsl/fsSimple.txt"),
        ("in.exr", "glsl/vsSimple.txt"),
        ("in.xml", "glsl/fsPhong_b.txt"),
        ("s.png", "s.toml"),
        ("s.exr", "s.toml"),
    ] {
        std::os::unix::fs::symlink(target, d.join(link)).unwrap();
    }
    dir
}

#[test]
fn every_output_flag_refuses_an_input_before_anything_runs() {
    let dir = folder();
    // A report folder grade wrote, for the output inside it.
    std::fs::create_dir(dir.path().join("grade-report")).unwrap();
    std::fs::write(dir.path().join("grade-report/.shadelab-grade-report"), "").unwrap();
    let before = snapshot(dir.path());
    for (_, flag, args) in OUTPUTS {
        let out = shadelab(dir.path(), args).output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        let named = args[args
            .iter()
            .position(|a| a == flag || (*flag == "--output" && *a == "-o"))
            .unwrap()
            + 1];
        assert!(err.contains(named), "{args:?} names {named}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            snapshot(dir.path()),
            before,
            "{args:?} ({flag}) changed the folder"
        );
    }
}

/// The `--flag <VALUE>` options of one command's help whose value is a path.
fn path_flags(help: &str) -> Vec<String> {
    help.lines()
        .filter(|line| line.trim_start().starts_with('-'))
        .filter_map(|line| {
            let mut words = line.split_whitespace().skip_while(|w| !w.starts_with("--"));
            let flag = words.next()?;
            let value = words.next()?;
            ["<PNG>", "<EXR>", "<FILE>", "<DIR>", "<PATH>"]
                .contains(&value)
                .then(|| flag.to_string())
        })
        .collect()
}

#[test]
fn every_flag_that_takes_a_path_is_in_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let top = shadelab(dir.path(), &["--help"]).output().unwrap();
    let top = String::from_utf8_lossy(&top.stdout).into_owned();
    let commands: Vec<&str> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(
        commands.contains(&"grade") && commands.len() > 10,
        "{commands:?}"
    );
    let mut seen = Vec::new();
    for command in std::iter::once("").chain(commands.iter().copied()) {
        let args: Vec<&str> = if command.is_empty() {
            vec!["--help"]
        } else {
            vec![command, "--help"]
        };
        let help = shadelab(dir.path(), &args).output().unwrap();
        let help = String::from_utf8_lossy(&help.stdout).into_owned();
        for flag in path_flags(&help) {
            seen.push((command, flag.clone()));
            let output = OUTPUTS.iter().any(|(c, f, _)| *c == command && *f == flag);
            let input = NOT_OUTPUTS
                .iter()
                .any(|(c, f)| (*c == command || *c == "*") && *f == flag);
            assert!(
                output || input,
                "`{command} {flag}` takes a path: add it to OUTPUTS (with a command line \
                 that names an input as it) or to NOT_OUTPUTS"
            );
        }
    }
    // The table is not stale either: every output flag is still there.
    for (command, flag, _) in OUTPUTS {
        assert!(
            seen.iter().any(|(c, f)| c == command && f == flag),
            "`{command} {flag}` is in OUTPUTS but not in the help: {seen:?}"
        );
    }
}

#[test]
fn a_fifo_or_device_is_written_through_and_a_symlink_stays_a_link() {
    let dir = folder();
    let d = dir.path();
    // A FIFO with its reader: the report arrives whole, the FIFO stays one.
    let fifo = d.join("report.fifo");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = shadelab(
        d,
        &["shader-test", "t.shader_test", "--junit", "report.fifo"],
    )
    .stdout(Stdio::null())
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let xml = reader.join().unwrap();
    assert!(
        xml.starts_with("<?xml") && xml.contains("</testsuites>"),
        "{xml}"
    );
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo_like());
    // A link to a report: the link stays, its target is the new report.
    std::fs::write(d.join("old.xml"), "old").unwrap();
    std::os::unix::fs::symlink("old.xml", d.join("link.xml")).unwrap();
    let out = shadelab(d, &["shader-test", "t.shader_test", "--junit", "link.xml"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::symlink_metadata(d.join("link.xml"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(d.join("old.xml"))
        .unwrap()
        .contains("</testsuites>"));
    // A full device: the system's message, exit 1, no panic.
    let out = shadelab(d, &["shader-test", "t.shader_test", "--junit", "/dev/full"])
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("No space left on device"),
        "{}",
        stderr(&out)
    );
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        std::os::unix::fs::FileTypeExt::is_fifo(self)
    }
}

#[test]
fn an_output_that_cannot_be_written_is_found_before_the_class_is_graded() {
    let dir = folder();
    let out = shadelab(
        dir.path(),
        &["grade", ".", "--junit", "no/such/folder/r.xml"],
    )
    .output()
    .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--junit no/such/folder/r.xml: it cannot be written"),
        "{err}"
    );
    assert!(!err.contains("graded"), "nothing was graded first: {err}");
    assert!(!dir.path().join("grade-report").exists());
}

#[test]
fn an_interrupted_write_leaves_no_temporary_file() {
    let dir = folder();
    let d = dir.path();
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let mut child = shadelab(
            d,
            &[
                "render",
                "simple",
                "cube",
                "--size",
                "4096x4096",
                "-o",
                "big.png",
            ],
        )
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
        // Wait until the temporary file is there, then interrupt.
        let staged = || {
            std::fs::read_dir(d)
                .unwrap()
                .flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with(".big.png."))
        };
        let start = std::time::Instant::now();
        while !staged() && start.elapsed().as_secs() < 120 {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(
            staged(),
            "the picture is being written when the signal comes"
        );
        Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        let status = child.wait().unwrap();
        // The signal lands while the picture is written (the usual case) or
        // just after it was renamed into place.
        if !d.join("big.png").exists() {
            assert_eq!(status.code(), Some(code), "{signal}");
        }
        assert!(!staged(), "{signal}: no temporary file is left");
        let _ = std::fs::remove_file(d.join("big.png"));
    }
}
