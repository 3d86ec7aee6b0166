//! The compile path every command takes: a pair ([`compile_pair`]) or a lone
//! file ([`compile_single`]) -> cache lookup -> glslang's check of the original
//! (on its own thread) beside the adapter -> naga and glslang on the adapted
//! text -> the verdict (`driver`) -> the student's spellings put back -> cache.
//!
//! In: the sources and [`CompileOptions`]. Out: the kept SPIR-V with the
//! warnings, or the diagnostics of the failure. Both entry points share
//! [`compile_stages`] and [`cached`]; they differ only in how the adapter is
//! asked (a pair shares its varyings, a lone file declares its own) and what
//! they build from the verdict.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::time::Duration;

use super::diagnostic::{self, Diagnostic};
use super::glslang::{self, OriginalVerdict};
use super::{
    adapt, cache, driver, external, pair_interface, reflect, CompileFailure, CompileOptions,
    CompileTimings, Compiled, CompiledPair, CompiledStage, PairSources, ShaderSource, Stage,
};

impl driver::PositionMap for adapt::SourceMap {
    fn to_original(&self, adapted_offset: usize) -> usize {
        adapt::SourceMap::to_original(self, adapted_offset)
    }
    fn line_to_original(&self, adapted_line: usize) -> usize {
        adapt::SourceMap::line_to_original(self, adapted_line)
    }
}

/// What the cache keeps: a compile that succeeded (with its warnings) or failed
/// for reasons in the files themselves.
#[derive(Serialize, Deserialize)]
enum Cached<T> {
    Compiled(T),
    Failed(Vec<Diagnostic>),
}

/// A result that depends on the machine rather than the files (glslang or
/// spirv-val missing, crashed or timed out) is not cached: the next run may
/// have the tool.
fn cacheable(diagnostics: &[Diagnostic]) -> bool {
    !diagnostics.iter().any(driver::is_environmental)
}

fn cache_key(sources: &[&ShaderSource], name: &str, opts: &CompileOptions) -> cache::CacheKey {
    let mut k = cache::KeyBuilder::new();
    k.field("name", name.as_bytes());
    for s in sources {
        k.field("path", s.path.to_string_lossy().as_bytes());
        k.field("stage", format!("{:?}", s.stage).as_bytes());
        k.field("bytes", &s.bytes);
    }
    k.field(
        "options",
        format!(
            "glslang={} require={} force={:?} free={}",
            opts.glslang, opts.require_glslang, opts.force, opts.free_interface
        )
        .as_bytes(),
    );
    k.finish()
}

/// `compute`'s result, or the stored one for the same files and options; the
/// flag says which. `warnings` picks a success's diagnostics, so that results
/// that depend on the machine are not stored.
fn cached<T: Serialize + DeserializeOwned>(
    sources: &[&ShaderSource],
    name: &str,
    opts: &CompileOptions,
    warnings: impl Fn(&T) -> &[Diagnostic],
    compute: impl FnOnce() -> Result<T, Vec<Diagnostic>>,
) -> (Result<T, Vec<Diagnostic>>, bool) {
    let cache = opts
        .cache
        .as_deref()
        .and_then(|d| cache::Cache::open(d).ok());
    let key = cache.as_ref().map(|_| cache_key(sources, name, opts));
    if let (Some(cache), Some(key)) = (&cache, &key) {
        match cache.get::<Cached<T>>(key) {
            Some(Cached::Compiled(value)) => return (Ok(value), true),
            Some(Cached::Failed(diagnostics)) => return (Err(diagnostics), true),
            None => {}
        }
    }
    let result = compute();
    if let (Some(cache), Some(key)) = (&cache, &key) {
        match &result {
            Ok(value) if cacheable(warnings(value)) => {
                cache.put(key, &Cached::Compiled(value));
            }
            Err(d) if cacheable(d) => cache.put(key, &Cached::<T>::Failed(d.clone())),
            _ => {}
        }
    }
    (result, false)
}

