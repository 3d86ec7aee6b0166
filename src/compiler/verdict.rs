//! The compile driver's verdicts: which compiler's SPIR-V is kept, and what the
//! student is told.
//!
//! In: the original stages, their adapted text with a position map back to the
//! original, and glslang's verdict on the original (started in parallel by the
//! caller). Out: per stage the kept SPIR-V and its reflection, which compiler it
//! came from and why, and the diagnostics on the student's files. The rules
//! are:
//! - glslang rejects the GLSL 1.50 original: an error, on the student's lines.
//! - naga and glslang both accept the adapted text: naga's SPIR-V is kept.
//! - naga rejects or panics, glslang accepts: a warning naming the naga
//!   limitation, and glslang's SPIR-V is kept.
//! - glslang missing, crashing or hanging: "no second opinion", a warning, or an
//!   error when it is required.
//! - naga's SPIR-V fails spirv-val or the declared interface and glslang's
//!   passes: glslang's is kept, naga's findings become warnings.
//! - `force` keeps one compiler's SPIR-V or fails.
//!
//! Which SPIR-V is kept is decided in one place, [`keep`], for the verdict
//! and for the early one a picture is drawn from while glslang runs
//! ([`provisional`]).
//! - spirv-val checks every SPIR-V produced; the reflections of naga's and
//!   glslang's SPIR-V are compared and a disagreement is reported.

use std::time::Instant;

mod kept_checks;
mod messages;
use kept_checks::{compare_reflections, reflect_kept, validate};
use messages::{adapted_messages, naga_diagnostic};
pub use messages::{original_messages, original_text};

use super::diagnostic::{Diagnostic, Origin, Severity, SourceTexts};
use super::glslang::{AdaptedOutput, OriginalVerdict};
use super::naga_path::NagaError;
use super::reflect::{DeclaredStage, StageReflection};
use super::subprocess::ToolError;
use super::{CompileOptions, CompileTimings, CompilerKind, ShaderSource, Stage};

/// Adapted positions -> the student's positions. The adapter's source map
/// implements it; a stage the adapter passed through unchanged maps 1:1.
pub trait PositionMap: Sync {
    /// Byte offset in the adapted text -> byte offset in the original file.
    fn to_original(&self, adapted_offset: usize) -> usize;
    /// 1-based adapted line -> 1-based original line.
    fn line_to_original(&self, adapted_line: usize) -> usize;
    /// Where an adapted byte comes from a macro: "in the expansion of `NAME`
    /// (defined at L:C)", with `source` the student's text.
    fn expansion_note(&self, _adapted_offset: usize, _source: &str) -> Option<String> {
        None
    }
}

/// One stage as the driver sees it.
pub struct StageJob<'a> {
    pub original: &'a ShaderSource,
    pub adapted: &'a str,
    pub map: &'a dyn PositionMap,
    /// What the adapter assigned, checked against the kept SPIR-V.
    pub declared: DeclaredStage,
}

/// The kept output of one stage.
#[derive(Debug, Clone)]
pub struct KeptStage {
    pub stage: Stage,
    pub spv: Vec<u32>,
    pub reflection: StageReflection,
}

/// What the driver decided.
#[derive(Debug, Clone)]
pub struct Verdict {
    pub compiler: CompilerKind,
    pub fallback_reason: Option<String>,
    pub stages: Vec<KeptStage>,
    pub warnings: Vec<Diagnostic>,
}

const NO_SECOND_OPINION: &str = "no second opinion: ";
const NOT_VALIDATED: &str = "SPIR-V not validated: ";

/// Whether a diagnostic is about the machine (a tool missing, crashing or
/// hanging) rather than the shader.
pub fn is_environmental(d: &Diagnostic) -> bool {
    d.message.starts_with(NO_SECOND_OPINION) || d.message.starts_with(NOT_VALIDATED)
}

/// The adapter refused the files: its errors, unless glslang also rejected the
/// original, in which case glslang's errors come first (they are what the
/// course's OpenGL viewer would have said) and the adapter's are added where
/// they are on other lines.
pub fn merge_with_original(
    adapter: Vec<Diagnostic>,
    original: Option<Result<OriginalVerdict, ToolError>>,
    sources: &[&ShaderSource],
    opts: &CompileOptions,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    // Text that is not GLSL's character set (not UTF-8, a non-ASCII letter)
    // makes glslang speak of `'�': unexpected token`: the adapter's message
    // says what is wrong.
    let text_problem = adapter
        .iter()
        .any(|d| d.is_error() && d.origin == Origin::Io);
    match original {
        _ if text_problem => out.extend(adapter),
        Some(Ok(verdict)) if !verdict.accepted => {
            let glslang = original_messages(&verdict.messages, sources);
            let covered: Vec<(std::path::PathBuf, Option<usize>)> = glslang
                .iter()
                .filter(|d| d.is_error())
                .map(|d| (d.file.clone(), d.line))
                .collect();
            out.extend(glslang);
            out.extend(adapter.into_iter().filter(|d| {
                !d.is_error() || d.line.is_none() || !covered.contains(&(d.file.clone(), d.line))
            }));
        }
        Some(Err(err)) if opts.require_glslang => {
            out.extend(adapter);
            out.push(no_second_opinion(&err, &sources[0].path, true));
        }
        _ => out.extend(adapter),
    }
    // Errors first, in file order, then warnings.
    messages::explained(out)
}

