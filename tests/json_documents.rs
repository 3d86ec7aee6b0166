//! `--json` on every exit: each command that takes it prints one document,
//! whether it succeeds or fails (a usage error clap refuses, a name that
//! matches nothing, a shader that does not compile), and the document has the
//! same top-level fields every time, in the same order: `error` is `null` on
//! success and says the class, the exit code and the message on failure.

mod cli_support;

use cli_support::{root, shadelab, student_folder};
use std::path::Path;

/// Runs shadelab in `dir`: the exit code and the parsed document.
fn run(dir: &Path, args: &[&str]) -> (i32, serde_json::Value) {
    let out = shadelab(dir, args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: stdout is not one JSON document ({e}): {stdout}\nstderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), doc)
}

fn keys(doc: &serde_json::Value) -> Vec<String> {
    doc.as_object().unwrap().keys().cloned().collect()
}

fn folder() -> tempfile::TempDir {
    let dir = student_folder();
    let d = dir.path();
    std::fs::copy(
        root().join("glsl/vsSimple.txt"),
        d.join("glsl/vsBroken.txt"),
    )
    .unwrap();
    std::fs::write(
        d.join("glsl/fsBroken.txt"),
        "#version 150\nvoid main() { x }\n",
    )
    .unwrap();
    std::fs::copy(
        root().join("tests/shader_tests/pass/clear.shader_test"),
        d.join("t.shader_test"),
    )
    .unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([9, 9, 9]))
        .save(d.join("a.png"))
        .unwrap();
    dir
}

#[test]
fn every_json_document_has_the_same_fields_on_success_and_on_failure() {
    let dir = folder();
    let d = dir.path();
    let cases: &[(&[&str], &[&[&str]])] = &[
        (
            &[
                "render", "simple", "cube", "--size", "16x16", "-o", "r.png", "--json",
            ],
            &[
                &["render", "simple", "cube", "--size", "0x0", "--json"],
                &["render", "nosuch", "cube", "--json"],
                &["render", "broken", "cube", "-o", "b.png", "--json"],
                &["simple", "cube", "--json", "--bogus"],
            ],
        ),
        (
            &["check", "--json", "glsl/vsSimple.txt"],
            &[&["check", "--json", "nosuch/"]],
        ),
        (
            &["shader-test", "t.shader_test", "--json"],
            &[&["shader-test", "nosuch.shader_test", "--json"]],
        ),
        (
            &[
                "accuracy", "simple", "--size", "96x96", "-o", "acc.png", "--json",
            ],
            &[&["accuracy", "nosuch", "--json"]],
        ),
        (
            &["compare", "a.png", "a.png", "--json"],
            &[&["compare", "a.png", "missing.png", "--json"]],
        ),
        (&["devices", "--json"], &[&["devices", "--json", "--bogus"]]),
        (
            &["grade", ".", "--problems", "Simple", "--no-html", "--json"],
            &[&["grade", "nosuch", "--json"]],
        ),
    ];
    for (success, failures) in cases {
        let (code, good) = run(d, success);
        assert_eq!(code, 0, "{success:?}: {good}");
        assert!(good["error"].is_null(), "{success:?}: {good}");
        for failure in *failures {
            let (code, bad) = run(d, failure);
            assert_ne!(code, 0, "{failure:?}");
            assert_eq!(keys(&bad), keys(&good), "{failure:?} against {success:?}");
            let error = &bad["error"];
            assert_eq!(error["exit_code"], code, "{failure:?}: {bad}");
            assert!(
                error["message"].as_str().is_some_and(|m| !m.is_empty()),
                "{bad}"
            );
            assert!(
                ["usage", "input", "shader", "device", "internal"]
                    .contains(&error["class"].as_str().unwrap_or_default()),
                "{bad}"
            );
            for key in keys(&good).iter().filter(|k| *k != "error") {
                assert!(bad[key].is_null(), "{failure:?}: {key} is {}", bad[key]);
            }
        }
    }
}

#[test]
fn a_shader_that_does_not_compile_gives_its_diagnostics_in_the_document() {
    let dir = folder();
    let (code, doc) = run(
        dir.path(),
        &["render", "broken", "cube", "-o", "b.png", "--json"],
    );
    assert_eq!(code, 1);
    assert_eq!(doc["error"]["class"], "shader");
    let first = &doc["error"]["diagnostics"][0];
    assert_eq!(first["file"], "glsl/fsBroken.txt", "{doc}");
    assert_eq!(first["line"], 2, "{doc}");
}

#[test]
fn fields_that_can_be_absent_are_null_not_missing() {
    let dir = folder();
    let (_, doc) = run(dir.path(), &["check", "--json", "glsl/vsBroken.txt"]);
    let unit = &doc["units"][0];
    assert!(
        unit.get("compiler").is_some() && unit.get("fallback_reason").is_some(),
        "{doc}"
    );
    let (_, doc) = run(
        dir.path(),
        &["grade", ".", "--problems", "Simple", "--no-html", "--json"],
    );
    let problem = &doc["submissions"][0]["problems"][0];
    assert!(problem.get("diagnostics").is_some(), "{doc}");
    let view = &problem["views"][0];
    assert!(
        view.get("fit").is_some() && view.get("reference_image").is_some(),
        "{doc}"
    );
    // No report written: no path to a picture that is not there.
    for picture in ["image", "model_image", "heat_map", "reference_image"] {
        assert!(view[picture].is_null(), "{picture}: {doc}");
    }
    let (_, doc) = run(
        dir.path(),
        &[
            "grade",
            ".",
            "--problems",
            "Simple",
            "--out",
            "report",
            "--json",
        ],
    );
    let view = &doc["submissions"][0]["problems"][0]["views"][0];
    for picture in ["image", "model_image", "heat_map", "reference_image"] {
        let path = view[picture]
            .as_str()
            .unwrap_or_else(|| panic!("{picture}: {doc}"));
        assert!(dir.path().join("report").join(path).is_file(), "{path}");
    }
}
