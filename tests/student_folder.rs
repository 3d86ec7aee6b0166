//! `shadelab init` and what a students' repository runs: the starting folder
//! written into an empty folder and into one with files (nothing replaced), the
//! starting pairs checked and drawn, and the steps of the CI workflow template
//! run in a fresh folder that holds only what `init` wrote.
//!
//! The binary is the one cargo built (`CARGO_BIN_EXE_shadelab`), run from
//! folders outside shadelab's tree: what `cargo install --path .` puts on a
//! PATH is the same program, and it sees only the folder it runs in.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use yaml_rust2::YamlLoader;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn shadelab(dir: &Path, cache: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .args(args)
        .env("XDG_CACHE_HOME", cache)
        .env_remove("SHADELAB_CACHE_DIR")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("shadelab runs")
}

fn text(out: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// A temporary folder, a fresh cache folder, and `init` run into `student/` in
/// the first.
fn initialised() -> (tempfile::TempDir, tempfile::TempDir, PathBuf) {
    let work = tempfile::tempdir().unwrap();
    let cache = tempfile::tempdir().unwrap();
    let out = shadelab(work.path(), cache.path(), &["init", "student"]);
    assert!(out.status.success(), "{}", text(&out));
    let dir = work.path().join("student");
    (work, cache, dir)
}

#[test]
fn init_writes_the_starting_folder_into_an_empty_one() {
    let (_work, cache, dir) = initialised();
    let files = snapshot(&dir);
    let names: Vec<String> = files
        .keys()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let expected: Vec<String> = shadelab::init::files()
        .into_iter()
        .map(|(p, _)| p)
        .collect();
    assert_eq!(names, expected);
    for (inside, body) in shadelab::init::files() {
        assert_eq!(files[Path::new(&inside)], body.as_bytes(), "{inside}");
    }
    // The given simple pair is the repository's; the others are starting
    // pairs, not the solutions.
    assert_eq!(
        files[Path::new("glsl/vsSimple.txt")],
        std::fs::read(root().join("glsl/vsSimple.txt")).unwrap()
    );
    for (path, body) in &files {
        let name = path.to_string_lossy();
        if !name.starts_with("glsl/") || name.contains("Simple") {
            continue;
        }
        assert_ne!(
            *body,
            std::fs::read(root().join(path)).unwrap(),
            "{name} is the solution"
        );
        let code: String = String::from_utf8_lossy(body)
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect();
        for solution in ["dot(", "reflect(", "pow(", "exp(", "cross(", "texture("] {
            assert!(!code.contains(solution), "{name} computes {solution}...)");
        }
    }

    // Every pair checks clean, and every scene draws with the starting pairs
    // (each declares the parameters its scene sets), with validation on.
    let out = shadelab(&dir, cache.path(), &["check"]);
    let report = text(&out);
    assert!(out.status.success(), "{report}");
    assert!(report.contains("0 errors, 0 warnings"), "{report}");
    for problem in shadelab::bundled::pair_names() {
        assert!(
            report.contains(&format!("{problem}: ok")),
            "{problem}: {report}"
        );
    }
    let out = shadelab(
        &dir,
        cache.path(),
        &[
            "render",
            "--all",
            "--size",
            "32x32",
            "--validation",
            "--out",
            "renders",
        ],
    );
    let report = text(&out);
    assert!(out.status.success(), "{report}");
    assert!(!report.contains("built-in reference"), "{report}");
    assert_eq!(
        std::fs::read_dir(dir.join("renders")).unwrap().count(),
        shadelab::bundled::SCENES.len(),
        "{report}"
    );
}

#[test]
fn init_keeps_every_file_that_is_there() {
    let work = tempfile::tempdir().unwrap();
    let cache = tempfile::tempdir().unwrap();
    let dir = work.path();
    std::fs::create_dir_all(dir.join("glsl")).unwrap();
    std::fs::write(dir.join("glsl/fsPhong_b.txt"), b"my own work\n").unwrap();
    std::fs::write(dir.join(".gitignore"), b"target/\n").unwrap();
    std::fs::write(dir.join("notes.md"), b"mine\n").unwrap();
    let before = snapshot(dir);

    let out = shadelab(dir, cache.path(), &["init", "."]);
    let report = text(&out);
    assert!(out.status.success(), "{report}");
    assert!(report.contains("kept  ./glsl/fsPhong_b.txt"), "{report}");
    assert!(report.contains("kept  ./.gitignore"), "{report}");
    let after = snapshot(dir);
    for (path, bytes) in &before {
        assert_eq!(&after[path], bytes, "{} changed", path.display());
    }
    let total = shadelab::init::files().len();
    assert_eq!(after.len(), before.len() + total - 2, "{report}");
    assert!(
        report.contains(&format!("{} files written, 2 kept", total - 2)),
        "{report}"
    );

    // A second run writes nothing.
    let out = shadelab(dir, cache.path(), &["init"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        text(&out).contains(&format!("0 files written, {total} kept")),
        "{}",
        text(&out)
    );
    assert_eq!(snapshot(dir), after);

    // A file where the folder should be is a usage error, and is left alone.
    let out = shadelab(dir, cache.path(), &["init", "notes.md"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("error: notes.md: is a file"),
        "{}",
        text(&out)
    );
    assert_eq!(snapshot(dir), after);
}

/// The CI template's steps, as (name, run) for the ones with a `run`, and the
/// actions it uses.
fn template_steps() -> (Vec<(String, String)>, Vec<String>) {
    let file = root().join("assets/student/.github/workflows/shadelab.yml");
    let docs = YamlLoader::load_from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let job = &docs[0]["jobs"]["shaders"];
    assert_eq!(job["runs-on"].as_str(), Some("ubuntu-24.04"));
    assert_eq!(job["container"].as_str(), Some("debian:bookworm"));
    let mut runs = Vec::new();
    let mut uses = Vec::new();
    for step in job["steps"].as_vec().unwrap() {
        if let Some(action) = step["uses"].as_str() {
            uses.push(action.to_string());
        }
        if let Some(run) = step["run"].as_str() {
            let name = step["name"].as_str().unwrap_or(run).to_string();
            runs.push((name, run.to_string()));
        }
    }
    (runs, uses)
}

#[test]
fn the_ci_templates_steps_pass_in_a_folder_with_only_the_init_result() {
    let (_work, cache, dir) = initialised();
    let (runs, uses) = template_steps();
    assert!(
        uses.iter()
            .any(|u| u.starts_with("mikepenz/action-junit-report")),
        "{uses:?}"
    );
    // The build is cached right after the install, whatever the grade.
    let cache_steps: Vec<&String> = uses
        .iter()
        .filter(|u| u.starts_with("actions/cache"))
        .collect();
    assert_eq!(
        cache_steps,
        ["actions/cache/restore@v4", "actions/cache/save@v4"],
        "{uses:?}"
    );

    // The package line is the one the binary prints.
    let out = shadelab(&dir, cache.path(), &["setup", "--print-apt"]);
    assert!(out.status.success(), "{}", text(&out));
    let apt = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(
        runs.iter().any(|(_, run)| run.trim() == apt),
        "no step runs `{apt}`: {runs:?}"
    );

    // Steps that cannot run here: apt-get (network, root) and building
    // shadelab from its repository (the binary under test stands in for it,
    // on PATH).
    let not_run = |run: &str| run.contains("apt-get") || run.contains("cargo install");
    let skipped: Vec<&str> = runs
        .iter()
        .filter(|(_, r)| not_run(r))
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(
        skipped,
        [
            "Tools to fetch and build shadelab",
            "Debian packages shadelab needs",
            "Install shadelab",
        ],
        "a new step must run here or be named in this list"
    );
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_shadelab")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for (name, run) in runs.iter().filter(|(_, r)| !not_run(r)) {
        let out = Command::new("bash")
            .args(["-e", "-c", run])
            .current_dir(&dir)
            .env("PATH", &path)
            .env("XDG_CACHE_HOME", cache.path())
            .env("CI", "true")
            .env_remove("DISPLAY")
            .output()
            .unwrap();
        if run.contains("shadelab grade") {
            // The starting pairs solve nothing: grading fails the step, and
            // the report the next steps publish is written all the same.
            assert_eq!(out.status.code(), Some(1), "step `{name}`: {}", text(&out));
            let report = std::fs::read_to_string(dir.join("shadelab-report.xml"))
                .expect("the JUnit report is written");
            assert_eq!(report.matches("<testcase").count(), 9, "{report}");
        } else {
            assert!(out.status.success(), "step `{name}`: {}", text(&out));
        }
        ran += 1;
    }
    assert_eq!(ran, 2, "{runs:?}");
}

#[test]
fn the_ci_template_saves_its_cache_after_the_install_and_grades_after_a_compile_error() {
    let file = root().join("assets/student/.github/workflows/shadelab.yml");
    let docs = YamlLoader::load_from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    assert_eq!(docs[0]["permissions"]["contents"].as_str(), Some("read"));
    assert_eq!(docs[0]["permissions"]["checks"].as_str(), Some("write"));
    let steps = docs[0]["jobs"]["shaders"]["steps"].as_vec().unwrap();
    let named = |name: &str| {
        steps
            .iter()
            .position(|s| s["name"].as_str().is_some_and(|n| n.starts_with(name)))
            .unwrap_or_else(|| panic!("no step `{name}`"))
    };
    let install = named("Install shadelab");
    let save = &steps[install + 1];
    assert_eq!(save["uses"].as_str(), Some("actions/cache/save@v4"));
    assert!(save["if"].as_str().unwrap().contains("always()"));
    let grade = &steps[named("Grade each pair")];
    assert!(grade["if"].as_str().unwrap().contains("always()"));
}

#[test]
fn the_pre_commit_configuration_runs_the_hook_shadelab_offers() {
    let load = |path: &str| {
        YamlLoader::load_from_str(&std::fs::read_to_string(root().join(path)).unwrap()).unwrap()
    };
    let offered = &load(".pre-commit-hooks.yaml")[0][0];
    let student = &load("assets/student/.pre-commit-config.yaml")[0]["repos"][0]["hooks"][0];
    for key in ["id", "entry", "files"] {
        assert_eq!(student[key], offered[key], "{key}");
        assert!(!student[key].is_badvalue(), "{key}");
    }
    assert_eq!(student["language"].as_str(), Some("system"));
}

#[test]
fn the_grading_docs_show_the_template_as_it_is() {
    let docs = std::fs::read_to_string(root().join("docs/grading.md")).unwrap();
    let template =
        std::fs::read_to_string(root().join("assets/student/.github/workflows/shadelab.yml"))
            .unwrap();
    assert!(docs.contains("## CI in a students' repository"));
    assert!(
        docs.contains(&format!("```yaml\n{template}```")),
        "docs/grading.md's copy of the template differs"
    );
}

#[test]
fn tools_setup_installs_every_package_of_the_list() {
    // A dpkg-query that says every package is installed: tools/setup then
    // counts the packages it read, and installs nothing.
    let fake = tempfile::tempdir().unwrap();
    let query = fake.path().join("dpkg-query");
    std::fs::write(&query, "#!/bin/sh\nprintf 'install ok installed'\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&query, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        fake.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let all = shadelab::packages::all();
    let default = all
        .iter()
        .filter(|p| p.used_for != shadelab::packages::Use::Conformance)
        .count();
    assert!(default < all.len(), "piglit is only for --conformance");
    for (args, n) in [(&[][..], default), (&["--conformance"][..], all.len())] {
        let out = Command::new("bash")
            .arg(root().join("tools/setup"))
            .args(args)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            text(&out).contains(&format!("all {n} packages already installed")),
            "{args:?}: {}",
            text(&out)
        );
    }
}

#[test]
fn shadelab_setup_lists_the_viewers_libraries_and_fails_when_one_is_missing() {
    use std::os::unix::fs::PermissionsExt;
    // A dpkg-query that has every package but libxi6 (a viewer library).
    let fake = tempfile::tempdir().unwrap();
    let query = fake.path().join("dpkg-query");
    std::fs::write(
        &query,
        "#!/bin/sh\nfor a; do last=$a; done\n[ \"$last\" = libxi6 ] || printf 'install ok installed'\n",
    )
    .unwrap();
    std::fs::set_permissions(&query, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        fake.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let run = |path: &str| {
        Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .arg("setup")
            .env("PATH", path)
            .output()
            .unwrap()
    };
    let out = run(&path);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        stdout.contains("libxi6") && stdout.contains("viewer"),
        "{stdout}"
    );
    assert!(
        stdout.contains("apt-get update && apt-get install -y --no-install-recommends libxi6\n"),
        "{stdout}"
    );
    // With every package there: exit 0.
    std::fs::write(&query, "#!/bin/sh\nprintf 'install ok installed'\n").unwrap();
    let out = run(&path);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}