fn no_second_opinion(err: &ToolError, file: &std::path::Path, required: bool) -> Diagnostic {
    let severity = if required {
        Severity::Error
    } else {
        Severity::Warning
    };
    Diagnostic::new(
        severity,
        Origin::Glslang,
        file,
        format!("{NO_SECOND_OPINION}{err}"),
    )
    .with_note(if required {
        "glslang's opinion is required; install glslang-tools (`shadelab setup` lists what is missing) or stop requiring it"
    } else {
        "the shader was checked by naga alone; install glslang-tools (`shadelab setup` lists what is missing) for the glslang check"
    })
}

/// Errors and warnings found on the way to a verdict.
#[derive(Default)]
struct Findings {
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
}

impl Findings {
    fn push(&mut self, d: Diagnostic) {
        if d.is_error() {
            self.errors.push(d);
        } else {
            self.warnings.push(d);
        }
    }

    /// The errors, then the warnings, for a verdict that failed.
    fn failed(mut self) -> Vec<Diagnostic> {
        self.errors.extend(self.warnings);
        self.errors
    }
}

/// SPIR-V of every stage from one compiler.
type Words = Vec<Vec<u32>>;

/// What the compilers made of the stages. The caller (`pipeline`) runs them at
/// the same time: glslang on the original and on the adapted text in worker
/// processes, naga on its own thread.
pub struct Outputs {
    /// naga's SPIR-V or error, per stage.
    pub naga: Vec<Result<Vec<u32>, NagaError>>,
    /// glslang on the adapted text; `None` when glslang was not asked.
    pub glslang: Option<Result<AdaptedOutput, ToolError>>,
    /// glslang's verdict on the original text; `None` when it was not asked.
    pub original: Option<Result<OriginalVerdict, ToolError>>,
}

/// Checks every output with spirv-val, reflects the kept SPIR-V and decides,
/// one function per rule below. A failure's messages are the ones a person
/// can act on, each with what to do where the compiler's text does not say
/// (`messages::explained`).
pub fn decide(
    jobs: &[StageJob],
    outputs: &Outputs,
    opts: &CompileOptions,
    timings: &mut CompileTimings,
) -> Result<Verdict, Vec<Diagnostic>> {
    decide_all(jobs, outputs, opts, timings).map_err(messages::explained)
}

