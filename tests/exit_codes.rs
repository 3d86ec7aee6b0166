//! One exit code and one message shape per kind of bad input, whatever the
//! command: every command is run with the same bad size, device, missing file,
//! unknown scene and malformed `--set`, from the repository root without a
//! display, and must exit with the class's code (README: 1 input or shader,
//! 2 usage, 3 no Vulkan or display, 4 a bug in shadelab), say `error:` and name
//! the value or flag, and never panic.

use std::process::Command;

fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env(
            "XDG_CACHE_HOME",
            std::env::temp_dir().join("shadelab-exit-codes-cache"),
        )
        .output()
        .expect("shadelab runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs each command line and checks the exit code and that stderr starts with
/// `error:` and contains `needle`.
fn expect(rows: &[(&[&str], i32, &str)]) {
    let mut wrong = Vec::new();
    for (args, code, needle) in rows {
        let (got, stderr) = run(args);
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        let shape = stderr.starts_with("error:") && stderr.contains(needle);
        if got != Some(*code) || !shape {
            wrong.push(format!(
                "{args:?}: exit {got:?} (want {code}), stderr must start with `error:` and \
                 contain `{needle}`:\n{stderr}"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn an_absurd_size_is_a_usage_error_everywhere() {
    let needle = "each side must be 1..=16384";
    expect(&[
        (&["render", "phong_b", "cube", "--size", "0x0"], 2, needle),
        (&["phong_b", "cube", "--size", "0x0"], 2, needle),
        (&["reference", "phong_b", "--size", "0x0"], 2, needle),
        (&["accuracy", "phong_b", "--size", "0x0"], 2, needle),
        (&["view", "phong_b", "cube", "--size", "0x0"], 2, needle),
        (&["tradeoffs", "--size", "0x0"], 2, needle),
        (
            &["render", "phong_b", "cube", "--size", "99999x2"],
            2,
            needle,
        ),
        (&["view", "phong_b", "cube", "--size", "99999x2"], 2, needle),
        (&["accuracy", "phong_b", "--size", "99999x2"], 2, needle),
    ]);
}

#[test]
fn a_device_that_does_not_exist_is_a_usage_error_everywhere() {
    expect(&[
        (
            &[
                "render",
                "phong_b",
                "cube",
                "--device",
                "9",
                "-o",
                "/tmp/x.png",
            ],
            2,
            "--device 9",
        ),
        (
            &["accuracy", "phong_b", "--device", "9", "-o", "/tmp/x.png"],
            2,
            "--device 9",
        ),
        (
            &["tradeoffs", "--device", "9", "--out", "/tmp"],
            2,
            "--device 9",
        ),
    ]);
}

#[test]
fn a_missing_file_is_a_usage_error_everywhere() {
    expect(&[
        (
            &["render", "phong_b", "nothere.obj", "-o", "/tmp/x.png"],
            2,
            "nothere.obj",
        ),
        (&["view", "phong_b", "nothere.obj"], 2, "nothere.obj"),
        (&["check", "nothere/vsX.txt"], 2, "nothere/vsX.txt"),
        (&["build", "nothere/vsX.txt"], 2, "nothere/vsX.txt"),
        (&["render", "nothere/vsX.txt", "cube"], 2, "nothere"),
        (&["reference", "nothere.toml"], 2, "nothere.toml"),
        (&["accuracy", "nothere.toml"], 2, "nothere.toml"),
        (
            &["compare", "nothere.png", "nothere2.png"],
            2,
            "nothere.png",
        ),
        (
            &[
                "render",
                "phong_b",
                "cube",
                "--normal-map",
                "nothere.png",
                "-o",
                "/tmp/x.png",
            ],
            2,
            "nothere.png",
        ),
    ]);
}

#[test]
fn an_unknown_scene_or_pair_is_a_usage_error_everywhere() {
    expect(&[
        (
            &["render", "nosuchscene"],
            2,
            "no scene named `nosuchscene`",
        ),
        (
            &["reference", "nosuchscene"],
            2,
            "no scene named `nosuchscene`",
        ),
        (
            &["accuracy", "nosuchscene"],
            2,
            "no scene named `nosuchscene`",
        ),
        (&["render", "phong_c", "cube"], 2, "did you mean `Phong_a`"),
        (&["view", "phong_c", "cube"], 2, "did you mean `Phong_a`"),
        (
            &["accuracy", "phong_b", "--shader", "phong_c"],
            2,
            "did you mean `Phong_a`",
        ),
    ]);
}

#[test]
fn a_malformed_or_unknown_parameter_is_a_usage_error_everywhere() {
    expect(&[
        (
            &["render", "phong_b", "cube", "--set", "shininess"],
            2,
            "is not NAME=VALUE",
        ),
        (
            &["phong_b", "cube", "--set", "shininess"],
            2,
            "is not NAME=VALUE",
        ),
        (
            &["view", "phong_b", "cube", "--set", "shininess"],
            2,
            "is not NAME=VALUE",
        ),
        (
            &["render", "phong_b", "cube", "--set", "x=nan"],
            2,
            "not a finite number",
        ),
        (
            &["view", "phong_b", "cube", "--set", "x=nan"],
            2,
            "not a finite number",
        ),
        (
            &[
                "render",
                "phong_b",
                "cube",
                "--set",
                "shinines=3",
                "-o",
                "/tmp/x.png",
            ],
            2,
            "--set shinines",
        ),
        (
            &[
                "render",
                "phong_b",
                "cube",
                "--set",
                "shininess=1,2",
                "-o",
                "/tmp/x.png",
            ],
            2,
            "--set shininess",
        ),
        (
            &["render", "phong_b", "cube", "--timeout", "0"],
            2,
            "--timeout",
        ),
        (
            &["view", "phong_b", "cube", "--timeout", "0"],
            2,
            "--timeout",
        ),
    ]);
}

#[test]
fn outputs_that_would_lose_a_file_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.png");
    let b = dir.path().join("b.png");
    image::RgbImage::new(2, 2).save(&a).unwrap();
    image::RgbImage::new(2, 2).save(&b).unwrap();
    let before = std::fs::read(&a).unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let y = dir.path().join("y.png");
    let y = y.to_str().unwrap();
    let jpg = dir.path().join("x.jpg");
    let jpg = jpg.to_str().unwrap();
    expect(&[
        (
            &["compare", a, b, "--diff", a],
            2,
            "is an input of this command",
        ),
        (
            &["render", "phong_b", "cube", "-o", y, "--float", y],
            2,
            "OpenEXR",
        ),
        (
            &["render", "phong_b", "cube", "-o", jpg],
            2,
            "does not end in .png",
        ),
        (
            &["reference", "phong_b", "-o", jpg],
            2,
            "does not end in .png",
        ),
        (
            &["accuracy", "phong_b", "-o", jpg],
            2,
            "does not end in .png",
        ),
        (
            &[
                "render",
                "glsl/vsPhong_b.txt",
                "cube",
                "-o",
                "glsl/vsPhong_b.txt",
            ],
            2,
            "does not end in .png",
        ),
    ]);
    assert_eq!(
        std::fs::read(a).unwrap(),
        before,
        "the expected image is untouched"
    );
    assert!(!dir.path().join("x.jpg").exists() && !dir.path().join("y.png").exists());
}

/// A reader that goes away (`shadelab shader-test DIR | head -1`) ends the
/// command quietly with 141, as a command killed by SIGPIPE, never with a
/// panic; a full standard output is an error naming it, exit 1.
#[test]
fn a_closed_pipe_ends_quietly_and_a_full_stdout_is_an_error() {
    use std::process::Stdio;
    for args in [
        &["shader-test", "tests/shader_tests/pass"][..],
        &["setup"][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("shadelab runs");
        // The reader goes away before the command prints anything (its
        // first line comes after a compile or a package query).
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
    }
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["list"])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("error: cannot write to standard output: No space left on device"),
        "{stderr}"
    );
}
