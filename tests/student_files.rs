//! `shadelab check` on the files students hand in, as they come: from a
//! Windows editor (a byte-order mark, CRLF, `VsX.TXT`), half a pair, not text
//! at all, a non-ASCII letter, an expression deep enough to overflow a
//! compiler's stack; and generic GLSL files that stand alone.

mod skip;

use std::path::Path;
use std::process::Command;

fn check(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .arg("check")
        .arg("--no-cache")
        .args(args)
        .output()
        .expect("shadelab runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("RUST_BACKTRACE"), "{stderr}");
    (
        out.status.code().expect("exited, not killed by a signal"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

fn glsl(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("glsl")
            .join(name),
    )
    .unwrap()
}

fn glslang_present() -> bool {
    Command::new("glslangValidator")
        .arg("--version")
        .output()
        .is_ok()
        || skip::missing("glslangValidator", "tools/setup installs glslang-tools")
}

#[test]
fn a_windows_hand_in_with_bom_crlf_and_odd_case_checks_clean() {
    if !glslang_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let windows = |bytes: Vec<u8>| {
        let text = String::from_utf8(bytes).unwrap().replace('\n', "\r\n");
        [b"\xEF\xBB\xBF".as_slice(), text.as_bytes()].concat()
    };
    std::fs::write(
        dir.path().join("VsPhong_b.TXT"),
        windows(glsl("vsPhong_b.txt")),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("fsphong_b.txt"),
        windows(glsl("fsPhong_b.txt")),
    )
    .unwrap();
    let (code, stdout, stderr) = check(dir.path(), &["."]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("Phong_b: ok"), "{stdout}");
    assert!(
        stdout.contains("checked 1 shader: 0 errors"),
        "one pair, not two lone files: {stdout}"
    );
}

#[test]
fn half_a_pair_is_reported_by_check() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("vsToon.txt"), glsl("vsToon.txt")).unwrap();
    let (code, stdout, _) = check(dir.path(), &["."]);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stdout.contains("its partner ./fsToon.txt does not exist"),
        "{stdout}"
    );
    assert!(stdout.contains("Toon: FAILED"), "{stdout}");
}

#[test]
fn a_file_that_is_not_text_or_not_ascii_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let png = [
        0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 0xff, 0xfe,
    ];
    std::fs::write(dir.path().join("fsPic.txt"), png).unwrap();
    std::fs::write(dir.path().join("vsPic.txt"), glsl("vsSimple.txt")).unwrap();
    let (code, stdout, _) = check(dir.path(), &["vsPic.txt"]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("the file is not UTF-8 text"), "{stdout}");
    assert!(
        !stdout.contains("unexpected token"),
        "glslang's garbage is not shown: {stdout}"
    );

    let fs = String::from_utf8(glsl("fsSimple.txt"))
        .unwrap()
        .replace("void main", "float größe = 1.0;\nvoid main");
    std::fs::write(dir.path().join("fsPic.txt"), fs).unwrap();
    let (code, stdout, _) = check(dir.path(), &["vsPic.txt"]);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stdout.contains("`ö` is not a character GLSL allows"),
        "{stdout}"
    );
    assert!(!stdout.contains("'�'"), "{stdout}");
}

#[test]
fn a_deep_expression_is_an_error_and_the_other_pairs_are_still_checked() {
    if !glslang_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for name in ["vsSimple.txt", "fsSimple.txt", "vsToon.txt"] {
        std::fs::write(dir.path().join(name), glsl(name)).unwrap();
    }
    let deep = format!("float x = 1.0{};\n", " + 0.0".repeat(10_000));
    let fs = String::from_utf8(glsl("fsToon.txt")).unwrap().replacen(
        "void main",
        &format!("{deep}void main"),
        1,
    );
    std::fs::write(dir.path().join("fsToon.txt"), fs).unwrap();
    let (code, stdout, stderr) = check(dir.path(), &["."]);
    assert_eq!(code, 1, "no abort (134), a failed check: {stdout}{stderr}");
    assert!(stdout.contains("too deep to compile safely"), "{stdout}");
    assert!(stdout.contains("Simple: ok"), "{stdout}");
    assert!(stdout.contains("Toon: FAILED"), "{stdout}");
}

#[test]
fn generic_files_stand_alone_unless_both_are_named() {
    if !glslang_present() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Each file is fine alone; as a pair they do not link (the fragment
    // stage reads a varying the vertex stage does not write).
    std::fs::write(
        dir.path().join("t.vert"),
        "#version 120\nvoid main() { gl_Position = ftransform(); }\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("t.frag"),
        "#version 150\nin vec3 v;\nout vec4 c;\nvoid main() { c = vec4(v, 1.0); }\n",
    )
    .unwrap();
    let (code, stdout, _) = check(dir.path(), &["--free-interface", "t.frag"]);
    assert_eq!(code, 0, "{stdout}");
    let (code, stdout, _) = check(dir.path(), &["--free-interface", "."]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("checked 2 shaders"), "{stdout}");
    let (code, stdout, _) = check(dir.path(), &["--free-interface", "t.vert", "t.frag"]);
    assert_eq!(code, 1, "named together they are a pair: {stdout}");
    assert!(stdout.contains("`v`"), "{stdout}");
}