/// The adapter's output in the shape the shared path needs: the adapted
/// stages in source order, what each declares, its warnings, and `extra`, what
/// the caller builds its result from.
struct Adapted<X> {
    stages: Vec<adapt::AdaptedStage>,
    declared: Vec<reflect::DeclaredStage>,
    warnings: Vec<Diagnostic>,
    extra: X,
}

/// The kept verdict with every warning (the adapter's first), the student's
/// spellings back in place.
struct Judged<X> {
    verdict: driver::Verdict,
    warnings: Vec<Diagnostic>,
    extra: X,
}

type OriginalCheck = (Result<OriginalVerdict, external::ToolError>, Duration);

/// The path both entry points share: glslang's check of the original starts on
/// its own thread, the adapter runs here, then the driver decides with naga
/// and glslang on the adapted text (`driver::decide`).
fn compile_stages<X>(
    sources: &[&ShaderSource],
    opts: &CompileOptions,
    timings: &mut CompileTimings,
    adapt: impl FnOnce() -> Result<Adapted<X>, Vec<Diagnostic>>,
) -> Result<Judged<X>, Vec<Diagnostic>> {
    std::thread::scope(|scope| {
        let original = (opts.glslang || opts.require_glslang).then(|| {
            scope.spawn(|| {
                let t = std::time::Instant::now();
                let stages: Vec<(Stage, &[u8])> = sources
                    .iter()
                    .map(|s| (s.stage, s.bytes.as_slice()))
                    .collect();
                (glslang::check_original(&stages), t.elapsed())
            })
        });
        let join = |handle: Option<std::thread::ScopedJoinHandle<'_, OriginalCheck>>,
                    took: &mut Duration| {
            handle.map(|h| {
                let (result, elapsed) = h.join().unwrap_or_else(|_| {
                    let how = "its runner thread panicked".into();
                    let program = glslang::program();
                    (Err(external::ToolError::Crashed { program, how }), Duration::ZERO)
                });
                *took = elapsed;
                result
            })
        };
        let t = std::time::Instant::now();
        let adapted = adapt();
        timings.adapt = t.elapsed();
        let adapted = match adapted {
            Ok(a) => a,
            Err(adapter_errors) => {
                let original = join(original, &mut timings.glslang_original);
                return Err(driver::merge_with_original(
                    adapter_errors,
                    original,
                    sources,
                    opts,
                ));
            }
        };
        let jobs: Vec<driver::StageJob> = sources
            .iter()
            .copied()
            .zip(&adapted.stages)
            .zip(&adapted.declared)
            .map(|((original, stage), declared)| driver::StageJob {
                original,
                adapted: &stage.text,
                map: &stage.source_map,
                declared: declared.clone(),
            })
            .collect();
        let mut original_took = Duration::ZERO;
        let verdict = driver::decide(
            &jobs,
            || join(original, &mut original_took),
            opts,
            timings,
        );
        timings.glslang_original = original_took;
        let named: Vec<(&std::path::Path, &adapt::AdaptedStage)> = sources
            .iter()
            .map(|s| s.path.as_path())
            .zip(&adapted.stages)
            .collect();
        let verdict = verdict.map_err(|mut d| {
            rename_back(&mut d, &named);
            d
        })?;
        let mut warnings = adapted.warnings;
        warnings.extend(verdict.warnings.iter().cloned());
        rename_back(&mut warnings, &named);
        Ok(Judged {
            verdict,
            warnings,
            extra: adapted.extra,
        })
    })
}

