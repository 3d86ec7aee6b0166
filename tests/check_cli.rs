//! `shadelab check` and `shadelab build` as a user runs them: the printed
//! diagnostics for a corpus of broken shaders (insta snapshots, so a worse
//! message is a failing test), exit codes, a missing or crashing glslang.

mod skip;

use std::path::Path;
use std::process::{Command, Output};

fn shadelab(args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    // Relative paths from the repository root keep messages path-stable.
    cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args(args);
    cmd
}

fn run(mut cmd: impl std::borrow::BorrowMut<Command>) -> (i32, String, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = cmd.borrow_mut().output().expect("shadelab runs");
    (
        status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&stdout).into_owned(),
        String::from_utf8_lossy(&stderr).into_owned(),
    )
}

fn glslang_present() -> bool {
    let ok = Command::new("glslangValidator")
        .arg("--version")
        .output()
        .is_ok();
    ok || skip::missing("glslangValidator", "tools/setup installs glslang-tools")
}

fn assert_no_panic(stderr: &str) {
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("RUST_BACKTRACE"), "{stderr}");
}

/// Checks `tests/broken/vsNAME.txt` with its partner and snapshots the output.
fn broken(name: &str) -> String {
    let path = format!("tests/broken/vs{name}.txt");
    let (code, stdout, stderr) = run(shadelab(&["check", "--no-cache", &path]));
    assert_no_panic(&stderr);
    assert_eq!(code, 1, "{name} must fail with exit 1:\n{stdout}{stderr}");
    assert!(stdout.contains(&format!("{name}: FAILED")), "{stdout}");
    stdout
}

macro_rules! broken_snapshot {
    ($test:ident, $name:literal) => {
        #[test]
        fn $test() {
            if !glslang_present() {
                return;
            }
            insta::assert_snapshot!($name, broken($name));
        }
    };
}

broken_snapshot!(syntax_error, "Syntax");
broken_snapshot!(unknown_attribute, "UnknownAttribute");
broken_snapshot!(framework_uniform_with_the_wrong_type, "FrameworkType");
broken_snapshot!(undeclared_identifier, "Undeclared");
broken_snapshot!(uniform_type_differs_between_stages, "StageMismatch");
broken_snapshot!(fragment_input_never_written, "MissingVarying");
broken_snapshot!(wrong_version, "WrongVersion");
broken_snapshot!(sampler_used_as_a_value, "BadSampler");
broken_snapshot!(non_utf8_file, "NotUtf8");
broken_snapshot!(empty_file, "Empty");
broken_snapshot!(
    an_error_from_a_macro_names_its_use_and_definition,
    "MacroTypo"
);
broken_snapshot!(
    a_pasted_location_layout_says_how_to_allow_it,
    "PastedLayout"
);
broken_snapshot!(an_output_named_like_a_framework_input_says_so, "NameClash");
broken_snapshot!(
    a_syntax_error_has_no_follow_on_missing_entry_point,
    "NoMainAfterSyntax"
);
// A helper defined after a syntax error: Mesa (glslparsertest) reports the
// syntax error alone, not glslang's placeless "No function definition
// (body) found: half_of(f1;".
broken_snapshot!(
    a_syntax_error_has_no_follow_on_missing_function_body,
    "HelperAfterSyntax"
);

#[test]
fn the_repository_shaders_check_clean() {
    let (code, stdout, stderr) = run(shadelab(&["check", "--no-cache"]));
    assert_no_panic(&stderr);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("Simple: ok"), "{stdout}");
    assert!(stdout.contains("0 errors"), "{stdout}");
}

#[test]
fn json_output_carries_the_diagnostic_fields() {
    let (code, stdout, _) = run(shadelab(&[
        "check",
        "--no-cache",
        "--no-glslang",
        "--format",
        "json",
        "tests/broken/vsUnknownAttribute.txt",
    ]));
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("valid JSON");
    let unit = &v["units"][0];
    assert_eq!(unit["name"], "UnknownAttribute");
    assert_eq!(unit["ok"], false);
    let d = &unit["diagnostics"][0];
    assert_eq!(d["severity"], "error");
    assert_eq!(d["file"], "tests/broken/vsUnknownAttribute.txt");
    assert_eq!(d["line"], 4);
    assert_eq!(d["column"], 9);
    assert!(v["errors"].as_u64().unwrap() >= 1);
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["check", "--bogus"][..],
        &["check", "no/such/dir"],
        &["check", "Cargo.toml"],
        &["check", "--format", "xml"],
        &["build", "--out", "Cargo.toml"],
    ] {
        let (code, stdout, stderr) = run(shadelab(args));
        assert_no_panic(&stderr);
        assert_eq!(code, 2, "{args:?}: {stdout}{stderr}");
        assert!(!stderr.trim().is_empty(), "{args:?} says why");
    }
    let (_, _, stderr) = run(shadelab(&["check", "no/such/dir"]));
    assert!(
        stderr.contains("no/such/dir: no such file or directory"),
        "{stderr}"
    );
}

