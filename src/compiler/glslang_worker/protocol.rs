//! The frames between shadelab and its glslang worker, on the worker's stdin
//! and stdout.
//!
//! In: a [`Job`] (which of glslangValidator's two command lines, and the stages'
//! bytes) or a [`Reply`]. Out: the bytes of one frame, and back. Refuses (as a
//! [`ProtocolError`]) a frame that does not start with the expected magic, is
//! longer than [`MAX_FRAME`], ends early or carries a value out of range: a
//! worker that writes such a thing is killed, never believed.
//!
//! A frame is a 4-byte magic (`SLGQ` request, `SLGR` reply), a little-endian
//! u32 body length and the body. Request body: kind (u8: 0 desktop check, 1
//! Vulkan compile, 2 SPIR-V validation), stage count (u8), then per stage its
//! kind (u8: 0 vertex, 1 fragment), byte length (u32) and bytes (a validation
//! carries one SPIR-V module; its stage tag is not used). Reply body: status (u8); 0 = ran:
//! exit code (i32), log length (u32), log, SPIR-V count (u8), then per module
//! its stage (u8), word count (u32) and words; 1 = glslang failed: message
//! length (u32) and message. Binary rather than JSON because shader files need
//! not be UTF-8 and SPIR-V is words.

use std::io::{Read, Write};

use super::super::Stage;

pub const REQUEST_MAGIC: [u8; 4] = *b"SLGQ";
pub const REPLY_MAGIC: [u8; 4] = *b"SLGR";

/// Larger than any shader the adapter accepts, small enough that a corrupt
/// length cannot make either side allocate without bound.
pub const MAX_FRAME: u32 = 1 << 30;

#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    #[error("the stream ended")]
    Closed,
    #[error("reading failed: {0}")]
    Io(#[from] std::io::Error),
    #[error("the frame starts with {0:02x?}, not a shadelab glslang frame")]
    BadMagic([u8; 4]),
    #[error("a frame of {0} bytes is longer than the {MAX_FRAME} allowed")]
    TooLong(u64),
    #[error("the frame ends in the middle of {0}")]
    Truncated(&'static str),
    #[error("{what} has the value {value}, which means nothing")]
    OutOfRange { what: &'static str, value: u64 },
    #[error("{0} bytes follow the end of the frame's content")]
    Trailing(usize),
}

/// Which of glslangValidator's command lines a job stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JobKind {
    /// `glslangValidator FILE` or `-l VS FS`: the original text as desktop GLSL.
    Desktop,
    /// `glslangValidator -V VS [FS]`: the adapted text to SPIR-V for Vulkan 1.0.
    Vulkan,
    /// `spirv-val --target-env vulkan1.0 -` on one module (little-endian words).
    Validate,
}

impl JobKind {
    pub const COUNT: usize = 3;

    pub fn index(self) -> usize {
        match self {
            JobKind::Desktop => 0,
            JobKind::Vulkan => 1,
            JobKind::Validate => 2,
        }
    }
}

/// One job: its kind and the bytes of each stage, in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub kind: JobKind,
    pub stages: Vec<(Stage, Vec<u8>)>,
}

/// What glslang (or SPIRV-Tools, for a validation) made of a job.
#[derive(Debug, Clone, PartialEq)]
pub struct JobOutput {
    /// glslangValidator's (spirv-val's) exit code for the same command line.
    pub code: i32,
    /// What glslangValidator (spirv-val) would have printed.
    pub log: String,
    /// SPIR-V per stage (Vulkan jobs that compiled and linked).
    pub spirv: Vec<(Stage, Vec<u32>)>,
}

impl JobOutput {
    pub fn spirv_of(&self, stage: Stage) -> Option<Vec<u32>> {
        self.spirv
            .iter()
            .find(|(s, _)| *s == stage)
            .map(|(_, w)| w.clone())
    }
}

/// A worker's answer to one job.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    Ran(JobOutput),
    /// glslang threw or ran out of memory; the worker should not be reused.
    Failed(String),
}

fn stage_byte(stage: Stage) -> u8 {
    match stage {
        Stage::Vertex => 0,
        Stage::Fragment => 1,
    }
}

fn stage_from(byte: u8) -> Result<Stage, ProtocolError> {
    match byte {
        0 => Ok(Stage::Vertex),
        1 => Ok(Stage::Fragment),
        other => Err(ProtocolError::OutOfRange {
            what: "a stage",
            value: other.into(),
        }),
    }
}

fn length(len: usize, what: &'static str) -> Result<u32, ProtocolError> {
    u32::try_from(len)
        .ok()
        .filter(|l| *l <= MAX_FRAME)
        .ok_or(ProtocolError::OutOfRange {
            what,
            value: len as u64,
        })
}

