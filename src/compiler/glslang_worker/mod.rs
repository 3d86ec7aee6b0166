//! glslang in persistent worker processes: a small pool on the driver side,
//! `shadelab glslang-worker` on the other.
//!
//! In: a job (the original stages to check as desktop GLSL, the adapted stages
//! to compile for Vulkan, or a SPIR-V module to validate). Out: what
//! glslangValidator (spirv-val) would have printed for the same command line,
//! its exit code and the SPIR-V words. Refuses nothing itself: a worker that
//! cannot be started, dies, writes a malformed reply or runs past the time
//! limit is killed, reaped and dropped, and that one job is a [`ToolError`]
//! (the driver's "no second opinion"); the next job gets a fresh worker.
//!
//! Why: a glslangValidator run spends nearly all of its time building glslang's
//! built-in symbol tables (about 50 ms for desktop GLSL 1.50, 130 ms for Vulkan
//! GLSL 450 on a 2-core machine); the compile itself takes a millisecond or
//! two. glslang keeps those tables for the life of a process, so a worker that
//! lives across jobs builds them once. Why a process and not a thread: glslang
//! has segfaulted on legal GLSL 1.50, and a crash must not take down the
//! process that reports to the user.
//!
//! The pool holds at most two workers (one per core, no more than the
//! machine's parallelism), started lazily, reused across pairs and across calls
//! in one process (`check`, `render --all`, the viewer's reloads). A job goes
//! to an idle worker that has done its kind of job before (its tables are
//! built), else to a fresh one. Workers end when their stdin closes, which
//! happens when shadelab exits or drops the pool.

pub mod protocol;
pub mod serve;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Condvar, Mutex, OnceLock, PoisonError};
use std::time::{Duration, Instant};

use super::subprocess::{describe_signal, ToolError};
use super::Stage;
pub use protocol::{Job, JobKind, JobOutput};
use protocol::{ProtocolError, Reply};

/// The hidden subcommand a worker program is started with.
pub const SUBCOMMAND: &str = "glslang-worker";

/// A pool of glslang workers started from one program.
pub struct WorkerPool {
    program: PathBuf,
    max_workers: usize,
    limit: Duration,
    state: Mutex<PoolState>,
    freed: Condvar,
    started: AtomicUsize,
}

struct PoolState {
    idle: Vec<Worker>,
    /// Workers started and not yet dropped: idle or busy.
    live: usize,
}

/// One worker process. Its stdin is written by a thread of its own, so a
/// worker that stops reading cannot block the caller past the time limit;
/// its stdout is read by another, which hands whole frames over.
struct Worker {
    child: Child,
    requests: Option<Sender<Vec<u8>>>,
    replies: Receiver<Result<Vec<u8>, ProtocolError>>,
    /// The end of what it wrote on stderr, sent once stderr closes: a worker
    /// that exits may say why there.
    stderr_tail: Receiver<String>,
    /// Which kinds of job it has done: those built-in tables are ready.
    served: [bool; JobKind::COUNT],
}

/// How a job on a worker went wrong.
enum Failure {
    /// The worker's output ended or its input broke: it died.
    Died,
    Malformed(ProtocolError),
    GlslangFailed(String),
    TimedOut,
}

impl WorkerPool {
    /// A pool that starts `program glslang-worker`, at most `max_workers` at a
    /// time, each job limited to `limit`.
    pub fn new(program: impl Into<PathBuf>, max_workers: usize, limit: Duration) -> WorkerPool {
        WorkerPool {
            program: program.into(),
            max_workers: max_workers.max(1),
            limit,
            state: Mutex::new(PoolState {
                idle: Vec::new(),
                live: 0,
            }),
            freed: Condvar::new(),
            started: AtomicUsize::new(0),
        }
    }

    pub fn program(&self) -> &Path {
        &self.program
    }

    /// How many worker processes this pool has started so far.
    pub fn started(&self) -> usize {
        self.started.load(Ordering::Relaxed)
    }

    /// How many workers are alive now (idle or busy).
    pub fn live(&self) -> usize {
        self.lock().live
    }

