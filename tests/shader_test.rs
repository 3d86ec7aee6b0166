//! `shadelab shader-test` as a user runs it, on the project's own
//! `.shader_test` files (tests/shader_tests/): every file under `pass/` passes
//! (each texture command among them), every file under `fail/` fails (wrong
//! expectations, a texture read wrong, a tolerance edge, a compile error), `skip/` skips with its reason, `malformed/` fails naming its
//! file and line; an endless loop fails with a timeout and the run goes on;
//! the JSON and JUnit outputs; exit codes. Validation is on: a message fails
//! the file.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn shadelab(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env(
            "SHADELAB_CACHE_DIR",
            std::env::temp_dir().join("shadelab-shader-test-cache"),
        )
        .args(args)
        .output()
        .expect("shadelab runs");
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// file -> (result, message) from `--json`.
fn results(json: &str) -> BTreeMap<String, (String, String)> {
    let v: serde_json::Value = serde_json::from_str(json).expect("--json prints JSON");
    v["results"]
        .as_array()
        .expect("a results array")
        .iter()
        .map(|r| {
            (
                r["file"].as_str().unwrap().to_string(),
                (
                    r["result"].as_str().unwrap().to_string(),
                    r["message"].as_str().unwrap_or("").to_string(),
                ),
            )
        })
        .collect()
}

#[test]
fn each_file_comes_to_the_verdict_its_folder_names() {
    let junit = tempfile::NamedTempFile::new().unwrap();
    let junit_path = junit.path().to_str().unwrap().to_string();
    let (code, stdout, stderr) = shadelab(&[
        "shader-test",
        "--validation",
        "--json",
        "--junit",
        &junit_path,
        "tests/shader_tests/pass",
        "tests/shader_tests/fail",
        "tests/shader_tests/skip",
        "tests/shader_tests/malformed",
    ]);
    assert_eq!(code, 1, "a file failed, so exit 1\n{stdout}\n{stderr}");
    let got = results(&stdout);
    let mut counts = BTreeMap::new();
    for (file, (result, message)) in &got {
        let folder = file.split('/').nth(2).unwrap();
        let want = match folder {
            "pass" => "pass",
            "fail" | "malformed" => "fail",
            "skip" => "skip",
            other => panic!("{other}"),
        };
        assert_eq!(result, want, "{file}: {message}");
        if want != "pass" {
            assert!(!message.is_empty(), "{file} says why it is not a pass");
        }
        *counts.entry(want).or_insert(0) += 1;
    }
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // Every drawn file says whose SPIR-V drew it; glslang's only where naga
    // cannot compile the shader (gl_ClipDistance), with the reason.
    let mut from_glslang = Vec::new();
    for r in v["results"].as_array().unwrap() {
        let file = r["file"].as_str().unwrap();
        let drawn = !std::fs::read_to_string(file)
            .unwrap()
            .contains("\nlink error");
        if file.contains("/pass/") {
            assert_eq!(r["compiler"].is_string(), drawn, "{file}: {r}");
        }
        if r["compiler"] == "glslang" {
            assert!(r["fallback_reason"].is_string(), "{file}: {r}");
            from_glslang.push(file.rsplit('/').next().unwrap().to_string());
        }
    }
    from_glslang.sort();
    assert_eq!(
        from_glslang,
        [
            "clip-distances.shader_test",
            "clip-plane-ignored.shader_test",
            "clip-planes.shader_test"
        ]
    );
    assert_eq!(
        v["summary"]["drawn"]["glslang"].as_u64(),
        Some(from_glslang.len() as u64)
    );
    assert_eq!(v["summary"]["pass"], counts["pass"]);
    assert_eq!(v["summary"]["fail"], counts["fail"]);
    assert_eq!(v["summary"]["skip"], counts["skip"]);
    let xml = std::fs::read_to_string(junit.path()).unwrap();
    assert_eq!(xml.matches("<testcase").count(), got.len());
}