/// Magic, length and body as one buffer, so one write sends the frame.
fn frame(magic: [u8; 4], body: &[u8]) -> Result<Vec<u8>, ProtocolError> {
    let len = length(body.len(), "a frame's length")?;
    let mut out = Vec::with_capacity(body.len() + 8);
    out.extend_from_slice(&magic);
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(body);
    Ok(out)
}

pub fn encode_job(job: &Job) -> Result<Vec<u8>, ProtocolError> {
    let count = u8::try_from(job.stages.len()).map_err(|_| ProtocolError::OutOfRange {
        what: "the stage count",
        value: job.stages.len() as u64,
    })?;
    let mut body = vec![job.kind.index() as u8, count];
    for (stage, bytes) in &job.stages {
        body.push(stage_byte(*stage));
        body.extend_from_slice(&length(bytes.len(), "a stage's length")?.to_le_bytes());
        body.extend_from_slice(bytes);
    }
    frame(REQUEST_MAGIC, &body)
}

pub fn encode_reply(reply: &Reply) -> Result<Vec<u8>, ProtocolError> {
    let mut body = Vec::new();
    match reply {
        Reply::Ran(out) => {
            body.push(0);
            body.extend_from_slice(&out.code.to_le_bytes());
            body.extend_from_slice(&length(out.log.len(), "the log's length")?.to_le_bytes());
            body.extend_from_slice(out.log.as_bytes());
            body.push(out.spirv.len().min(u8::MAX.into()) as u8);
            for (stage, words) in out.spirv.iter().take(u8::MAX.into()) {
                body.push(stage_byte(*stage));
                body.extend_from_slice(&length(words.len(), "a module's length")?.to_le_bytes());
                body.extend(words.iter().flat_map(|w| w.to_le_bytes()));
            }
        }
        Reply::Failed(message) => {
            body.push(1);
            body.extend_from_slice(&length(message.len(), "the message's length")?.to_le_bytes());
            body.extend_from_slice(message.as_bytes());
        }
    }
    frame(REPLY_MAGIC, &body)
}

/// Reads one frame's body. `Ok(None)`: the stream ended cleanly before a frame.
pub fn read_frame(input: &mut impl Read, magic: [u8; 4]) -> Result<Option<Vec<u8>>, ProtocolError> {
    let mut header = [0u8; 8];
    let mut filled = 0;
    while filled < header.len() {
        match input.read(&mut header[filled..]) {
            Ok(0) if filled == 0 => return Ok(None),
            Ok(0) => return Err(ProtocolError::Truncated("a frame header")),
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
    }
    let found = [header[0], header[1], header[2], header[3]];
    if found != magic {
        return Err(ProtocolError::BadMagic(found));
    }
    let len = u32::from_le_bytes([header[4], header[5], header[6], header[7]]);
    if len > MAX_FRAME {
        return Err(ProtocolError::TooLong(len.into()));
    }
    // Read through `take` rather than allocating `len` up front: a lying
    // length costs only what was actually sent.
    let mut body = Vec::new();
    input.take(len.into()).read_to_end(&mut body)?;
    if body.len() != len as usize {
        return Err(ProtocolError::Truncated("a frame body"));
    }
    Ok(Some(body))
}

pub fn write_frame(output: &mut impl Write, frame: &[u8]) -> std::io::Result<()> {
    output.write_all(frame)?;
    output.flush()
}

/// Reads a body field by field.
struct Cursor<'a> {
    rest: &'a [u8],
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], ProtocolError> {
        if self.rest.len() < n {
            return Err(ProtocolError::Truncated(what));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }

    fn u8(&mut self, what: &'static str) -> Result<u8, ProtocolError> {
        Ok(self.take(1, what)?[0])
    }

    fn u32(&mut self, what: &'static str) -> Result<u32, ProtocolError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn finish(self) -> Result<(), ProtocolError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(ProtocolError::Trailing(self.rest.len()))
        }
    }
}

pub fn decode_job(body: &[u8]) -> Result<Job, ProtocolError> {
    let mut c = Cursor { rest: body };
    let kind = match c.u8("the job kind")? {
        0 => JobKind::Desktop,
        1 => JobKind::Vulkan,
        2 => JobKind::Validate,
        other => {
            return Err(ProtocolError::OutOfRange {
                what: "the job kind",
                value: other.into(),
            })
        }
    };
    let count = c.u8("the stage count")?;
    let most = if kind == JobKind::Validate { 1 } else { 2 };
    if !(1..=most).contains(&count) {
        return Err(ProtocolError::OutOfRange {
            what: "the stage count",
            value: count.into(),
        });
    }
    let mut stages = Vec::new();
    for _ in 0..count {
        let stage = stage_from(c.u8("a stage")?)?;
        let len = c.u32("a stage's length")? as usize;
        stages.push((stage, c.take(len, "a stage's text")?.to_vec()));
    }
    c.finish()?;
    Ok(Job { kind, stages })
}

