//! A fixed sample of piglit's own execution tests (tests/piglit-sample.txt,
//! paths under piglit's install folder) through `shadelab shader-test`: fails
//! when fewer pass than the count that file's header records, so a change
//! that breaks files nobody here wrote is a failing test.
//!
//! piglit comes with `tools/setup --conformance`, which `.ci/run` runs.
//! Without it this test prints `SKIPPED:` and why; under CI (`CI=true`) a
//! missing piglit is a failure, like every other missing tool (`skip`).

mod skip;

use std::path::Path;
use std::process::Command;

const PIGLIT: &str = "/usr/lib/x86_64-linux-gnu/piglit";

/// The sample's paths and the pass count its header records
/// (`# at least N pass`).
fn sample() -> (Vec<String>, usize) {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/piglit-sample.txt"),
    )
    .expect("tests/piglit-sample.txt is in the repository");
    let at_least = text
        .lines()
        .find_map(|l| {
            l.strip_prefix("# at least ")?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .expect("the sample's header says `# at least N pass`");
    let files = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| format!("{PIGLIT}/{}", l.trim()))
        .collect();
    (files, at_least)
}

#[test]
fn the_piglit_sample_passes_at_least_the_recorded_count() {
    if !Path::new(PIGLIT).join("tests/spec").is_dir()
        && !skip::missing(
            &format!("piglit ({PIGLIT})"),
            "tools/setup --conformance installs it",
        )
    {
        return;
    }
    let (files, at_least) = sample();
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("shader-test")
        .arg("--json")
        .args(&files)
        .env(
            "SHADELAB_CACHE_DIR",
            std::env::temp_dir().join("shadelab-piglit-sample-cache"),
        )
        .output()
        .expect("shadelab runs");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("no JSON ({e}): {}", String::from_utf8_lossy(&out.stderr)));
    let results = doc["results"].as_array().expect("results");
    assert_eq!(results.len(), files.len(), "one result per file");
    let passed = doc["summary"]["pass"].as_u64().unwrap() as usize;
    let not_passed: Vec<String> = results
        .iter()
        .filter(|r| r["result"] != "pass")
        .map(|r| {
            let first = r["message"]
                .as_str()
                .unwrap_or("")
                .lines()
                .next()
                .unwrap_or("");
            format!("{} {}: {first}", r["result"], r["file"])
        })
        .collect();
    eprintln!(
        "piglit sample: {passed} of {} pass (at least {at_least} expected)",
        files.len()
    );
    assert!(
        passed >= at_least,
        "{passed} of {} piglit files pass, fewer than the {at_least} recorded; not passing:\n{}",
        files.len(),
        not_passed.join("\n")
    );
}
