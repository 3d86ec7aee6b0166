//! The viewer under a real X server (Xvfb) on lavapipe with validation on: each
//! test starts its own Xvfb and runs the `shadelab view` binary with a script.
//! Without Xvfb the tests say so and skip.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

/// A private X server, stopped when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// Starts Xvfb on a free display, or `None` (with the reason printed) when
    /// it is not installed.
    fn start() -> Option<Xvfb> {
        let found = Command::new("sh")
            .args(["-c", "command -v Xvfb"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !found {
            eprintln!("SKIPPED: Xvfb is not installed (tools/setup installs the xvfb package)");
            return None;
        }
        // -displayfd: the server picks a free display and writes its number.
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x1024x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is installed but does not start");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .expect("Xvfb prints its display number");
        let number = line.trim();
        assert!(!number.is_empty(), "Xvfb did not report a display");
        Some(Xvfb {
            child,
            display: format!(":{number}"),
        })
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A working folder with a copy of the repository's shaders.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let glsl = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    std::fs::create_dir(dir.path().join("glsl")).unwrap();
    for entry in std::fs::read_dir(&glsl).into_iter().flatten().flatten() {
        std::fs::copy(
            entry.path(),
            dir.path().join("glsl").join(entry.file_name()),
        )
        .unwrap();
    }
    dir
}

fn shadelab(dir: &Path, display: Option<&str>, args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    cmd.current_dir(dir).args(args);
    cmd.env_remove("WAYLAND_DISPLAY");
    match display {
        Some(d) => cmd.env("DISPLAY", d),
        None => cmd.env_remove("DISPLAY"),
    };
    cmd.output().expect("shadelab runs")
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `shadelab view` with validation and a script; asserts a clean exit.
fn view_ok(x: &Xvfb, dir: &Path, script: &str, extra: &[&str]) -> String {
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut args = vec![
        "view",
        "phong_b",
        "bunny.obj",
        "--validation",
        "--script",
        "script.txt",
    ];
    args.extend_from_slice(extra);
    let out = shadelab(dir, Some(&x.display), &args);
    let (stdout, stderr) = text(&out);
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status.code()
    );
    assert!(
        !stdout.to_lowercase().contains("validation")
            && !stderr.to_lowercase().contains("validation"),
        "validation messages:\n{stdout}\n{stderr}"
    );
    stdout
}

#[test]
fn the_window_opens_draws_n_frames_and_closes_cleanly() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let stdout = view_ok(&x, dir.path(), "frame 2\ntitle\n", &["--frames", "12"]);
    assert!(stdout.contains("12 frames drawn"), "{stdout}");
    assert!(stdout.contains("title: shadelab: Phong_b"), "{stdout}");
}

#[test]
fn quitting_from_the_script_closes_cleanly_before_the_frame_limit() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let stdout = view_ok(
        &x,
        dir.path(),
        "frame 3\nkey escape\n",
        &["--frames", "1000"],
    );
    let drawn: u64 = stdout
        .lines()
        .find_map(|l| l.strip_suffix(" frames drawn")?.parse().ok())
        .expect("frame count printed");
    assert!((3..1000).contains(&drawn), "{drawn}");
}

#[test]
fn a_broken_script_is_a_usage_error_with_file_and_line() {
    let dir = workdir();
    std::fs::write(dir.path().join("bad.txt"), "frame 1\nkey enter\n").unwrap();
    let out = shadelab(
        dir.path(),
        None,
        &["view", "phong_b", "bunny.obj", "--script", "bad.txt"],
    );
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.txt:2: unknown key `enter`"),
        "{stderr}"
    );
}

#[test]
fn an_unknown_pair_suggests_the_closest() {
    let dir = workdir();
    let out = shadelab(dir.path(), None, &["view", "phong_bb", "bunny.obj"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("Phong_b"), "{stderr}");
}

#[test]
fn without_a_display_the_viewer_says_so_and_fails() {
    let dir = workdir();
    let out = shadelab(
        dir.path(),
        None,
        &["view", "phong_b", "bunny.obj", "--frames", "1"],
    );
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot open a window"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