    /// How the worker is named in messages.
    fn name(&self) -> String {
        format!("{} {SUBCOMMAND}", self.program.display())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, PoolState> {
        // A panic while holding the lock leaves the state consistent (every
        // change is a single push, pop or count), so a poisoned lock is used.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Runs one job on a worker.
    pub fn run(&self, job: &Job) -> Result<JobOutput, ToolError> {
        let frame = protocol::encode_job(job).map_err(|e| ToolError::Malformed {
            program: self.name(),
            problem: format!("the job cannot be sent: {e}"),
        })?;
        let mut worker = self.acquire(job.kind)?;
        match worker.exchange(frame, self.limit) {
            Ok(out) => {
                worker.served[job.kind.index()] = true;
                self.release(worker);
                Ok(out)
            }
            Err(failure) => {
                let err = self.explain(worker, failure);
                self.forget_one();
                Err(err)
            }
        }
    }

    /// An idle worker, best first: one that has done this kind of job, a fresh
    /// one, a new one while there is room, any idle one; else waits.
    fn acquire(&self, kind: JobKind) -> Result<Worker, ToolError> {
        let mut state = self.lock();
        loop {
            // A worker that exited while idle is reaped here, not handed a job.
            let before = state.idle.len();
            state.idle.retain_mut(Worker::is_running);
            state.live -= before - state.idle.len();

            // A validation builds no tables: any idle worker is ready for it.
            let k = kind.index();
            let pick = |f: &dyn Fn(&Worker) -> bool| state.idle.iter().position(f);
            let ready = pick(&|w| kind == JobKind::Validate || w.served[k])
                .or_else(|| pick(&|w| w.served == [false; JobKind::COUNT]));
            if let Some(i) = ready {
                return Ok(state.idle.swap_remove(i));
            }
            if state.live < self.max_workers {
                state.live += 1;
                drop(state);
                return self.start().inspect_err(|_| self.forget_one());
            }
            if !state.idle.is_empty() {
                return Ok(state.idle.swap_remove(0));
            }
            state = self
                .freed
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }

    fn release(&self, worker: Worker) {
        self.lock().idle.push(worker);
        self.freed.notify_one();
    }

    fn forget_one(&self) {
        let mut state = self.lock();
        state.live = state.live.saturating_sub(1);
        drop(state);
        self.freed.notify_one();
    }

    fn start(&self) -> Result<Worker, ToolError> {
        let mut child = Command::new(&self.program)
            .arg(SUBCOMMAND)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|source| ToolError::spawn(&self.name(), source))?;
        self.started.fetch_add(1, Ordering::Relaxed);
        let (Some(mut stdin), Some(mut stdout), Some(stderr)) =
            (child.stdin.take(), child.stdout.take(), child.stderr.take())
        else {
            let _ = child.kill();
            let _ = child.wait();
            return Err(ToolError::Spawn {
                program: self.name(),
                source: std::io::Error::other("no pipes to the worker"),
            });
        };
        let (request_tx, request_rx) = mpsc::channel::<Vec<u8>>();
        std::thread::spawn(move || {
            for frame in request_rx {
                // A worker that died closes the pipe; its reader sees the end.
                if protocol::write_frame(&mut stdin, &frame).is_err() {
                    break;
                }
            }
            // Dropping stdin here tells the worker to finish.
        });
        let (reply_tx, reply_rx) = mpsc::channel();
        std::thread::spawn(move || loop {
            let frame = match protocol::read_frame(&mut stdout, protocol::REPLY_MAGIC) {
                Ok(Some(body)) => Ok(body),
                Ok(None) => Err(ProtocolError::Closed),
                Err(e) => Err(e),
            };
            let stop = frame.is_err();
            if reply_tx.send(frame).is_err() || stop {
                break;
            }
        });
        Ok(Worker {
            child,
            requests: Some(request_tx),
            replies: reply_rx,
            stderr_tail: drain_tail(stderr),
            served: [false; JobKind::COUNT],
        })
    }

    /// Kills and reaps a failed worker and says what happened.
    fn explain(&self, mut worker: Worker, failure: Failure) -> ToolError {
        let program = self.name();
        match failure {
            Failure::TimedOut => {
                worker.kill();
                ToolError::TimedOut {
                    program,
                    limit: self.limit,
                }
            }
            Failure::Malformed(e) => {
                worker.kill();
                ToolError::Malformed {
                    program,
                    problem: e.to_string(),
                }
            }
            Failure::GlslangFailed(message) => {
                worker.kill();
                ToolError::Crashed {
                    program,
                    how: message,
                }
            }
            Failure::Died => {
                // Its output ended: it is exiting or has exited. A short grace
                // period gives the exit status (a signal names the crash).
                let status = worker.wait_briefly();
                let mut how = match status {
                    Some(status) if status.code().is_none() => describe_signal(&status),
                    Some(status) => format!(
                        "exited with status {} in the middle of a job",
                        status.code().unwrap_or(-1)
                    ),
                    None => {
                        worker.kill();
                        "closed its output in the middle of a job".to_string()
                    }
                };
                let said = worker
                    .stderr_tail
                    .recv_timeout(Duration::from_millis(500))
                    .unwrap_or_default();
                if let Some(last) = said.lines().rev().map(str::trim).find(|l| !l.is_empty()) {
                    how = format!("{how}: {last}");
                }
                ToolError::Crashed { program, how }
            }
        }
    }
}

/// Reads a worker's stderr to its end (so the worker never blocks on a full
/// pipe; glslang's own prints go there) and sends the last 4 KiB of it.
fn drain_tail(mut stderr: impl std::io::Read + Send + 'static) -> Receiver<String> {
    const KEEP: usize = 4096;
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut tail: Vec<u8> = Vec::new();
        let mut buf = [0u8; 4096];
        loop {
            match stderr.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => {
                    tail.extend_from_slice(&buf[..n]);
                    if tail.len() > KEEP {
                        tail.drain(..tail.len() - KEEP);
                    }
                }
            }
        }
        let _ = tx.send(String::from_utf8_lossy(&tail).into_owned());
    });
    rx
}