pub fn decode_reply(body: &[u8]) -> Result<Reply, ProtocolError> {
    let mut c = Cursor { rest: body };
    let reply = match c.u8("the reply status")? {
        0 => {
            let code = c.u32("the exit code")? as i32;
            let log_len = c.u32("the log's length")? as usize;
            let log = String::from_utf8_lossy(c.take(log_len, "the log")?).into_owned();
            let count = c.u8("the SPIR-V count")?;
            let mut spirv = Vec::new();
            for _ in 0..count {
                let stage = stage_from(c.u8("a stage")?)?;
                let words = c.u32("a module's length")? as usize;
                let bytes = c.take(
                    words.checked_mul(4).ok_or(ProtocolError::OutOfRange {
                        what: "a module's length",
                        value: words as u64,
                    })?,
                    "a SPIR-V module",
                )?;
                let words: Vec<u32> = bytes
                    .chunks_exact(4)
                    .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
                    .collect();
                spirv.push((stage, words));
            }
            Reply::Ran(JobOutput { code, log, spirv })
        }
        1 => {
            let len = c.u32("the message's length")? as usize;
            Reply::Failed(String::from_utf8_lossy(c.take(len, "the message")?).into_owned())
        }
        other => {
            return Err(ProtocolError::OutOfRange {
                what: "the reply status",
                value: other.into(),
            })
        }
    };
    c.finish()?;
    Ok(reply)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(frame: &[u8], magic: [u8; 4]) -> Vec<u8> {
        read_frame(&mut &frame[..], magic).unwrap().unwrap()
    }

    #[test]
    fn jobs_and_replies_survive_the_round_trip_with_any_bytes() {
        let job = Job {
            kind: JobKind::Vulkan,
            stages: vec![
                (Stage::Vertex, b"#version 450\n\xff\x00binary".to_vec()),
                (Stage::Fragment, Vec::new()),
            ],
        };
        let frame = encode_job(&job).unwrap();
        assert_eq!(&frame[..4], b"SLGQ");
        assert_eq!(decode_job(&body(&frame, REQUEST_MAGIC)).unwrap(), job);

        let reply = Reply::Ran(JobOutput {
            code: 2,
            log: "ERROR: 0:1: ''\n".into(),
            spirv: vec![(Stage::Fragment, vec![0x0723_0203, 7, u32::MAX])],
        });
        let frame = encode_reply(&reply).unwrap();
        assert_eq!(decode_reply(&body(&frame, REPLY_MAGIC)).unwrap(), reply);
        let failed = Reply::Failed("out of memory".into());
        let frame = encode_reply(&failed).unwrap();
        assert_eq!(decode_reply(&body(&frame, REPLY_MAGIC)).unwrap(), failed);
    }

    #[test]
    fn an_empty_stream_is_a_clean_end_and_a_cut_frame_is_not() {
        assert!(read_frame(&mut &b""[..], REPLY_MAGIC).unwrap().is_none());
        let frame = encode_reply(&Reply::Failed("x".into())).unwrap();
        for cut in [3, 8, frame.len() - 1] {
            let err = read_frame(&mut &frame[..cut], REPLY_MAGIC).unwrap_err();
            assert!(matches!(err, ProtocolError::Truncated(_)), "{cut}: {err}");
        }
    }

    #[test]
    fn garbage_is_refused_not_believed() {
        let err = read_frame(&mut &b"hello, world\n"[..], REPLY_MAGIC).unwrap_err();
        assert!(matches!(err, ProtocolError::BadMagic(_)), "{err}");
        // A request is not a reply.
        let job = encode_job(&Job {
            kind: JobKind::Desktop,
            stages: vec![(Stage::Vertex, b"x".to_vec())],
        })
        .unwrap();
        assert!(read_frame(&mut &job[..], REPLY_MAGIC).is_err());
        let mut huge = REPLY_MAGIC.to_vec();
        huge.extend_from_slice(&u32::MAX.to_le_bytes());
        let err = read_frame(&mut &huge[..], REPLY_MAGIC).unwrap_err();
        assert!(matches!(err, ProtocolError::TooLong(_)), "{err}");
        // Well framed, wrong inside: a status that means nothing, a module
        // longer than the frame, bytes after the end.
        assert!(decode_reply(&[9]).is_err());
        assert!(decode_reply(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 255, 255, 255, 255]).is_err());
        assert!(matches!(
            decode_reply(&[1, 0, 0, 0, 0, 42]),
            Err(ProtocolError::Trailing(1))
        ));
        assert!(decode_job(&[0, 3]).is_err());
        // A validation takes one module.
        assert!(decode_job(&[2, 2, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0]).is_err());
    }
}
