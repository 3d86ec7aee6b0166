//! glslang in worker processes (`shadelab glslang-worker`): it says exactly
//! what glslangValidator says on every shader in glsl/ and the broken corpus,
//! compiles byte-identical SPIR-V, is reused across jobs, and a worker that
//! crashes, writes garbage or hangs costs one job, is reaped, and the next job
//! gets a fresh one.

mod skip;

use std::path::{Path, PathBuf};
use std::time::Duration;

use shadelab::compiler::adapt::{adapt_pair, AdaptOptions};
use shadelab::compiler::discover::{discover, CheckUnit};
use shadelab::compiler::glslang::{self, Backend};
use shadelab::compiler::glslang_worker::{job, serve, JobKind, WorkerPool};
use shadelab::compiler::subprocess::ToolError;
use shadelab::compiler::{naga_path, spirv_val, PairSources, Stage};

const SHADELAB: &str = env!("CARGO_BIN_EXE_shadelab");
const LIMIT: Duration = Duration::from_secs(20);

/// Whether both sides of the comparison are here: glslangValidator, and a
/// shadelab built with glslang linked in.
fn worker_built() -> bool {
    serve::AVAILABLE
        || skip::missing(
            "glslang as a library (this shadelab was built without it)",
            "tools/setup installs glslang-dev",
        )
}

fn both_present() -> bool {
    if !serve::AVAILABLE {
        return skip::missing(
            "glslang as a library (this shadelab was built without it)",
            "tools/setup installs glslang-dev",
        );
    }
    let validator = std::process::Command::new(glslang::program())
        .arg("--version")
        .output()
        .is_ok();
    validator || skip::missing("glslangValidator", "tools/setup installs glslang-tools")
}

fn pairs(dir: &str) -> Vec<PairSources> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    discover(&[dir])
        .unwrap()
        .into_iter()
        .filter_map(|u| match u {
            CheckUnit::Pair(p) => Some(p),
            CheckUnit::Single { .. } => None,
        })
        .collect()
}

#[test]
fn the_worker_and_glslang_validator_agree_on_every_pair_and_the_broken_corpus() {
    if !both_present() {
        return;
    }
    let pool = WorkerPool::new(SHADELAB, 2, LIMIT);
    let worker = Backend::Worker(&pool);
    let (mut accepted, mut rejected, mut modules) = (0, 0, 0);
    let all: Vec<PairSources> = pairs("glsl")
        .into_iter()
        .chain(pairs("tests/broken"))
        .collect();
    assert!(all.len() >= 19, "glsl/ and tests/broken/ hold the corpus");
    for pair in &all {
        let v = (Stage::Vertex, pair.vertex.bytes.as_slice());
        let f = (Stage::Fragment, pair.fragment.bytes.as_slice());
        // Each file alone (`glslangValidator FILE`) and both linked (`-l`).
        for stages in [vec![v], vec![f], vec![v, f]] {
            let ours = glslang::check_original_with(worker, &stages).unwrap();
            let theirs = glslang::check_original_with(Backend::Validator, &stages).unwrap();
            assert_eq!(ours.accepted, theirs.accepted, "{}: {stages:?}", pair.name);
            assert_eq!(ours.messages, theirs.messages, "{}", pair.name);
            if theirs.accepted {
                accepted += 1;
            } else {
                rejected += 1;
            }
        }
        // `-V` on the adapted text, where the adapter takes the pair.
        let Ok(adapted) = adapt_pair(&pair.vertex, &pair.fragment, &AdaptOptions::default()) else {
            continue;
        };
        let stages = [
            (Stage::Vertex, adapted.vertex.text.as_str()),
            (Stage::Fragment, adapted.fragment.text.as_str()),
        ];
        let ours = glslang::compile_adapted_with(worker, &stages).unwrap();
        let theirs = glslang::compile_adapted_with(Backend::Validator, &stages).unwrap();
        assert_eq!(ours.messages, theirs.messages, "{}", pair.name);
        assert_eq!(ours.vertex, theirs.vertex, "{}: vertex SPIR-V", pair.name);
        assert_eq!(
            ours.fragment, theirs.fragment,
            "{}: fragment SPIR-V",
            pair.name
        );
        modules += usize::from(theirs.vertex.is_some()) + usize::from(theirs.fragment.is_some());
    }
    // The corpus exercises both verdicts and real SPIR-V, so the equalities
    // above compare something.
    assert!(
        accepted >= 40 && rejected >= 8,
        "{accepted} accepted, {rejected} rejected"
    );
    assert!(modules >= 18, "{modules} SPIR-V modules compared");
    assert!(
        pool.started() <= 2,
        "{} workers for all jobs",
        pool.started()
    );
}