fn decide_all(
    jobs: &[StageJob],
    outputs: &Outputs,
    opts: &CompileOptions,
    timings: &mut CompileTimings,
) -> Result<Verdict, Vec<Diagnostic>> {
    let mut found = Findings::default();
    let originals: Vec<&ShaderSource> = jobs.iter().map(|j| j.original).collect();
    let glslang_missing = judge_original(outputs.original.as_ref(), &originals, opts, &mut found)?;
    let glslang_out = &outputs.glslang;
    let glslang_words = glslang_spirv(jobs, glslang_out, glslang_missing, opts, &mut found);
    let naga_out = &outputs.naga;
    let naga_words: Option<Words> = naga_out.iter().map(|r| r.as_ref().ok().cloned()).collect();
    let naga_failures = |severity| -> Vec<Diagnostic> {
        jobs.iter()
            .zip(naga_out)
            .filter_map(|(j, r)| r.as_ref().err().map(|e| (j, e)))
            .flat_map(|(j, e)| naga_diagnostic(e, j, severity))
            .collect()
    };
    // naga's SPIR-V, checked unless glslang's is asked for.
    let mut naga_checked = Findings::default();
    let naga_checked_stages = match (&naga_words, opts.force) {
        (Some(n), force) if force != Some(CompilerKind::Glslang) => Some(check_kept(
            jobs,
            CompilerKind::Naga,
            n,
            glslang_words.as_ref(),
            &mut naga_checked,
            timings,
        )),
        _ => None,
    };
    let state = match (
        naga_out.iter().find_map(|r| r.as_ref().err()),
        &naga_checked.errors[..],
    ) {
        (Some(err), _) => NagaState::Refused(err),
        (None, [first, ..]) => NagaState::FailsChecks(&first.message),
        (None, []) => NagaState::Passes,
    };
    let Some((compiler, fallback_reason)) = keep(&state, glslang_words.is_some(), opts.force)
    else {
        // Nothing is kept: the errors of both, glslang's first (it is what
        // GL's own compilers say).
        match opts.force {
            Some(CompilerKind::Glslang) => {
                let mut e = adapted_errors(jobs, glslang_out);
                if e.is_empty() {
                    e.push(Diagnostic::error(
                        Origin::Glslang,
                        &jobs[0].original.path,
                        "glslang's SPIR-V was asked for, but glslang produced none",
                    ));
                }
                found.errors.extend(e);
            }
            Some(CompilerKind::Naga) => found.errors.extend(naga_failures(Severity::Error)),
            None => {
                found.errors.extend(adapted_errors(jobs, glslang_out));
                found.errors.extend(naga_failures(Severity::Error));
            }
        }
        return Err(found.errors);
    };
    let (stages, checked) = match (compiler, glslang_words.as_ref(), naga_checked_stages) {
        (CompilerKind::Naga, _, Some(stages)) => (stages, naga_checked),
        (_, Some(g), _) => {
            let mut checked = Findings::default();
            let stages = check_kept(jobs, CompilerKind::Glslang, g, None, &mut checked, timings);
            // naga's limitation, said as a warning beside glslang's SPIR-V;
            // glslang's failing the checks too gives naga's findings back.
            match &state {
                NagaState::Refused(_) if opts.force.is_none() => {
                    found
                        .warnings
                        .extend(naga_failures(Severity::Warning).into_iter().map(limitation));
                }
                NagaState::FailsChecks(_) => {
                    if !checked.errors.is_empty() {
                        found.errors.extend(naga_checked.errors);
                        found.warnings.extend(naga_checked.warnings);
                        return Err(found.failed());
                    }
                    checked
                        .warnings
                        .extend(naga_checked.errors.into_iter().map(limitation));
                    checked.warnings.extend(naga_checked.warnings);
                }
                _ => {}
            }
            (stages, checked)
        }
        // `keep` keeps naga's only where naga compiled every stage, and
        // glslang's only where glslang's SPIR-V is there.
        _ => unreachable!("keep chose SPIR-V that is not there"),
    };
    found.errors.extend(checked.errors);
    found.warnings.extend(checked.warnings);
    if found.errors.is_empty() {
        Ok(Verdict {
            compiler,
            fallback_reason,
            stages,
            warnings: found.warnings,
        })
    } else {
        Err(found.failed())
    }
}

