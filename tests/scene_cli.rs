//! `shadelab render NAME` with no model draws the problem's scene, `--scene`
//! picks one, flags override it: real lavapipe renders with validation on.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs shadelab in `dir` with the shipped shaders and scenes.
fn shadelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .arg("render")
        .args(args)
        .arg("--shader-dir")
        .arg(root().join("glsl"))
        .arg("--scene-dir")
        .arg(root().join("scenes"))
        .arg("--validation")
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn pixels(path: PathBuf) -> (u32, u32, Vec<u8>) {
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

#[test]
fn a_name_without_a_model_draws_its_scene() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = shadelab(d, &["uv", "--size", "96x96", "-o", "scene.png", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["model"], "uv-torus");
    // The same picture spelled out with flags: scenes/uv.toml's values.
    let o = shadelab(
        d,
        &[
            "UV",
            "uv-torus",
            "--normal-map",
            "bumpy",
            "--grid",
            "96",
            "--light",
            "3,4,5",
            "--camera",
            "0,35,3.8",
            "--size",
            "96x96",
            "-o",
            "flags.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(pixels(d.join("scene.png")), pixels(d.join("flags.png")));
}

#[test]
fn flags_override_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = shadelab(d, &["uv", "--size", "64x48", "-o", "bumpy.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = shadelab(
        d,
        &[
            "uv",
            "--size",
            "64x48",
            "--set",
            "use_normal_map=0",
            "-o",
            "smooth.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, bumpy) = pixels(d.join("bumpy.png"));
    assert_eq!((w, h), (64, 48));
    assert_ne!(bumpy, pixels(d.join("smooth.png")).2);
    // --scene takes another problem's scene: Phong_b on phong_a's coarse sphere.
    let o = shadelab(
        d,
        &[
            "phong_b", "--scene", "phong_a", "--size", "32x32", "--json", "-o", "x.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (&report["shader"], &report["model"]),
        (&"Phong_b".into(), &"coarse-sphere".into())
    );
}

#[test]
fn a_missing_scene_is_a_usage_error_and_a_broken_one_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A misspelt scene name: the closest one is suggested.
    let o = shadelab(d, &["phong_c", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("no scene named `phong_c`") && e.contains("did you mean `phong_a`?"),
        "{e}"
    );
    assert!(!d.join("x.png").exists());
    // Simple has its scene like the other problems.
    let o = shadelab(d, &["simple", "-o", "simple.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(
        d.join("bad.toml"),
        "shader = \"Phong_b\"\nmodel = \"cube\"\nshinyness = 3\n",
    )
    .unwrap();
    // A broken file is bad input (exit 1), not a usage mistake.
    let o = shadelab(d, &["phong_b", "--scene", "bad.toml", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml") && e.contains("line 3") && e.contains("shinyness"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
}

/// A student's pair in the reference solution's scene: a scene parameter the
/// pair does not declare is skipped with a note; one given with `--set` must
/// still exist.
#[test]
fn a_scene_parameter_the_pair_does_not_declare_is_skipped_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let student = dir.path().join("student");
    std::fs::create_dir_all(&student).unwrap();
    for f in ["vsCookTorrance.txt", "fsCookTorrance.txt"] {
        let text = std::fs::read_to_string(root().join("glsl").join(f)).unwrap();
        std::fs::write(student.join(f), text.replace("ct_terms", "ct_mode")).unwrap();
    }
    let vs = student.join("vsCookTorrance.txt");
    let vs = vs.to_str().unwrap();
    let o = shadelab(
        dir.path(),
        &[
            vs,
            "--scene",
            "cooktorrance",
            "--size",
            "64x64",
            "-o",
            "x.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("note: the scene's parameter `ct_terms` is skipped"),
        "{}",
        stderr(&o)
    );
    let (w, _, px) = pixels(dir.path().join("x.png"));
    assert_eq!(w, 64);
    assert!(px.iter().any(|b| *b > 40), "the torus is drawn");
    let o = shadelab(
        dir.path(),
        &[
            vs,
            "--scene",
            "cooktorrance",
            "--size",
            "64x64",
            "--set",
            "ct_terms=1",
            "-o",
            "y.png",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("ct_mode"), "{}", stderr(&o));
    assert!(!dir.path().join("y.png").exists());
}
