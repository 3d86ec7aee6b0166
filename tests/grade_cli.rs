//! `shadelab grade` as a teaching assistant runs it: a class folder in, the
//! JSON document on stdout, JUnit XML and the HTML report out, the exit code
//! saying whether every problem passed. The report is opened in a real browser
//! (headless Chromium from Debian): the overview shows the table coloured by
//! status, a submission page shows the pictures and the histogram.

mod skip;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn glsl(name: &str) -> String {
    std::fs::read_to_string(root_dir().join("glsl").join(name)).unwrap()
}

fn grade(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .arg("grade")
        .args(args)
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// alice solves Simple and Phong_b; bob's Phong_b has a syntax error and his
/// Simple is missing.
fn make_class(class: &Path) {
    let alice = class.join("alice");
    let bob = class.join("bob");
    std::fs::create_dir_all(&alice).unwrap();
    std::fs::create_dir_all(&bob).unwrap();
    for f in [
        "vsSimple.txt",
        "fsSimple.txt",
        "vsPhong_b.txt",
        "fsPhong_b.txt",
    ] {
        std::fs::write(alice.join(f), glsl(f)).unwrap();
    }
    std::fs::write(bob.join("vsPhong_b.txt"), glsl("vsPhong_b.txt")).unwrap();
    std::fs::write(bob.join("fsPhong_b.txt"), broken_phong_b()).unwrap();
}

/// The reference fsPhong_b.txt with a syntax error (a missing `;`).
fn broken_phong_b() -> String {
    let broken = glsl("fsPhong_b.txt").replace(
        "float NL = max(dot(N, L), 0.0);",
        "float NL = max(dot(N, L), 0.0)",
    );
    assert_ne!(
        broken,
        glsl("fsPhong_b.txt"),
        "the reference's line changed"
    );
    broken
}

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser"].iter().find_map(|name| {
        std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|p| p.join(name))
                .find(|p| p.is_file())
        })
    })
}

/// A screenshot of `page` in headless Chromium, as RGB pixels.
fn screenshot(browser: &Path, page: &Path, out: &Path) -> image::RgbImage {
    screenshot_url(browser, &format!("file://{}", page.display()), out)
}

/// A screenshot of `url` in headless Chromium, as RGB pixels.
fn screenshot_url(browser: &Path, url: &str, out: &Path) -> image::RgbImage {
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1200,1400",
        ])
        .arg(format!("--screenshot={}", out.display()))
        .arg(url)
        .env("HOME", out.parent().unwrap())
        .output()
        .unwrap();
    assert!(o.status.success(), "chromium: {}", stderr(&o));
    image::open(out)
        .unwrap_or_else(|e| panic!("{}: {e}", out.display()))
        .to_rgb8()
}

fn pixels_of(img: &image::RgbImage, rgb: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 == rgb).count()
}