/// What is known of naga's SPIR-V when [`keep`] decides.
enum NagaState<'a> {
    /// naga did not compile a stage: its first error.
    Refused(&'a NagaError),
    /// naga's SPIR-V fails spirv-val or the declared interface: the first
    /// finding.
    FailsChecks(&'a str),
    /// naga compiled every stage and its SPIR-V passes the checks.
    Passes,
}

/// The one rule of whose SPIR-V is kept, for [`decide`] and
/// [`provisional`] alike: the compiler, with the reason where it is
/// glslang's, or `None` when nothing can be kept. `glslang`: glslang's
/// SPIR-V of every stage is there (it is checked once kept). `force` keeps
/// that compiler's or nothing; otherwise naga's when it passes, and
/// glslang's when naga refused the text or its SPIR-V fails a check.
fn keep(
    naga: &NagaState,
    glslang: bool,
    force: Option<CompilerKind>,
) -> Option<(CompilerKind, Option<String>)> {
    use CompilerKind::{Glslang, Naga};
    match (force, naga, glslang) {
        (Some(Glslang), _, true) => Some((Glslang, Some("glslang's SPIR-V was asked for".into()))),
        (Some(Glslang), _, false) | (Some(Naga) | None, NagaState::Refused(_), false) => None,
        (Some(Naga), NagaState::Refused(_), true) => None,
        (Some(Naga), _, _) | (None, NagaState::Passes, _) => Some((Naga, None)),
        (None, NagaState::Refused(err), true) => Some((
            Glslang,
            Some(format!("naga cannot compile this shader: {err}")),
        )),
        (None, NagaState::FailsChecks(first), true) => Some((
            Glslang,
            Some(format!(
                "naga's SPIR-V fails a check that glslang's passes: {first}"
            )),
        )),
        // naga's, with its findings as errors: there is nothing else.
        (None, NagaState::FailsChecks(_), false) => Some((Naga, None)),
    }
}

/// A naga finding said beside glslang's SPIR-V: a warning naming the
/// limitation.
fn limitation(mut d: Diagnostic) -> Diagnostic {
    d.severity = Severity::Warning;
    d.message = format!(
        "naga limitation, glslang's SPIR-V is used instead: {}",
        d.message
    );
    d
}

/// glslang's messages on the adapted text, when it ran.
fn adapted_errors(
    jobs: &[StageJob],
    out: &Option<Result<AdaptedOutput, ToolError>>,
) -> Vec<Diagnostic> {
    match out {
        Some(Ok(out)) => adapted_messages(&out.messages, jobs),
        _ => Vec::new(),
    }
}

/// spirv-val on the kept SPIR-V (and the other compiler's), its reflection
/// against what the adapter declared, and naga's reflection against glslang's.
fn check_kept(
    jobs: &[StageJob],
    compiler: CompilerKind,
    kept: &Words,
    other: Option<&Words>,
    found: &mut Findings,
    timings: &mut CompileTimings,
) -> Vec<KeptStage> {
    let t = Instant::now();
    validate(jobs, compiler, kept, other, found);
    timings.spirv_val += t.elapsed();
    let t = Instant::now();
    let stages = reflect_kept(jobs, kept, found);
    if let (CompilerKind::Naga, Some(g)) = (compiler, other) {
        compare_reflections(jobs, &stages, g, found);
    }
    timings.reflect += t.elapsed();
    stages
}

/// The verdict [`decide`] will reach, known before glslang's compile of the
/// adapted text is in: naga's SPIR-V, when glslang accepted the original, naga
/// compiled every stage and its SPIR-V validates and reflects as declared, and
/// neither glslang's SPIR-V nor its presence is required. glslang's output can
/// then only add warnings (a disagreement, its own SPIR-V invalid, glslang
/// missing), so a picture can be drawn while it runs. The warnings are empty
/// here; [`decide`] gives them.
pub fn provisional(
    jobs: &[StageJob],
    naga: &[Result<Vec<u32>, NagaError>],
    original: Option<&Result<OriginalVerdict, ToolError>>,
    opts: &CompileOptions,
) -> Option<Verdict> {
    if opts.require_glslang {
        return None;
    }
    if matches!(original, Some(Ok(v)) if !v.accepted) {
        return None;
    }
    let kept: Words = naga
        .iter()
        .map(|r| r.as_ref().ok().cloned())
        .collect::<Option<_>>()?;
    let mut found = Findings::default();
    validate(jobs, CompilerKind::Naga, &kept, None, &mut found);
    let stages = reflect_kept(jobs, &kept, &mut found);
    let state = match found.errors.first() {
        Some(first) => NagaState::FailsChecks(&first.message),
        None => NagaState::Passes,
    };
    // Known early only where glslang's SPIR-V, there or not, changes nothing.
    let naga_kept = Some((CompilerKind::Naga, None));
    let decided = keep(&state, true, opts.force) == naga_kept
        && keep(&state, false, opts.force) == naga_kept
        && found.errors.is_empty();
    decided.then_some(Verdict {
        compiler: CompilerKind::Naga,
        fallback_reason: None,
        stages,
        warnings: Vec::new(),
    })
}

/// Rule: glslang rejects the GLSL 1.50 original: an error, on the student's
/// lines (its warnings on an accepted original are deprecations the adapter
/// reports too, in its own words). glslang missing, crashing or hanging: "no
/// second opinion". Returns whether glslang was missing.
fn judge_original(
    verdict: Option<&Result<OriginalVerdict, ToolError>>,
    originals: &[&ShaderSource],
    opts: &CompileOptions,
    found: &mut Findings,
) -> Result<bool, Vec<Diagnostic>> {
    match verdict {
        Some(Ok(verdict)) if !verdict.accepted => {
            Err(original_messages(&verdict.messages, originals))
        }
        Some(Err(err)) => {
            found.push(no_second_opinion(
                err,
                &originals[0].path,
                opts.require_glslang,
            ));
            Ok(true)
        }
        Some(Ok(_)) | None => Ok(false),
    }
}

/// glslang's SPIR-V per stage, if it produced all of them; a glslang that
/// failed to run here (and was not already reported missing) is "no second
/// opinion".
fn glslang_spirv(
    jobs: &[StageJob],
    out: &Option<Result<AdaptedOutput, ToolError>>,
    already_missing: bool,
    opts: &CompileOptions,
    found: &mut Findings,
) -> Option<Words> {
    match out {
        Some(Ok(out)) => jobs
            .iter()
            .map(|j| match j.original.stage {
                Stage::Vertex => out.vertex.clone(),
                Stage::Fragment => out.fragment.clone(),
            })
            .collect(),
        Some(Err(err)) => {
            if !already_missing {
                let file = &jobs[0].original.path;
                found.push(no_second_opinion(err, file, opts.require_glslang));
            }
            None
        }
        None => None,
    }
}

/// The texts of the given sources, for rendering diagnostics.
pub fn source_texts<'a>(sources: impl IntoIterator<Item = &'a ShaderSource>) -> SourceTexts {
    let mut t = SourceTexts::new();
    for s in sources {
        t.add(&s.path, &s.bytes);
    }
    t
}

#[cfg(test)]
mod tests;
