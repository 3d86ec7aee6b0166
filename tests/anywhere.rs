//! Every command from an empty folder, as an installed shadelab runs there: the
//! scenes, reference solutions, variant shaders and model files are the ones
//! built into the binary, and the commands say so. Real Vulkan on lavapipe
//! with the validation layers on (every message fails the command).
//!
//! The binary is the one cargo built (`CARGO_BIN_EXE_shadelab`) rather than a
//! `cargo install --path .` copy, which would build the whole project again:
//! it is the same program, run with an empty folder as its current folder, and
//! nothing of shadelab's source tree is reachable from there.

use std::path::Path;
use std::process::{Command, Output};

struct Empty {
    dir: tempfile::TempDir,
    cache: tempfile::TempDir,
}

impl Empty {
    fn new() -> Empty {
        Empty {
            dir: tempfile::tempdir().unwrap(),
            cache: tempfile::tempdir().unwrap(),
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn run(&self, args: &[&str]) -> (Output, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .current_dir(self.path())
            .args(args)
            .env("XDG_CACHE_HOME", self.cache.path())
            .env_remove("SHADELAB_CACHE_DIR")
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .expect("shadelab runs");
        let text = format!(
            "{args:?}: exit {:?}\nstdout:\n{}\nstderr:\n{}",
            out.status.code(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!text.contains("panicked"), "{text}");
        (out, text)
    }

    /// The names in the folder, sorted.
    fn listing(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

fn lit_pixels(png: &Path) -> usize {
    let img = image::open(png).unwrap().to_rgb8();
    img.pixels().filter(|p| p.0.iter().any(|c| *c > 20)).count()
}

#[test]
fn a_scene_renders_with_the_built_in_reference_solution() {
    let empty = Empty::new();
    let (out, text) = empty.run(&["render", "uv", "--size", "64x64", "--validation"]);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains(
            "note: using the built-in reference solution of UV (there is no glsl folder here)"
        ),
        "{text}"
    );
    assert_eq!(empty.listing(), ["UV-uv-torus.png"], "{text}");
    let png = empty.path().join("UV-uv-torus.png");
    assert_eq!(image::image_dimensions(&png).unwrap(), (64, 64));
    assert!(lit_pixels(&png) > 500, "the torus is drawn");
}

#[test]
fn accuracy_and_reference_measure_the_built_in_scenes() {
    let empty = Empty::new();
    let (out, text) = empty.run(&["accuracy", "phong_b", "--size", "64x64", "--validation"]);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("targets") && text.contains(": met"), "{text}");
    assert!(
        text.contains("built-in reference solution of Phong_b"),
        "{text}"
    );
    // phong_a's model is a file beside the scene, built in with it.
    let (out, text) = empty.run(&["reference", "phong_a", "--size", "48x48"]);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("coarse-sphere"), "{text}");
    assert_eq!(
        empty.listing(),
        ["phong_a-reference.png", "phong_b-accuracy.png"],
        "{text}"
    );
}

#[test]
fn tradeoffs_run_on_the_built_in_shaders() {
    let empty = Empty::new();
    let (out, text) = empty.run(&[
        "tradeoffs",
        "--draws",
        "1",
        "--size",
        "32x32",
        "--grids",
        "8",
        "--reference-grid",
        "32",
        "--resolutions",
        "32",
        "--validation",
        "--out",
        "report",
    ]);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("note: using the built-in reference solutions"),
        "{text}"
    );
    assert!(
        text.contains("note: using the built-in variant shaders"),
        "{text}"
    );
    let table = std::fs::read_to_string(empty.path().join("report/tradeoffs.md")).unwrap();
    for choice in [
        "Phong_b without FS normalize",
        "CookTorrance as written",
        "uv-torus 8x8",
        "Phong_b at 32x32",
    ] {
        assert!(table.contains(choice), "{choice}: {table}");
    }
    let plot = empty.path().join("report/tradeoffs.png");
    assert_eq!(
        image::image_dimensions(&plot).unwrap(),
        shadelab::tradeoffs::PLOT_SIZE
    );
}

#[test]
fn a_local_scene_replaces_the_built_in_one_and_says_so() {
    let empty = Empty::new();
    std::fs::create_dir(empty.path().join("scenes")).unwrap();
    std::fs::write(
        empty.path().join("scenes/phong_b.toml"),
        "shader = \"Phong_b\"\nmodel = \"cube\"\n",
    )
    .unwrap();
    let (out, text) = empty.run(&["reference", "phong_b", "--size", "32x32"]);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("note: scene phong_b is scenes/phong_b.toml, not the built-in scene"),
        "{text}"
    );
    assert!(text.contains("Phong_b on cube"), "{text}");
}

#[test]
fn a_folder_the_user_names_must_exist() {
    let empty = Empty::new();
    for (args, needle) in [
        (
            &["render", "uv", "--shader-dir", "mine"][..],
            "mine: no such file or directory",
        ),
        (
            &["reference", "uv", "--scene-dir", "mine"][..],
            "cannot list scenes in mine",
        ),
        (
            &["accuracy", "uv", "--scenes", "mine"][..],
            "cannot list scenes in mine",
        ),
        (
            &["render", "uv", "--scene-dir", "mine"][..],
            "cannot list scenes in mine",
        ),
        (
            &[
                "tradeoffs",
                "--variants",
                "mine",
                "--draws",
                "1",
                "--size",
                "16x16",
            ][..],
            "cannot read variant shader mine/fsPhong_b_unnormalized.txt",
        ),
    ] {
        let (out, text) = empty.run(args);
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(
            text.contains(&format!("error: {needle}")),
            "{needle}: {text}"
        );
    }
    assert!(empty.listing().is_empty());
}

#[test]
fn a_problem_the_built_in_solutions_lack_is_named_with_the_closest() {
    let empty = Empty::new();
    let (out, text) = empty.run(&["render", "phong_c", "cube"]);
    assert_eq!(out.status.code(), Some(2), "{text}");
    assert!(
        text.contains("no shader pair named `phong_c` in <built-in>/glsl"),
        "{text}"
    );
    assert!(text.contains("did you mean"), "{text}");
}