#[test]
fn a_vulkan_compile_error_reads_the_same_from_both() {
    if !both_present() {
        return;
    }
    let pool = WorkerPool::new(SHADELAB, 1, LIMIT);
    let vs = "#version 450\nlayout(location = 0) in vec3 position;\nlayout(location = 0) out vec3 c;\nvoid main() { gl_Position = vec4(position, 1.0); c = position; }\n";
    let fs_bad = "#version 450\nlayout(location = 0) in vec3 c;\nlayout(location = 0) out vec4 o;\nvoid main() { o = vec4(c, 1.0) + missing; }\n";
    let fs_link = "#version 450\nlayout(location = 0) in vec2 c;\nlayout(location = 0) out vec4 o;\nvoid main() { o = vec4(c, 0.0, 1.0); }\n";
    for fs in [fs_bad, fs_link] {
        let stages = [(Stage::Vertex, vs), (Stage::Fragment, fs)];
        let ours = glslang::compile_adapted_with(Backend::Worker(&pool), &stages).unwrap();
        let theirs = glslang::compile_adapted_with(Backend::Validator, &stages).unwrap();
        assert_eq!(ours.messages, theirs.messages);
        assert_eq!(
            (ours.vertex.is_some(), ours.fragment.is_some()),
            (theirs.vertex.is_some(), theirs.fragment.is_some())
        );
    }
    let stages = [(Stage::Vertex, vs), (Stage::Fragment, fs_bad)];
    let ours = glslang::compile_adapted_with(Backend::Worker(&pool), &stages).unwrap();
    let err = ours
        .messages
        .iter()
        .find(|m| m.stage == Some(Stage::Fragment))
        .expect("the undeclared name is reported on the fragment stage");
    assert_eq!(err.line, Some(4));
    assert_eq!(err.token.as_deref(), Some("missing"));
    assert!(ours.fragment.is_none());
}

#[test]
fn the_worker_validates_spirv_as_spirv_val_does() {
    if !worker_built() {
        return;
    }
    if spirv_val::validate_with(Backend::Validator, &[]).is_err() {
        skip::missing("spirv-val", "tools/setup installs spirv-tools");
        return;
    }
    let pool = WorkerPool::new(SHADELAB, 2, LIMIT);
    let mut modules: Vec<Vec<u32>> = Vec::new();
    for pair in pairs("glsl") {
        let adapted = adapt_pair(&pair.vertex, &pair.fragment, &AdaptOptions::default()).unwrap();
        for (stage, text) in [
            (Stage::Vertex, &adapted.vertex.text),
            (Stage::Fragment, &adapted.fragment.text),
        ] {
            if let Ok(words) = naga_path::compile_stage(text, stage) {
                modules.push(words);
            }
            let glslang =
                glslang::compile_adapted_with(Backend::Worker(&pool), &[(stage, text)]).unwrap();
            modules.extend(glslang.vertex.into_iter().chain(glslang.fragment));
        }
    }
    let valid = modules.len();
    assert!(valid >= 36, "{valid} modules from naga and glslang");
    // Broken copies, each invalid in a different way: not SPIR-V at all, a
    // version Vulkan 1.0 does not take, a module cut short.
    let base = modules[0].clone();
    let mut magic = base.clone();
    magic[0] = 0xdead_beef;
    let mut version = base.clone();
    version[1] = 0x0001_0600;
    let cut = base[..base.len() - 2].to_vec();
    modules.extend([magic, version, cut, Vec::new()]);
    for (i, words) in modules.iter().enumerate() {
        let ours = spirv_val::validate_with(Backend::Worker(&pool), words).unwrap();
        let theirs = spirv_val::validate_with(Backend::Validator, words).unwrap();
        assert_eq!(ours, theirs, "module {i}");
        assert_eq!(ours.is_ok(), i < valid, "module {i}: {ours:?}");
    }
}

#[test]
fn one_worker_serves_every_job_in_turn() {
    if !worker_built() {
        return;
    }
    let pool = WorkerPool::new(SHADELAB, 2, LIMIT);
    let fs = b"#version 150\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n";
    for _ in 0..5 {
        let out = pool
            .run(&job(JobKind::Desktop, &[(Stage::Fragment, fs)]))
            .unwrap();
        assert_eq!(out.code, 0, "{}", out.log);
    }
    // Jobs one after another never need a second worker.
    assert_eq!(pool.started(), 1);
    assert_eq!(pool.live(), 1);
    // Jobs at the same time from four threads use at most two.
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..3 {
                    let out = pool
                        .run(&job(JobKind::Desktop, &[(Stage::Fragment, fs)]))
                        .unwrap();
                    assert_eq!(out.code, 0);
                }
            });
        }
    });
    assert!(pool.started() <= 2, "{}", pool.started());
}

