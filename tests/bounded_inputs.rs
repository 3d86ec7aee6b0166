//! Inputs are read only from regular files, within the sizes `src/limits.rs`
//! states: a device, a FIFO or a folder named as a model, a material library,
//! a normal map or a shader is refused with what it is, at once, and a PNG
//! whose header asks for more than the largest normal map is refused before
//! anything is decoded.

mod cli_support;

use cli_support::{mkfifo, stderr};
use shadelab::limits;
use shadelab::model::{load_obj_text, ModelOptions};
use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

fn shadelab(dir: &Path, args: &[&str]) -> Output {
    let mut child = cli_support::shadelab(dir, args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // A read that hangs on a FIFO, or grows on /dev/zero, fails the test
    // instead of stalling it.
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("{args:?} did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Writes a PNG at `path` whose header says `side` x `side` RGB, with sixteen
/// rows of data: a few KB on disk that would decode to gigabytes.
fn png_header_only(path: &Path, side: u32) {
    let file = std::fs::File::create(path).unwrap();
    let mut encoder = png::Encoder::new(file, side, side);
    encoder.set_color(png::ColorType::Rgb);
    let writer = encoder.write_header().unwrap();
    let mut rows = writer.into_stream_writer().unwrap();
    std::io::Write::write_all(&mut rows, &vec![0x80; side as usize * 3 * 16]).unwrap();
    std::io::Write::flush(&mut rows).unwrap();
    // The rest never comes (finishing would need every row).
    std::mem::forget(rows);
}

#[test]
fn devices_fifos_and_folders_are_refused_as_inputs_with_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("pipe.obj"));
    std::fs::create_dir(d.join("folder.obj")).unwrap();
    for (args, what) in [
        (
            &["render", "simple", "/dev/zero", "-o", "x.png"][..],
            "a character device",
        ),
        (
            &["render", "simple", "pipe.obj", "-o", "x.png"][..],
            "a FIFO",
        ),
        (
            &["render", "simple", "folder.obj", "-o", "x.png"][..],
            "a folder",
        ),
        (
            &[
                "render",
                "uv",
                "uv-torus",
                "--normal-map",
                "/dev/zero",
                "-o",
                "x.png",
            ][..],
            "a character device",
        ),
        (
            &["compare", "/dev/zero", "/dev/zero"][..],
            "a character device",
        ),
    ] {
        let out = shadelab(d, args);
        let err = stderr(&out);
        assert!(
            matches!(out.status.code(), Some(1) | Some(2)),
            "{args:?}: {err}"
        );
        assert!(err.contains(what), "{args:?} says it is {what}: {err}");
        assert!(!d.join("x.png").exists());
    }
}

#[test]
fn a_material_library_that_is_a_device_or_a_fifo_is_a_warning_not_a_hang() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("pipe.mtl"));
    for lib in ["/dev/zero", "pipe.mtl"] {
        std::fs::write(
            d.join("m.obj"),
            format!("mtllib {lib}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        )
        .unwrap();
        let out = shadelab(d, &["render", "simple", "m.obj", "-o", "m.png"]);
        let err = stderr(&out);
        assert!(out.status.success(), "{lib}: {err}");
        assert!(
            err.contains("materials not used") && err.contains("not a file"),
            "{err}"
        );
    }
}

#[test]
fn a_normal_map_larger_than_the_limit_is_refused_from_its_header() {
    let dir = tempfile::tempdir().unwrap();
    let huge = dir.path().join("huge.png");
    png_header_only(&huge, limits::MAX_NORMAL_MAP_SIDE * 2);
    assert!(std::fs::metadata(&huge).unwrap().len() < 64 << 10);
    let err = shadelab::normal_map::load_png(&huge)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("1..={}", limits::MAX_NORMAL_MAP_SIDE)),
        "{err}"
    );
}

#[test]
fn a_shader_larger_than_the_limit_is_refused_before_it_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("glsl")).unwrap();
    let body = "    x += 1.0;\n".repeat((limits::MAX_SHADER_BYTES / 14 + 1) as usize);
    std::fs::write(
        d.join("glsl/fsBig.txt"),
        format!("#version 150\nout vec4 c;\nvoid main() {{\n    float x = 0.0;\n{body}    c = vec4(x);\n}}\n"),
    )
    .unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl/vsSimple.txt"),
        d.join("glsl/vsBig.txt"),
    )
    .unwrap();
    let out = shadelab(d, &["check"]);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("fsBig.txt") && text.contains("may be at most 1.0 MiB"),
        "{text}"
    );
}

#[test]
fn a_byte_order_mark_does_not_hide_the_first_vertex() {
    let text = "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let loaded = load_obj_text(Path::new("bom.obj"), text, &ModelOptions::default()).unwrap();
    assert_eq!(loaded.mesh.triangle_count(), 1);
    assert_eq!(loaded.mesh.vertices.len(), 3);
}
