//! The checks of the SPIR-V a verdict keeps: spirv-val on every module, the
//! kept module's reflection against the interface the adapter declared, and
//! naga's reflection against glslang's.
//!
//! In: the stage jobs and each compiler's words. Out: the kept stages with
//! their reflections; every problem goes into the verdict's findings.

use super::{Findings, KeptStage, StageJob, Words, NOT_VALIDATED};
use crate::compiler::diagnostic::{Diagnostic, Origin, Severity};
use crate::compiler::reflect;
use crate::compiler::CompilerKind;

/// Rule: spirv-val checks every SPIR-V produced, in parallel; the kept one
/// must pass, the other compiler's failing is a warning. spirv-val missing is
/// one warning.
pub(super) fn validate(
    jobs: &[StageJob],
    compiler: CompilerKind,
    kept: &Words,
    other: Option<&Words>,
    found: &mut Findings,
) {
    let mut to_validate: Vec<(usize, bool, &[u32])> = kept
        .iter()
        .enumerate()
        .map(|(i, w)| (i, true, w.as_slice()))
        .collect();
    if let Some(other) = other {
        to_validate.extend(
            other
                .iter()
                .enumerate()
                .map(|(i, w)| (i, false, w.as_slice())),
        );
    }
    let results: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = to_validate
            .iter()
            .map(|(i, is_kept, words)| {
                (
                    *i,
                    *is_kept,
                    s.spawn(move || crate::compiler::spirv_val::validate(words)),
                )
            })
            .collect();
        handles
            .into_iter()
            .map(|(i, k, h)| (i, k, h.join().ok()))
            .collect()
    });
    let mut val_missing = false;
    for (i, is_kept, result) in results {
        let job = &jobs[i];
        let who = if is_kept {
            compiler
        } else {
            CompilerKind::Glslang
        };
        match result {
            Some(Ok(Ok(()))) => {}
            Some(Ok(Err(message))) => {
                let severity = if is_kept {
                    Severity::Error
                } else {
                    Severity::Warning
                };
                found.push(
                    Diagnostic::new(
                        severity,
                        Origin::SpirvVal,
                        &job.original.path,
                        format!("{}'s SPIR-V for this stage is invalid", who.name()),
                    )
                    .with_note(message),
                );
            }
            Some(Err(err)) if !val_missing => {
                val_missing = true;
                found.warnings.push(Diagnostic::warning(
                    Origin::SpirvVal,
                    &job.original.path,
                    format!("{NOT_VALIDATED}{err}"),
                ));
            }
            Some(Err(_)) | None => {}
        }
    }
}

/// Rule: the kept SPIR-V is reflected, and must have the interface the adapter
/// declared.
pub(super) fn reflect_kept(
    jobs: &[StageJob],
    kept: &Words,
    found: &mut Findings,
) -> Vec<KeptStage> {
    let mut stages = Vec::new();
    for (job, words) in jobs.iter().zip(kept) {
        match reflect::reflect(words, job.original.stage) {
            Ok(reflection) => {
                for problem in reflect::check_declared(&job.declared, &reflection) {
                    found.errors.push(Diagnostic::error(
                        Origin::Link,
                        &job.original.path,
                        format!("the compiled interface differs from the declared one: {problem}"),
                    ));
                }
                stages.push(KeptStage {
                    stage: job.original.stage,
                    spv: words.clone(),
                    reflection,
                });
            }
            Err(e) => found.errors.push(Diagnostic::error(
                Origin::Link,
                &job.original.path,
                e.to_string(),
            )),
        }
    }
    stages
}

/// Rule: when naga's SPIR-V is kept, glslang's reflection is compared with it
/// and a disagreement is a warning.
pub(super) fn compare_reflections(
    jobs: &[StageJob],
    stages: &[KeptStage],
    glslang: &Words,
    found: &mut Findings,
) {
    for ((job, kept_stage), words) in jobs.iter().zip(stages).zip(glslang) {
        if let Ok(theirs) = reflect::reflect(words, job.original.stage) {
            for problem in reflect::compare(&kept_stage.reflection, &theirs) {
                found.warnings.push(Diagnostic::warning(
                    Origin::Link,
                    &job.original.path,
                    format!("naga's and glslang's SPIR-V disagree ({problem}); naga's is used"),
                ));
            }
        }
    }
}