impl Worker {
    fn exchange(&mut self, frame: Vec<u8>, limit: Duration) -> Result<JobOutput, Failure> {
        let sent = self
            .requests
            .as_ref()
            .is_some_and(|tx| tx.send(frame).is_ok());
        if !sent {
            return Err(Failure::Died);
        }
        let body = match self.replies.recv_timeout(limit) {
            Ok(Ok(body)) => body,
            Ok(Err(ProtocolError::Closed | ProtocolError::Io(_)))
            | Err(RecvTimeoutError::Disconnected) => return Err(Failure::Died),
            Ok(Err(e)) => return Err(Failure::Malformed(e)),
            Err(RecvTimeoutError::Timeout) => return Err(Failure::TimedOut),
        };
        match protocol::decode_reply(&body) {
            Ok(Reply::Ran(out)) => Ok(out),
            Ok(Reply::Failed(message)) => Err(Failure::GlslangFailed(message)),
            Err(e) => Err(Failure::Malformed(e)),
        }
    }

    /// Whether the process still runs; one that exited is reaped by asking.
    fn is_running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    fn wait_briefly(&mut self) -> Option<std::process::ExitStatus> {
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(2) {
            match self.child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) => std::thread::sleep(Duration::from_millis(2)),
                Err(_) => return None,
            }
        }
        None
    }

    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Worker {
    /// Closes the worker's stdin so it finishes, then reaps it; one that does
    /// not finish promptly is killed.
    fn drop(&mut self) {
        self.requests = None;
        if self.wait_briefly().is_none() {
            self.kill();
        }
    }
}

/// Where the worker program is: `SHADELAB_GLSLANG_WORKER` if set, else the
/// shadelab executable that called [`serve_from_this_executable`] (test
/// binaries and benches do not, so they have none unless told).
pub fn worker_program() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SHADELAB_GLSLANG_WORKER") {
        return Some(PathBuf::from(p));
    }
    THIS_EXECUTABLE.get().cloned()
}

static THIS_EXECUTABLE: OnceLock<PathBuf> = OnceLock::new();

/// Called by the shadelab binary at start: it can serve as its own glslang
/// worker (`shadelab glslang-worker`) when glslang was linked in at build time.
pub fn serve_from_this_executable() {
    if serve::AVAILABLE {
        if let Ok(exe) = std::env::current_exe() {
            let _ = THIS_EXECUTABLE.set(exe);
        }
    }
}

/// The process-wide pool, when there is a worker program: at most one worker
/// per core, two at most, with glslang's time limit per job.
pub fn shared() -> Option<&'static WorkerPool> {
    static POOL: OnceLock<Option<WorkerPool>> = OnceLock::new();
    POOL.get_or_init(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        worker_program()
            .map(|program| WorkerPool::new(program, cores.min(2), super::glslang::TIME_LIMIT))
    })
    .as_ref()
}

/// A job over the given stages, copied into the request.
pub fn job(kind: JobKind, stages: &[(Stage, &[u8])]) -> Job {
    Job {
        kind,
        stages: stages.iter().map(|(s, b)| (*s, b.to_vec())).collect(),
    }
}