/// Compiles a vertex/fragment pair: glslang checks the original (in parallel),
/// the adapter rewrites it to Vulkan GLSL 450, naga and glslang compile that,
/// spirv-val checks both, reflection builds the [`super::PairInterface`]. See
/// `driver` for the verdicts and `docs/compiler.md` for the whole story.
pub fn compile_pair(src: &PairSources, opts: &CompileOptions) -> Result<Compiled, CompileFailure> {
    let started = std::time::Instant::now();
    let sources = [&src.vertex, &src.fragment];
    let mut timings = CompileTimings::default();
    let (result, from_cache) = cached(
        &sources,
        &src.name,
        opts,
        |(_, warnings): &(CompiledPair, Vec<Diagnostic>)| warnings,
        || {
            let judged = compile_stages(&sources, opts, &mut timings, || {
                let options = adapt::AdaptOptions {
                    free_interface: opts.free_interface,
                };
                let a = adapt::adapt_pair(&src.vertex, &src.fragment, &options)?;
                Ok(Adapted {
                    declared: vec![
                        pair_interface::declared_stage(&a.declared, Stage::Vertex),
                        pair_interface::declared_stage(&a.declared, Stage::Fragment),
                    ],
                    stages: vec![a.vertex, a.fragment],
                    warnings: a.warnings,
                    extra: a.declared,
                })
            })?;
            let interface = pair_interface::pair_interface(&judged.extra, &judged.verdict);
            let mut stages = judged.verdict.stages.into_iter();
            let (Some(v), Some(f)) = (stages.next(), stages.next()) else {
                return Err(vec![Diagnostic::error(
                    diagnostic::Origin::Link,
                    &src.vertex.path,
                    "a stage produced no SPIR-V",
                )]);
            };
            let pair = CompiledPair {
                name: src.name.clone(),
                vertex_spv: v.spv,
                fragment_spv: f.spv,
                interface,
            };
            Ok((pair, judged.warnings))
        },
    );
    timings.total = started.elapsed();
    if from_cache {
        timings = CompileTimings {
            total: timings.total,
            ..CompileTimings::default()
        };
    }
    match result {
        Ok((pair, warnings)) => Ok(Compiled {
            pair,
            warnings,
            texts: driver::source_texts(sources),
            from_cache,
            timings,
        }),
        Err(diagnostics) => Err(CompileFailure::new(&src.name, &sources, diagnostics)),
    }
}

/// Compiles one file alone, for `check` of a file whose partner does not exist.
pub fn compile_single(
    src: &ShaderSource,
    opts: &CompileOptions,
) -> Result<CompiledStage, CompileFailure> {
    let sources = [src];
    let name = src.path.to_string_lossy().into_owned();
    let mut timings = CompileTimings::default();
    let (result, from_cache) = cached(
        &sources,
        &name,
        opts,
        |stage: &CompiledStage| &stage.warnings,
        || {
            let judged = compile_stages(&sources, opts, &mut timings, || {
                let options = adapt::AdaptOptions {
                    free_interface: opts.free_interface,
                };
                let (stage, iface, warnings) = adapt::adapt_stage(src, &options)?;
                Ok(Adapted {
                    stages: vec![stage],
                    declared: vec![pair_interface::declared_lone_stage(&iface)],
                    warnings,
                    extra: (),
                })
            })?;
            let spv = judged
                .verdict
                .stages
                .into_iter()
                .next()
                .map(|s| s.spv)
                .unwrap_or_default();
            Ok(CompiledStage {
                stage: src.stage,
                spv,
                compiler: judged.verdict.compiler,
                fallback_reason: judged.verdict.fallback_reason,
                warnings: judged.warnings,
                from_cache: false,
            })
        },
    );
    match result {
        Ok(stage) => Ok(CompiledStage { from_cache, ..stage }),
        Err(diagnostics) => Err(CompileFailure::new(&name, &sources, diagnostics)),
    }
}

/// Compiler messages about the adapted text use its spellings (`sample_`);
/// the student wrote `sample`.
fn rename_back(
    diagnostics: &mut [Diagnostic],
    stages: &[(&std::path::Path, &adapt::AdaptedStage)],
) {
    for d in diagnostics {
        if matches!(
            d.origin,
            diagnostic::Origin::Naga | diagnostic::Origin::Glslang
        ) {
            if let Some((_, stage)) = stages.iter().find(|(path, _)| d.file == *path) {
                d.message = stage.original_names(&d.message);
            }
        }
    }
}