#[test]
fn a_class_is_graded_from_the_command_line_and_its_report_reads_in_a_browser() {
    let dir = tempfile::tempdir().unwrap();
    let class = dir.path().join("class");
    make_class(&class);
    let o = grade(
        dir.path(),
        &[
            "class",
            "--problems",
            "Simple,Phong_b",
            "--out",
            "report",
            "--junit",
            "grades.xml",
            "--json",
            "--validation",
        ],
    );
    // bob did not pass everything: exit 1, and the document on stdout.
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let subs = doc["submissions"].as_array().unwrap();
    assert_eq!(subs.len(), 2);
    let status = |s: usize, p: usize| {
        subs[s]["problems"][p]["status"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(subs[0]["name"], "alice");
    assert_eq!((status(0, 0), status(0, 1)), ("pass".into(), "pass".into()));
    assert_eq!(subs[1]["name"], "bob");
    assert_eq!(
        (status(1, 0), status(1, 1)),
        ("missing".into(), "error".into())
    );
    // Simple is handed out complete and earns nothing; Phong_b earns 1.
    assert_eq!(subs[0]["points"], 1.0);
    assert_eq!(doc["summary"]["pass"], 2);

    let junit = std::fs::read_to_string(dir.path().join("grades.xml")).unwrap();
    assert!(junit.contains("<testsuite name=\"alice\""), "{junit}");
    assert!(junit.contains("<testsuite name=\"bob\""), "{junit}");
    assert!(junit.contains("<failure"), "{junit}");

    let report = dir.path().join("report");
    assert!(report.join("index.html").is_file());
    assert!(report.join("alice/Phong_b-histogram.png").is_file());
    // A second run replaces its own report; a folder it did not write is refused.
    let o = grade(
        dir.path(),
        &["class", "--problems", "Simple", "--out", "report"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    std::fs::create_dir_all(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "keep").unwrap();
    let o = grade(
        dir.path(),
        &["class", "--problems", "Simple", "--out", "mine"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mine"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("mine/notes.txt")).unwrap(),
        "keep"
    );
    let o = grade(
        dir.path(),
        &["class", "--problems", "Simple,Phong_b", "--out", "report"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));

    let Some(browser) = chromium() else {
        skip::missing("chromium", "tools/setup installs the chromium package");
        return;
    };
    let overview = screenshot(
        &browser,
        &report.join("index.html"),
        &dir.path().join("index.png"),
    );
    // The table's cells in the report's colours: pass green, error orange,
    // missing grey.
    for (what, rgb) in [
        ("pass", [0xb7, 0xe4, 0xb0]),
        ("error", [0xf7, 0xd2, 0x8c]),
        ("missing", [0xdd, 0xdd, 0xdd]),
    ] {
        assert!(
            pixels_of(&overview, rgb) > 200,
            "no {what} cell in the overview"
        );
    }
    // alice passed both: her page folds them, and the overview's link to
    // a problem opens its fold.
    let html = std::fs::read_to_string(report.join("alice.html")).unwrap();
    assert_eq!(html.matches("<details>").count(), 2, "{html}");
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(index.contains("href=\"alice.html#Phong_b\""), "{index}");
    let folded = screenshot(
        &browser,
        &report.join("alice.html"),
        &dir.path().join("alice-folded.png"),
    );
    assert!(
        pixels_of(&folded, [31, 119, 180]) == 0,
        "a folded pass shows its histogram"
    );
    let page = screenshot_url(
        &browser,
        &format!("file://{}#Phong_b", report.join("alice.html").display()),
        &dir.path().join("alice.png"),
    );
    // The histogram's bars (the first view's colour) and the pictures: the
    // Simple bunny's grey vertex colour, drawn from the PNGs beside the page.
    assert!(
        pixels_of(&page, [31, 119, 180]) > 20,
        "no histogram on the page"
    );
    let grey = page
        .pixels()
        .filter(|p| p.0.iter().all(|c| (190..=215).contains(c)) && p.0[0] == p.0[1])
        .count();
    assert!(grey > 5000, "no pictures on the page ({grey} grey pixels)");
    // Beside each heat map, its legend: the scale's bar, ending in yellow.
    assert!(html.contains("class=\"legend\""), "{html}");
    let yellow = page
        .pixels()
        .filter(|p| p.0[0] > 240 && p.0[1] > 240 && p.0[2] < 30)
        .count();
    assert!(
        yellow > 10,
        "no heat-map legend on the page ({yellow} yellow pixels)"
    );
}

/// Gradescope's layout: the autograder's files in `source/`, the student's
/// upload in `submission/` (here a repository's `glsl/` folder), the results
/// in `results/results.json`, written by the `run_autograder` a course puts
/// in its image.
#[test]
fn run_autograder_grades_a_gradescope_submission_into_results_json() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let upload = root.join("submission/glsl");
    std::fs::create_dir_all(&upload).unwrap();
    // Three of the nine problems handed in: the others are graded missing.
    for name in [
        "vsSimple.txt",
        "fsSimple.txt",
        "vsBlinnPhong.txt",
        "fsBlinnPhong.txt",
        "vsPhong_b.txt",
    ] {
        std::fs::write(upload.join(name), glsl(name)).unwrap();
    }
    std::fs::write(upload.join("fsPhong_b.txt"), broken_phong_b()).unwrap();
    let run = |root: &Path| {
        Command::new("bash")
            .arg(root_dir().join("assets/gradescope/run_autograder"))
            .env("AUTOGRADER_ROOT", root)
            .env("SHADELAB", env!("CARGO_BIN_EXE_shadelab"))
            .env("XDG_CACHE_HOME", root.join("cache"))
            .output()
            .unwrap()
    };
    let o = run(root);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(root.join("results/results.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let tests = json["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 9, "{text}");
    let mut total = 0.0;
    for t in tests {
        for field in ["name", "score", "max_score", "output", "visibility"] {
            assert!(!t[field].is_null(), "{field} missing in {t}");
        }
        let (score, max) = (
            t["score"].as_f64().unwrap(),
            t["max_score"].as_f64().unwrap(),
        );
        total += score;
        let output = t["output"].as_str().unwrap();
        match t["name"].as_str().unwrap() {
            "Phong_b" => {
                assert_eq!((score, t["status"].as_str()), (0.0, Some("failed")), "{t}");
                // The compiler's message, on the student's file and line.
                assert!(output.starts_with("error\n"), "{output}");
                assert!(output.contains("fsPhong_b.txt:"), "{output}");
            }
            "Simple" | "BlinnPhong" => {
                assert_eq!((score, t["status"].as_str()), (max, Some("passed")), "{t}")
            }
            _ => {
                assert_eq!((score, t["status"].as_str()), (0.0, Some("failed")), "{t}");
                assert!(output.starts_with("missing\n"), "{output}");
            }
        }
    }
    assert_eq!(json["score"].as_f64(), Some(total), "{text}");
    assert!(total > 0.0);

    // An upload without shader files is that student's result: score 0,
    // and one test that says where the files were looked for.
    let nothing = root.join("nothing");
    std::fs::create_dir_all(nothing.join("submission/lab3")).unwrap();
    std::fs::write(nothing.join("submission/lab3/notes.txt"), "todo\n").unwrap();
    let o = run(&nothing);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(nothing.join("results/results.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["score"].as_f64(), Some(0.0), "{text}");
    let tests = json["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 1, "{text}");
    assert_eq!(tests[0]["name"], "shader files");
    assert!(
        tests[0]["output"].as_str().unwrap().contains("lab3"),
        "{text}"
    );

    // Two students' folders are not one submission: no results, so that
    // Gradescope reports the autograder's failure rather than a zero.
    let two = root.join("two");
    for student in ["amy", "bob"] {
        let dir = two.join("submission").join(student);
        std::fs::create_dir_all(&dir).unwrap();
        for f in ["vsSimple.txt", "fsSimple.txt"] {
            std::fs::write(dir.join(f), glsl(f)).unwrap();
        }
    }
    let o = run(&two);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--gradescope writes the results of one submission"),
        "{}",
        stderr(&o)
    );
    assert!(!two.join("results/results.json").exists());
}
