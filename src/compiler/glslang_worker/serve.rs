//! The worker side: `shadelab glslang-worker` answers jobs with glslang linked
//! in (`src/compiler/glslang_lib.cpp`) until its stdin closes.
//!
//! In: request frames on stdin. Out: one reply frame per request on stdout,
//! with what glslangValidator (or spirv-val, for a validation) would have
//! printed for the same command line, its exit code and the SPIR-V words. Refuses a malformed request (it exits
//! with an error: the other side wrote garbage). Without the `glslang_lib` cfg
//! (glslang-dev was missing at build time) it refuses to start.
//!
//! This is the only code that calls glslang in process, and it runs only in
//! the worker, never in the process that reports to the user: a glslang crash
//! takes down one worker and one job.

use std::io::{Read, Write};

use super::protocol::{self, Job, ProtocolError, Reply};

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("this shadelab was built without glslang-dev, so it cannot serve glslang jobs")]
    Unavailable,
    #[error("glslang's process set-up failed")]
    Init,
    #[error("cannot set aside stdout for the replies")]
    Stdout,
    #[error("malformed request: {0}")]
    Request(#[from] ProtocolError),
    #[error("cannot write the reply: {0}")]
    Write(std::io::Error),
}

/// Whether this build has glslang linked in and can serve jobs.
pub const AVAILABLE: bool = cfg!(glslang_lib);

/// Serves jobs from `input` to `output` until `input` ends.
fn serve(mut input: impl Read, mut output: impl Write) -> Result<(), ServeError> {
    if !AVAILABLE {
        return Err(ServeError::Unavailable);
    }
    if !ffi::init() {
        return Err(ServeError::Init);
    }
    while let Some(body) = protocol::read_frame(&mut input, protocol::REQUEST_MAGIC)? {
        let job = protocol::decode_job(&body)?;
        let reply = run(&job);
        let frame = protocol::encode_reply(&reply)?;
        protocol::write_frame(&mut output, &frame).map_err(ServeError::Write)?;
    }
    Ok(())
}

/// Serves on this process's stdin and stdout. Descriptor 1 is pointed at
/// stderr first and the replies go to a private copy of the original stdout,
/// so only replies reach the pipe the pool reads.
pub fn serve_stdio() -> Result<(), ServeError> {
    if !AVAILABLE {
        return Err(ServeError::Unavailable);
    }
    let replies = ffi::private_stdout().ok_or(ServeError::Stdout)?;
    serve(std::io::stdin().lock(), replies)
}

fn run(job: &Job) -> Reply {
    match ffi::run(job) {
        Some(out) => Reply::Ran(out),
        None => Reply::Failed(
            "glslang or SPIRV-Tools threw an exception, ran out of memory or got a module that is not whole words".into(),
        ),
    }
}

#[cfg(glslang_lib)]
mod ffi {
    use std::ffi::{c_char, c_int};

    use super::super::protocol::{Job, JobKind, JobOutput};
    use crate::compiler::glslang::file_name;
    use crate::compiler::Stage;

    /// glslang_lib.cpp's result; only ever behind a pointer.
    #[repr(C)]
    struct Output {
        _opaque: [u8; 0],
    }

    extern "C" {
        fn shadelab_glslang_private_stdout() -> c_int;
        fn shadelab_glslang_init() -> c_int;
        fn shadelab_glslang_run(
            vulkan: c_int,
            count: c_int,
            stages: *const c_int,
            names: *const *const c_char,
            texts: *const *const c_char,
        ) -> *mut Output;
        fn shadelab_spirv_validate(words: *const u32, count: usize) -> *mut Output;
        fn shadelab_glslang_exit_code(out: *const Output) -> c_int;
        fn shadelab_glslang_log(out: *const Output, len: *mut usize) -> *const c_char;
        fn shadelab_glslang_spirv(
            out: *const Output,
            stage: c_int,
            words: *mut usize,
        ) -> *const u32;
        fn shadelab_glslang_free(out: *mut Output);
    }

    pub fn private_stdout() -> Option<std::fs::File> {
        use std::os::fd::FromRawFd;
        // SAFETY: takes no arguments; duplicates this process's descriptors
        // 1 and 2, before any output is written.
        let fd = unsafe { shadelab_glslang_private_stdout() };
        // SAFETY: a non-negative result is a new descriptor nothing else owns.
        (fd >= 0).then(|| unsafe { std::fs::File::from_raw_fd(fd) })
    }