#[test]
fn a_missing_glslang_is_a_warning_and_required_makes_it_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-glslang-here");
    let (code, stdout, stderr) =
        run(shadelab(&["check", "--no-cache", "glsl/vsSimple.txt"])
            .env("SHADELAB_GLSLANG", &missing));
    assert_no_panic(&stderr);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("warning: no second opinion"), "{stdout}");
    let (code, stdout, _) = run(shadelab(&[
        "check",
        "--no-cache",
        "--require-glslang",
        "glsl/vsSimple.txt",
    ])
    .env("SHADELAB_GLSLANG", &missing));
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("error: no second opinion"), "{stdout}");
}

#[cfg(unix)]
#[test]
fn a_crashing_glslang_is_no_second_opinion_not_a_crash() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("glslangValidator");
    std::fs::write(&fake, "#!/bin/sh\nkill -SEGV $$\n").unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let (code, stdout, stderr) =
        run(shadelab(&["check", "--no-cache", "glsl/"]).env("SHADELAB_GLSLANG", &fake));
    assert_no_panic(&stderr);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("segmentation fault"), "{stdout}");
}

#[test]
fn a_second_check_of_unchanged_files_comes_from_the_cache() {
    let cache = tempfile::tempdir().unwrap();
    let json = |cmd: Command| -> serde_json::Value {
        let (code, stdout, stderr) = run(cmd);
        assert_eq!(code, 0, "{stdout}{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let check = || {
        let mut c = shadelab(&["check", "--format", "json", "glsl/"]);
        c.env("SHADELAB_CACHE_DIR", cache.path());
        c
    };
    let first = json(check());
    assert_eq!(first["units"][0]["from_cache"], false);
    let second = json(check());
    assert_eq!(second["units"][0]["from_cache"], true);
    assert_eq!(
        first["units"][0]["compiler"],
        second["units"][0]["compiler"]
    );
}

#[test]
fn build_writes_spirv_and_the_interface_and_nothing_for_a_failure() {
    let out = tempfile::tempdir().unwrap();
    let out_dir = out.path().to_str().unwrap();
    let (code, stdout, stderr) = run(shadelab(&["build", "--no-cache", "--out", out_dir]));
    assert_no_panic(&stderr);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let spv = std::fs::read(out.path().join("Simple.vert.spv")).unwrap();
    assert_eq!(&spv[..4], &0x0723_0203u32.to_le_bytes());
    assert!(out.path().join("Simple.frag.spv").is_file());
    let iface: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("Simple.interface.json")).unwrap())
            .unwrap();
    assert_eq!(iface["compiler"], "naga");
    assert_eq!(
        iface["uniform_block"]["members"][0]["name"],
        "ModelViewProjection"
    );
    assert_eq!(iface["vertex_inputs"][0]["location"], 0);

    let (code, _, _) = run(shadelab(&[
        "build",
        "--no-cache",
        "--out",
        out_dir,
        "tests/broken/vsSyntax.txt",
    ]));
    assert_eq!(code, 1);
    assert!(!Path::new(out_dir).join("Syntax.vert.spv").exists());
}

#[test]
fn build_can_keep_glslangs_spirv_on_request() {
    if !glslang_present() {
        return;
    }
    let out = tempfile::tempdir().unwrap();
    let (code, stdout, _) = run(shadelab(&[
        "build",
        "--no-cache",
        "--compiler",
        "glslang",
        "--out",
        out.path().to_str().unwrap(),
    ]));
    assert_eq!(code, 0, "{stdout}");
    let iface: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("Simple.interface.json")).unwrap())
            .unwrap();
    assert_eq!(iface["compiler"], "glslang");
    assert!(iface["fallback_reason"]
        .as_str()
        .unwrap()
        .contains("glslang's SPIR-V was asked for"));
}

#[test]
fn a_lone_file_is_checked_alone_and_free_interface_takes_any_names() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("blur.frag");
    std::fs::write(
        &file,
        "#version 150\nuniform float radius = 2.0;\nin vec2 anything;\nout vec4 result;\nvoid main() { result = vec4(anything * radius, 0.0, 1.0); }\n",
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let (code, stdout, stderr) = run(shadelab(&["check", "--no-cache", "--free-interface", path]));
    assert_no_panic(&stderr);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("blur: ok"), "{stdout}");

    let vs = dir.path().join("vsLone.txt");
    std::fs::write(
        &vs,
        "#version 150\nin vec3 tangent;\nvoid main() { gl_Position = vec4(tangent, 1.0); }\n",
    )
    .unwrap();
    let (code, stdout, _) = run(shadelab(&["check", "--no-cache", vs.to_str().unwrap()]));
    assert_eq!(
        code, 1,
        "framework rules apply without --free-interface: {stdout}"
    );
    assert!(
        stdout.contains("unknown vertex input `tangent`"),
        "{stdout}"
    );
    // build needs both stages.
    let out = dir.path().join("out");
    let (code, stdout, _) = run(shadelab(&[
        "build",
        "--no-cache",
        "--out",
        out.to_str().unwrap(),
        "--free-interface",
        vs.to_str().unwrap(),
    ]));
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("its partner"), "{stdout}");
    assert!(stdout.contains("fsLone.txt does not exist"), "{stdout}");
}

