//! `shadelab compare`: the exit codes (0 within tolerance, 1 outside, 2 unreadable or
//! mismatched), the messages and the JSON record, through the real binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn shadelab(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("compare")
        .args(args)
        .output()
        .unwrap()
}

fn png(dir: &Path, name: &str, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> PathBuf {
    let path = dir.join(name);
    let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(f(x, y)));
    img.save(&path).unwrap();
    path
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

#[test]
fn exit_codes_follow_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", 16, 16, |_, _| [100, 100, 100, 255]);
    let near = png(dir.path(), "near.png", 16, 16, |_, _| [101, 100, 100, 255]);
    // 4 of 256 pixels (1.5625%) far off.
    let spots = png(dir.path(), "spots.png", 16, 16, |x, y| {
        if x < 2 && y < 2 {
            [200, 100, 100, 255]
        } else {
            [100, 100, 100, 255]
        }
    });

    let o = shadelab(&[a.as_os_str(), near.as_os_str()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("within tolerance"));

    let o = shadelab(&[a.as_os_str(), spots.as_os_str()]);
    assert_eq!(o.status.code(), Some(1));
    let out = text(&o.stdout);
    assert!(
        out.contains("outside tolerance") && out.contains("4 of 256 pixels"),
        "{out}"
    );

    let o = shadelab(&[
        a.as_os_str(),
        spots.as_os_str(),
        "--max-fraction".as_ref(),
        "0.02".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(0));

    let o = shadelab(&[
        a.as_os_str(),
        near.as_os_str(),
        "--tolerance".as_ref(),
        "0".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn the_diff_image_and_json_record_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", 8, 8, |_, _| [0, 0, 0, 255]);
    let b = png(dir.path(), "b.png", 8, 8, |x, _| {
        [if x == 7 { 255 } else { 0 }, 0, 0, 255]
    });
    let diff = dir.path().join("diff.png");
    let o = shadelab(&[
        a.as_os_str(),
        b.as_os_str(),
        "--diff".as_ref(),
        diff.as_os_str(),
        "--json".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let record: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &record["comparison"];
    assert_eq!(c["pixels_over"], 8);
    assert_eq!(c["within"], false);
    assert_eq!(c["max_abs"][0], 1.0);
    assert_eq!(record["diff"], diff.to_str().unwrap());
    let d = image::open(&diff).unwrap().to_rgba8();
    assert_eq!(d.dimensions(), (8, 8));
    // The differing column is marked, the rest is not.
    assert!(d.get_pixel(7, 3)[0] > 200);
    assert!(d.get_pixel(0, 3)[0] < 80);
}

#[test]
fn unreadable_or_mismatched_images_exit_2_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let a = png(dir.path(), "a.png", 8, 8, |_, _| [0, 0, 0, 255]);
    let wide = png(dir.path(), "wide.png", 9, 8, |_, _| [0, 0, 0, 255]);
    let junk = dir.path().join("junk.png");
    std::fs::write(&junk, "not an image").unwrap();
    let missing = dir.path().join("missing.png");

    let o = shadelab(&[a.as_os_str(), wide.as_os_str()]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("8x8") && err.contains("9x8") && err.contains("wide.png"),
        "{err}"
    );

    for bad in [&junk, &missing] {
        let o = shadelab(&[a.as_os_str(), bad.as_os_str()]);
        assert_eq!(o.status.code(), Some(2));
        let err = text(&o.stderr);
        assert!(
            err.contains(bad.file_name().unwrap().to_str().unwrap()),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }

    let o = shadelab(&[
        a.as_os_str(),
        a.as_os_str(),
        "--tolerance".as_ref(),
        "3".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("outside 0..=1"));
}