    pub fn init() -> bool {
        // SAFETY: takes no arguments; glslang's process set-up, called once
        // before any job on this (the only) thread that uses glslang.
        unsafe { shadelab_glslang_init() != 0 }
    }

    fn stage_index(stage: Stage) -> c_int {
        match stage {
            Stage::Vertex => 0,
            Stage::Fragment => 1,
        }
    }

    pub fn run(job: &Job) -> Option<JobOutput> {
        let out = match job.kind {
            JobKind::Validate => validate(job)?,
            JobKind::Desktop | JobKind::Vulkan => compile(job)?,
        };
        // SAFETY: `out` is the non-null result of the job just run, not yet freed.
        Some(unsafe { collect(out, job) })
    }

    fn validate(job: &Job) -> Option<*mut Output> {
        let [(_, bytes)] = job.stages.as_slice() else {
            return None;
        };
        if !bytes.len().is_multiple_of(4) {
            return None;
        }
        let words: Vec<u32> = bytes
            .chunks_exact(4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
            .collect();
        // SAFETY: `words` holds `words.len()` words and outlives the call,
        // which reads them and keeps nothing.
        let out = unsafe { shadelab_spirv_validate(words.as_ptr(), words.len()) };
        (!out.is_null()).then_some(out)
    }

    fn compile(job: &Job) -> Option<*mut Output> {
        // glslangValidator reads each file into a NUL-terminated buffer, so a
        // NUL byte inside a file ends its text there; the same happens here.
        let texts: Vec<Vec<u8>> = job
            .stages
            .iter()
            .map(|(_, bytes)| {
                let mut t = bytes.clone();
                t.push(0);
                t
            })
            .collect();
        let names: Vec<Vec<u8>> = job
            .stages
            .iter()
            .map(|(stage, _)| {
                let mut n = file_name(*stage).as_bytes().to_vec();
                n.push(0);
                n
            })
            .collect();
        let stages: Vec<c_int> = job.stages.iter().map(|(s, _)| stage_index(*s)).collect();
        let text_ptrs: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr().cast()).collect();
        let name_ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr().cast()).collect();
        let vulkan = c_int::from(job.kind == JobKind::Vulkan);
        let count = c_int::try_from(stages.len()).ok()?;
        // SAFETY: the three arrays hold `count` entries each and every string
        // is NUL-terminated; all of them outlive the call, which copies what
        // it keeps into its result.
        let out = unsafe {
            shadelab_glslang_run(
                vulkan,
                count,
                stages.as_ptr(),
                name_ptrs.as_ptr(),
                text_ptrs.as_ptr(),
            )
        };
        (!out.is_null()).then_some(out)
    }

    /// Copies what a result holds, then frees it.
    ///
    /// # Safety
    /// `out` is a non-null result of `shadelab_glslang_run` or
    /// `shadelab_spirv_validate` that has not been freed.
    unsafe fn collect(out: *mut Output, job: &Job) -> JobOutput {
        // SAFETY: `out` is a live result (this function's contract).
        let code = unsafe { shadelab_glslang_exit_code(out) };
        let mut len = 0usize;
        // SAFETY: as above; the log pointer is valid for `len` bytes until
        // `out` is freed, and it is copied before that.
        let log = unsafe {
            let ptr = shadelab_glslang_log(out, &mut len);
            String::from_utf8_lossy(std::slice::from_raw_parts(ptr.cast::<u8>(), len)).into_owned()
        };
        let mut spirv = Vec::new();
        let compiled = job.kind != JobKind::Validate;
        for (stage, _) in job.stages.iter().filter(|_| compiled) {
            let mut words = 0usize;
            // SAFETY: as above; the words are valid for `words` entries until
            // `out` is freed, and are copied before that. An empty module
            // returns a count of 0 and its pointer is not read.
            let module = unsafe {
                let ptr = shadelab_glslang_spirv(out, stage_index(*stage), &mut words);
                (words > 0).then(|| std::slice::from_raw_parts(ptr, words).to_vec())
            };
            if let Some(module) = module {
                spirv.push((*stage, module));
            }
        }
        // SAFETY: `out` is a live result, freed once here; nothing borrowed
        // from it is used after this.
        unsafe { shadelab_glslang_free(out) };
        JobOutput { code, log, spirv }
    }
}

#[cfg(not(glslang_lib))]
mod ffi {
    use super::super::protocol::{Job, JobOutput};

    pub fn private_stdout() -> Option<std::fs::File> {
        None
    }

    pub fn init() -> bool {
        false
    }

    pub fn run(_job: &Job) -> Option<JobOutput> {
        None
    }
}