/// An executable shell script in `dir`.
fn script(dir: &Path, name: &str, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let path = dir.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

/// Whether the process is gone: not running and not a zombie waiting to be
/// reaped (a zombie keeps its /proc entry).
fn reaped(pid_file: &Path) -> bool {
    let pid = std::fs::read_to_string(pid_file).unwrap();
    !Path::new("/proc").join(pid.trim()).exists()
}

const FRAGMENT: &[u8] = b"#version 150\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n";

#[test]
fn a_worker_that_crashes_mid_job_fails_that_job_and_the_next_gets_a_fresh_one() {
    if !worker_built() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let marker = dir.path().join("crashed");
    // The first worker reads part of its request and dies of a segfault; any
    // later one is the real worker.
    let worker = script(
        dir.path(),
        "worker",
        &format!(
            "if mkdir '{}' 2>/dev/null; then echo $$ > '{}/pid'; head -c 5 >/dev/null; kill -SEGV $$; fi\nexec '{SHADELAB}' \"$@\"",
            marker.display(),
            dir.path().display()
        ),
    );
    let pool = WorkerPool::new(&worker, 1, LIMIT);
    let first = pool.run(&job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]));
    match first {
        Err(ToolError::Crashed { how, .. }) => assert_eq!(how, "segmentation fault"),
        other => panic!("expected a crash, got {other:?}"),
    }
    assert!(
        reaped(&dir.path().join("pid")),
        "the crashed worker is reaped"
    );
    assert_eq!(pool.live(), 0);
    let second = pool
        .run(&job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]))
        .unwrap();
    assert_eq!(second.code, 0, "{}", second.log);
    assert_eq!(pool.started(), 2);
}

#[test]
fn a_worker_that_writes_garbage_is_stopped_and_reaped() {
    let dir = tempfile::tempdir().unwrap();
    let worker = script(
        dir.path(),
        "worker",
        &format!(
            "echo $$ > '{}/pid'\necho 'this is not a reply'\nexec cat >/dev/null",
            dir.path().display()
        ),
    );
    let pool = WorkerPool::new(&worker, 1, LIMIT);
    let err = pool
        .run(&job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]))
        .unwrap_err();
    assert!(matches!(err, ToolError::Malformed { .. }), "{err}");
    assert!(err.to_string().contains("malformed reply"), "{err}");
    assert!(reaped(&dir.path().join("pid")));
    assert_eq!(pool.live(), 0);
}

#[test]
fn a_worker_that_hangs_is_stopped_at_the_time_limit_and_reaped() {
    let dir = tempfile::tempdir().unwrap();
    let worker = script(
        dir.path(),
        "worker",
        &format!("echo $$ > '{}/pid'\nexec sleep 600", dir.path().display()),
    );
    let pool = WorkerPool::new(&worker, 1, Duration::from_millis(300));
    let err = pool
        .run(&job(JobKind::Vulkan, &[(Stage::Fragment, FRAGMENT)]))
        .unwrap_err();
    assert!(matches!(err, ToolError::TimedOut { .. }), "{err}");
    assert!(reaped(&dir.path().join("pid")));
    assert_eq!(pool.live(), 0);
}

#[test]
fn a_worker_that_exits_says_why_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let worker = script(
        dir.path(),
        "worker",
        "echo 'error: this shadelab cannot serve glslang jobs' >&2\nexit 3",
    );
    let pool = WorkerPool::new(&worker, 1, LIMIT);
    let err = pool
        .run(&job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]))
        .unwrap_err();
    let text = err.to_string();
    assert!(text.contains("exited with status 3"), "{text}");
    assert!(text.contains("cannot serve glslang jobs"), "{text}");
    assert_eq!(pool.live(), 0);
}

#[test]
fn a_missing_worker_program_is_reported_as_missing() {
    let pool = WorkerPool::new("/nonexistent/shadelab", 1, LIMIT);
    let err = pool
        .run(&job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]))
        .unwrap_err();
    assert!(matches!(err, ToolError::Missing { .. }), "{err}");
    assert_eq!(pool.live(), 0);
}

/// Waits until the process has exited (it may stay a zombie until its parent
/// reaps it), for a test that needs it gone before going on.
fn wait_for_exit(pid: &str) {
    let stat = Path::new("/proc").join(pid.trim()).join("stat");
    for _ in 0..2000 {
        match std::fs::read_to_string(&stat) {
            // The state follows the parenthesised command name.
            Ok(s)
                if !s
                    .rsplit(')')
                    .next()
                    .unwrap_or("")
                    .trim_start()
                    .starts_with('Z') =>
            {
                std::thread::sleep(Duration::from_millis(10))
            }
            _ => return,
        }
    }
    panic!("process {pid} did not exit");
}

#[test]
fn a_worker_that_exits_when_idle_is_replaced_not_handed_a_job() {
    if !worker_built() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let request = job(JobKind::Desktop, &[(Stage::Fragment, FRAGMENT)]);
    let frame_len = shadelab::compiler::glslang_worker::protocol::encode_job(&request)
        .unwrap()
        .len();
    // Passes exactly one request on to a real worker, which answers it and
    // exits when its input ends.
    let worker = script(
        dir.path(),
        "worker",
        &format!(
            "echo $$ >> '{}/pids'\nhead -c {frame_len} | '{SHADELAB}' \"$@\"",
            dir.path().display()
        ),
    );
    let pool = WorkerPool::new(&worker, 1, LIMIT);
    assert_eq!(pool.run(&request).unwrap().code, 0);
    let first = std::fs::read_to_string(dir.path().join("pids")).unwrap();
    wait_for_exit(&first);
    // The idle worker is gone; the next job starts a fresh one.
    assert_eq!(pool.run(&request).unwrap().code, 0);
    assert_eq!(pool.started(), 2);
    assert!(
        !Path::new("/proc").join(first.trim()).exists(),
        "the exited worker was reaped"
    );
}