#[test]
fn failures_say_where_and_what() {
    let (code, stdout, _) = shadelab(&[
        "shader-test",
        "--json",
        "tests/shader_tests/fail",
        "tests/shader_tests/malformed",
        "tests/shader_tests/skip",
    ]);
    assert_eq!(code, 1);
    let got = results(&stdout);
    let msg = |f: &str| got[&format!("tests/shader_tests/{f}")].1.clone();
    let wrong = msg("fail/wrong-colour.shader_test");
    assert!(
        wrong.contains("line 14")
            && wrong.contains("expected 1.000000 0.000000 0.000000 1.000000")
            && wrong.contains("observed 0.000000 1.000000 0.000000 1.000000"),
        "{wrong}"
    );
    assert!(msg("fail/one-pixel-off.shader_test").contains("probe at (20, 0)"));
    assert!(msg("fail/unknown-uniform.shader_test").contains("nowhere"));
    assert!(msg("fail/link-error-expected.shader_test").contains("link error"));
    let compile = msg("fail/link-error-but-compile-error.shader_test");
    assert!(
        compile.contains("does not compile") && compile.contains(":12:"),
        "{compile}"
    );
    assert!(msg("fail/does-not-compile.shader_test").contains(":9:"));
    let section = msg("malformed/unknown-section.shader_test");
    assert!(
        section.starts_with(
            "tests/shader_tests/malformed/unknown-section.shader_test:4: unknown section"
        ),
        "{section}"
    );
    assert!(msg("malformed/bad-probe.shader_test").contains(".shader_test:12:"));
    assert!(msg("malformed/absurd-size.shader_test").contains(":2:"));
    // Files that would check nothing: each names its line and what is wrong.
    for (file, want) in [
        ("empty", ":1: nothing to check"),
        ("nothing-to-check", ":1: nothing to check"),
        (
            "header-without-bracket",
            ":5: `[fragment shader`: a section header without its `]`",
        ),
        ("nan-probe", ":14: `nan` is not a finite number"),
        ("nan-rect", ":13: `nan` is not a finite number"),
        (
            "probe-outside",
            "line 14: probe at (500, 500) is outside the 250x250 framebuffer",
        ),
    ] {
        let m = msg(&format!("malformed/{file}.shader_test"));
        assert!(m.contains(want), "{file}: {m}");
    }
    assert!(msg("skip/extension.shader_test").contains("GL_ARB_gpu_shader_fp64"));
    assert!(msg("skip/unknown-command.shader_test").contains("enable GL_BLEND"));
    assert!(msg("fail/second-section-error.shader_test").contains(":12:"));
    assert!(msg("skip/geometry-shader.shader_test").contains("[geometry shader]"));
    assert!(msg("skip/texture-rgbw-1d.shader_test").contains("texture rgbw 1D"));
    assert!(msg("fail/texture-wrong-quadrant.shader_test").contains("probe at (187, 62)"));
}

#[test]
fn the_piglit_line_per_file_and_the_summary() {
    let (code, stdout, stderr) = shadelab(&[
        "shader-test",
        "tests/shader_tests/pass/clear.shader_test",
        "tests/shader_tests/skip",
    ]);
    assert_eq!(code, 0, "skips are not failures\n{stdout}\n{stderr}");
    assert!(
        stdout.starts_with(
            "tests/shader_tests/pass/clear.shader_test\nPIGLIT: {\"result\": \"pass\"}\n"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("PIGLIT: {\"result\": \"skip\"}"));
    assert_eq!(stdout.lines().last(), Some("1 passed, 0 failed, 5 skipped"));
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn an_endless_loop_fails_with_a_timeout_and_the_run_goes_on() {
    let (code, stdout, stderr) = shadelab(&[
        "shader-test",
        "--json",
        "--timeout",
        "1",
        "tests/shader_tests/timeout/endless-loop.shader_test",
        "tests/shader_tests/pass/draw-rect.shader_test",
    ]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    let got = results(&stdout);
    let (result, message) = &got["tests/shader_tests/timeout/endless-loop.shader_test"];
    assert_eq!(result, "fail");
    assert!(message.contains("did not finish"), "{message}");
    assert_eq!(
        got["tests/shader_tests/pass/draw-rect.shader_test"].0,
        "pass"
    );
}

#[test]
fn a_path_that_does_not_exist_is_a_usage_error() {
    let (code, _, stderr) = shadelab(&["shader-test", "tests/shader_tests/nowhere.shader_test"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("nowhere.shader_test: no such file or folder"),
        "{stderr}"
    );
    assert!(Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/shader_tests")
        .is_dir());
}