/// Whether this shadelab was built with glslang-dev, so it can be a worker.
fn worker_built() -> bool {
    shadelab::compiler::glslang_worker::serve::AVAILABLE
        || skip::missing(
            "glslang as a library (this shadelab was built without it)",
            "tools/setup installs glslang-dev",
        )
}

/// A glslang worker program that dies of a segfault in the middle of the first
/// job it gets (the first one started), and is the real worker after that.
#[cfg(unix)]
fn worker_that_crashes_once(dir: &Path) -> std::path::PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let path = dir.join("worker");
    std::fs::write(
        &path,
        format!(
            "#!/bin/sh\nif mkdir '{}' 2>/dev/null; then head -c 5 >/dev/null; kill -SEGV $$; fi\nexec '{}' \"$@\"\n",
            dir.join("crashed").display(),
            env!("CARGO_BIN_EXE_shadelab")
        ),
    )
    .unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

/// `check --format json` of Simple then Undeclared, one pair at a time, with
/// the glslang worker crashing in the middle of Simple's first job.
#[cfg(unix)]
fn check_with_a_worker_crash(extra: &[&str]) -> (i32, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let worker = worker_that_crashes_once(dir.path());
    let mut args = vec!["check", "--no-cache", "--format", "json"];
    args.extend_from_slice(extra);
    args.extend(["glsl/vsSimple.txt", "tests/broken/vsUndeclared.txt"]);
    let (code, stdout, stderr) = run(shadelab(&args)
        .env("SHADELAB_GLSLANG_WORKER", &worker)
        .env("RAYON_NUM_THREADS", "1"));
    assert_no_panic(&stderr);
    (code, serde_json::from_str(&stdout).expect("valid JSON"))
}

#[cfg(unix)]
#[test]
fn a_glslang_worker_crash_is_no_second_opinion_and_the_next_pair_is_still_checked() {
    if !glslang_present() || !worker_built() {
        return;
    }
    let (code, v) = check_with_a_worker_crash(&[]);
    assert_eq!(code, 1, "Undeclared fails: {v}");
    let simple = &v["units"][0];
    assert_eq!(simple["name"], "Simple");
    assert_eq!(simple["ok"], true, "{simple}");
    let warning = simple["diagnostics"][0]["message"].as_str().unwrap();
    assert!(warning.starts_with("no second opinion"), "{warning}");
    assert!(warning.contains("segmentation fault"), "{warning}");
    // The next pair gets glslang's verdict from a fresh worker: the undeclared
    // name is glslang's error, on the student's line.
    let undeclared = &v["units"][1];
    assert_eq!(undeclared["ok"], false);
    let d = &undeclared["diagnostics"][0];
    assert_eq!(d["origin"], "glslang", "{undeclared}");
    assert!(
        d["message"].as_str().unwrap().contains("'shininess'"),
        "{d}"
    );
    assert_eq!(undeclared["diagnostics"].as_array().unwrap().len(), 1);
}

#[cfg(unix)]
#[test]
fn a_glslang_worker_crash_with_require_glslang_is_an_error() {
    if !glslang_present() || !worker_built() {
        return;
    }
    let (code, v) = check_with_a_worker_crash(&["--require-glslang"]);
    assert_eq!(code, 1);
    let simple = &v["units"][0];
    assert_eq!(simple["ok"], false, "{simple}");
    let d = &simple["diagnostics"][0];
    assert_eq!(d["severity"], "error");
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .starts_with("no second opinion"),
        "{d}"
    );
}

/// glslang names a syntax error's line only; the place on the line is
/// where the adapter's own parser stopped: the token glslang did not expect.
#[test]
fn a_syntax_error_points_at_the_token_on_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("flat.frag");
    std::fs::write(
        &f,
        "#version 150\nout vec4 c;\nvoid main() {\n    c = vec4(1.0) }\n",
    )
    .unwrap();
    let (code, stdout, stderr) = run(shadelab(&[
        "check",
        "--free-interface",
        f.to_str().unwrap(),
    ]));
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stdout.contains("syntax error"), "{stdout}");
    // Line 4, column 19: the `}` where `;` should be.
    assert!(stdout.contains("flat.frag:4:19"), "{stdout}");
    assert_no_panic(&stderr);
}
