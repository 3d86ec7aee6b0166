//! What the commands do with the user's files, tried as a student and an
//! adversary would: concurrent runs in one folder, a run interrupted while it
//! writes, a check that must leave the folder as it was, an editor's backup
//! file beside the shader.

mod cli_support;

use cli_support::{shadelab, snapshot, stderr, student_folder};
use std::process::Command;

#[test]
fn concurrent_default_commands_in_one_folder_each_keep_their_picture() {
    let dir = student_folder();
    let args = ["simple", "cube", "--size", "32x32"];
    // Warm the compile cache, so the four runs reach the file at about the same time.
    let first = shadelab(dir.path(), &args).output().unwrap();
    assert!(first.status.success(), "{}", stderr(&first));
    std::fs::remove_file(dir.path().join("Simple-cube.png")).unwrap();
    let children: Vec<_> = (0..4)
        .map(|_| {
            shadelab(dir.path(), &args)
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let mut printed: Vec<String> = children
        .into_iter()
        .map(|c| {
            let out = c.wait_with_output().unwrap();
            assert!(out.status.success(), "{}", stderr(&out));
            String::from_utf8_lossy(&out.stdout)
                .lines()
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    printed.sort();
    assert_eq!(
        printed,
        [
            "./Simple-cube-1.png",
            "./Simple-cube-2.png",
            "./Simple-cube-3.png",
            "./Simple-cube.png"
        ]
    );
    for name in &printed {
        assert!(
            image::open(dir.path().join(name)).is_ok(),
            "{name} is a whole PNG"
        );
    }
}

#[test]
fn an_interrupted_render_leaves_the_old_file_whole() {
    let dir = student_folder();
    let keep = dir.path().join("keep.png");
    image::RgbImage::from_pixel(3, 3, image::Rgb([1, 2, 3]))
        .save(&keep)
        .unwrap();
    let old = std::fs::read(&keep).unwrap();
    // A large picture takes long enough to encode that the interrupt lands
    // somewhere in the run: wherever it lands, keep.png is the old picture or
    // a whole new one, never a part of one.
    for delay_ms in [150, 400, 800, 1500] {
        let mut child = shadelab(
            dir.path(),
            &[
                "render",
                "simple",
                "cube",
                "--size",
                "4096x4096",
                "-o",
                "keep.png",
            ],
        )
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        let _ = child.wait();
        let now = std::fs::read(&keep).unwrap();
        if now != old {
            let img = image::load_from_memory(&now).expect("a whole PNG");
            assert_eq!(img.width(), 4096);
        }
    }
}

#[test]
fn check_leaves_the_folder_it_checks_as_it_was() {
    let dir = student_folder();
    let before = snapshot(dir.path());
    for args in [
        &["check"][..],
        &["check", "glsl"][..],
        &["check", "--json"][..],
    ] {
        let out = shadelab(dir.path(), args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    assert_eq!(snapshot(dir.path()), before);
    // The cache went to the user's cache folder.
    assert!(dir.path().join(".cache-home/shadelab/compile").is_dir());
}

#[test]
fn an_unwritable_cache_folder_means_no_cache_and_one_warning() {
    let dir = student_folder();
    let blocked = dir.path().join("not-a-folder");
    std::fs::write(&blocked, b"x").unwrap();
    let out = shadelab(dir.path(), &["check"])
        .env("SHADELAB_CACHE_DIR", blocked.join("cache"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.matches("compiling without a cache").count(), 1, "{err}");
}

#[test]
fn an_editors_backup_is_not_a_shader() {
    let dir = student_folder();
    // Emacs' first save leaves the old text as fsPhong_b.txt~; a syntax error
    // saved into the real file must be what every command sees.
    let real = dir.path().join("glsl/fsPhong_b.txt");
    std::fs::copy(&real, dir.path().join("glsl/fsPhong_b.txt~")).unwrap();
    std::fs::copy(&real, dir.path().join("glsl/fsPhong_b.txt.orig")).unwrap();
    let text = std::fs::read_to_string(&real).unwrap();
    std::fs::write(&real, text.replacen(';', "", 1)).unwrap();
    let out = shadelab(dir.path(), &["check"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert_eq!(
        stdout.matches("Phong_b: ").count(),
        1,
        "listed once: {stdout}"
    );
    assert!(stdout.contains("Phong_b: FAILED"), "{stdout}");
    let out = shadelab(dir.path(), &["render", "phong_b", "cube", "-o", "x.png"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("glsl/fsPhong_b.txt:"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_model_whose_triangles_are_all_degenerate_is_reported() {
    let dir = student_folder();
    std::fs::write(
        dir.path().join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n",
    )
    .unwrap();
    let out = shadelab(dir.path(), &["render", "simple", "flat.obj", "-o", "x.png"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("flat.obj: all 2 triangle(s) have zero area"),
        "{}",
        stderr(&out)
    );
}
