//! Running the external tools (glslangValidator, spirv-val) under a time limit.
//!
//! In: a program name, its arguments, optional stdin bytes, a working folder and a
//! time limit. Out: its exit code and captured output, or why there is no verdict:
//! the binary is missing, it was killed by a signal (glslang has segfaulted on legal
//! input), or it ran past the limit. A tool that misbehaves is never a crash of
//! shadelab: the caller turns [`ToolError`] into a "no second opinion" warning.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

#[derive(Debug, thiserror::Error)]
pub enum ToolError {
    #[error("`{program}` was not found on PATH")]
    Missing { program: String },
    #[error("`{program}` could not be started: {source}")]
    Spawn {
        program: String,
        source: std::io::Error,
    },
    #[error("`{program}` crashed ({how})")]
    Crashed { program: String, how: String },
    #[error("`{program}` ran longer than {limit:?} and was stopped")]
    TimedOut { program: String, limit: Duration },
    #[error("`{program}` wrote a malformed reply and was stopped: {problem}")]
    Malformed { program: String, problem: String },
}

impl ToolError {
    /// Why `program` did not start: not installed, or another failure.
    pub fn spawn(program: &str, source: std::io::Error) -> ToolError {
        let program = program.to_string();
        if source.kind() == std::io::ErrorKind::NotFound {
            ToolError::Missing { program }
        } else {
            ToolError::Spawn { program, source }
        }
    }
}

/// What a tool said.
#[derive(Debug, Clone)]
pub struct ToolOutput {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl ToolOutput {
    pub fn success(&self) -> bool {
        self.code == 0
    }

    /// stdout and stderr together, the way a terminal would show them.
    pub fn text(&self) -> String {
        let mut s = self.stdout.clone();
        s.push_str(&self.stderr);
        s
    }
}

/// Runs `program args...` in `cwd`, feeding `stdin`, killing it after `limit`.
pub fn run_tool(
    program: &str,
    args: &[&str],
    cwd: Option<&Path>,
    stdin: Option<&[u8]>,
    limit: Duration,
) -> Result<ToolOutput, ToolError> {
    let mut cmd = Command::new(program);
    cmd.args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(dir) = cwd {
        cmd.current_dir(dir);
    }
    let mut child = cmd
        .spawn()
        .map_err(|source| ToolError::spawn(program, source))?;

    // Pipes are drained on their own threads so a chatty tool cannot block on a
    // full pipe while this thread waits for it to exit.
    let stdin_thread =
        child
            .stdin
            .take()
            .zip(stdin.map(<[u8]>::to_vec))
            .map(|(mut pipe, bytes)| {
                std::thread::spawn(move || {
                    // A tool that exits before reading all input closes the pipe;
                    // its exit status says what went wrong, not this write.
                    let _ = pipe.write_all(&bytes);
                })
            });
    let stdout_thread = child.stdout.take().map(drain);
    let stderr_thread = child.stderr.take().map(drain);

    let started = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if started.elapsed() >= limit => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(ToolError::TimedOut {
                    program: program.to_string(),
                    limit,
                });
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(1)),
            Err(source) => {
                return Err(ToolError::Spawn {
                    program: program.to_string(),
                    source,
                })
            }
        }
    };
    if let Some(t) = stdin_thread {
        let _ = t.join();
    }
    let stdout = stdout_thread
        .and_then(|t| t.join().ok())
        .unwrap_or_default();
    let stderr = stderr_thread
        .and_then(|t| t.join().ok())
        .unwrap_or_default();

    match status.code() {
        Some(code) => Ok(ToolOutput {
            code,
            stdout,
            stderr,
        }),
        None => Err(ToolError::Crashed {
            program: program.to_string(),
            how: describe_signal(&status),
        }),
    }
}

fn drain<R: Read + Send + 'static>(mut pipe: R) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = pipe.read_to_end(&mut buf);
        String::from_utf8_lossy(&buf).into_owned()
    })
}

/// How a process that ended without an exit code ended.
#[cfg(unix)]
pub fn describe_signal(status: &std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match status.signal() {
        Some(11) => "segmentation fault".to_string(),
        Some(6) => "aborted".to_string(),
        Some(sig) => format!("killed by signal {sig}"),
        None => "no exit code".to_string(),
    }
}

#[cfg(not(unix))]
pub fn describe_signal(_status: &std::process::ExitStatus) -> String {
    "no exit code".to_string()
}

/// Where `program` resolves on PATH, with its size and modification time: a cheap
/// stand-in for its version in cache keys (asking the tool costs a process start).
pub fn tool_identity(program: &str) -> Option<String> {
    let path = find_on_path(program)?;
    let meta = std::fs::metadata(&path).ok()?;
    let mtime = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(SystemTime::UNIX_EPOCH).ok())
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    Some(format!("{}:{}:{}", path.display(), meta.len(), mtime))
}

fn find_on_path(program: &str) -> Option<PathBuf> {
    let candidate = Path::new(program);
    if candidate.components().count() > 1 {
        return candidate.is_file().then(|| candidate.to_path_buf());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

/// A fresh, empty folder for one tool run's files, removed when dropped.
pub struct ScratchDir {
    path: PathBuf,
}

impl ScratchDir {
    pub fn new(purpose: &str) -> std::io::Result<ScratchDir> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("shadelab-{purpose}-{}-{n}", std::process::id()));
        // A leftover from a killed earlier process with the same pid is stale.
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path)?;
        Ok(ScratchDir { path })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_program_is_reported_as_missing() {
        let err = run_tool(
            "shadelab-no-such-tool",
            &[],
            None,
            None,
            Duration::from_secs(5),
        )
        .unwrap_err();
        assert!(matches!(err, ToolError::Missing { .. }), "{err}");
    }

    #[test]
    fn output_and_exit_code_are_captured() {
        let out = run_tool(
            "sh",
            &["-c", "cat; echo err >&2; exit 3"],
            None,
            Some(b"hello"),
            Duration::from_secs(5),
        )
        .unwrap();
        assert_eq!(out.code, 3);
        assert_eq!(out.stdout, "hello");
        assert_eq!(out.stderr, "err\n");
    }

    #[test]
    fn a_signal_is_a_crash_and_a_hang_is_stopped() {
        let err = run_tool(
            "sh",
            &["-c", "kill -SEGV $$"],
            None,
            None,
            Duration::from_secs(5),
        )
        .unwrap_err();
        assert!(
            matches!(&err, ToolError::Crashed { how, .. } if how == "segmentation fault"),
            "{err}"
        );
        let started = Instant::now();
        let err = run_tool("sleep", &["10"], None, None, Duration::from_millis(100)).unwrap_err();
        assert!(matches!(err, ToolError::TimedOut { .. }), "{err}");
        assert!(started.elapsed() < Duration::from_secs(5));
    }

    #[test]
    fn scratch_dirs_are_distinct_and_removed() {
        let a = ScratchDir::new("test").unwrap();
        let b = ScratchDir::new("test").unwrap();
        assert_ne!(a.path(), b.path());
        let p = a.path().to_path_buf();
        assert!(p.is_dir());
        drop(a);
        assert!(!p.exists());
    }
}
