//! The compile path every command takes: a pair ([`compile_pair`],
//! [`compile_pair_early`]) or a lone file ([`compile_single`]) -> cache lookup
//! -> glslang's check of the original and glslang's compile of the adapted text
//! in worker processes, the adapter and naga here, all at the same time -> the
//! verdict (`verdict::decide`) -> the student's spellings put back -> cache.
//!
//! In: the sources and [`CompileOptions`]. Out: the kept SPIR-V with the
//! warnings, or the diagnostics of the failure, the same for every command.
//! [`compile_pair_early`] gives a drawable pair as soon as the verdict is known
//! (`verdict::provisional`), before glslang's compile of the adapted text is
//! in; its [`EarlyCompile::finish`] gives exactly what [`compile_pair`] gives.

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::diagnostic::{self, Diagnostic};
use super::glslang::{self, AdaptedOutput, OriginalVerdict};
use super::naga_path::{self, NagaError};
use super::{
    adapt, cache, pair_interface, preprocess, reflect, subprocess, verdict, CompileFailure,
    CompileOptions, CompileTimings, Compiled, CompiledPair, CompiledStage, CompilerKind,
    PairSources, ShaderSource, Stage,
};
use subprocess::ToolError;

impl verdict::PositionMap for adapt::SourceMap {
    fn to_original(&self, adapted_offset: usize) -> usize {
        adapt::SourceMap::to_original(self, adapted_offset)
    }
    fn line_to_original(&self, adapted_line: usize) -> usize {
        adapt::SourceMap::line_to_original(self, adapted_line)
    }
    fn expansion_note(&self, adapted_offset: usize, source: &str) -> Option<String> {
        self.expansion_at(adapted_offset)
            .map(|e| adapt::expansion_note(e, source))
    }
}

/// What the cache keeps: a compile that succeeded (with its warnings) or failed
/// for reasons in the files themselves.
#[derive(Serialize, serde::Deserialize)]
enum Cached<T> {
    Compiled(T),
    Failed(Vec<Diagnostic>),
}

/// The cache entry of one compile (none when the cache is off or unusable).
struct CacheSlot(Option<(cache::Cache, cache::CacheKey)>);

impl CacheSlot {
    fn new(sources: &[&ShaderSource], name: &str, opts: &CompileOptions) -> CacheSlot {
        CacheSlot(
            opts.cache
                .as_deref()
                .and_then(|d| cache::Cache::open(d).ok())
                .map(|c| (c, cache_key(sources, name, opts))),
        )
    }

    fn get<T: DeserializeOwned>(&self) -> Option<Result<T, Vec<Diagnostic>>> {
        let (cache, key) = self.0.as_ref()?;
        match cache.get::<Cached<T>>(key)? {
            Cached::Compiled(value) => Some(Ok(value)),
            Cached::Failed(diagnostics) => Some(Err(diagnostics)),
        }
    }

    /// Stores a result unless it depends on the machine rather than the files
    /// (glslang or spirv-val missing, crashed or timed out): the next run may
    /// have the tool.
    fn put<T: Serialize>(&self, result: &Result<T, Vec<Diagnostic>>, warnings: &[Diagnostic]) {
        let Some((cache, key)) = &self.0 else {
            return;
        };
        let cacheable = |d: &[Diagnostic]| !d.iter().any(verdict::is_environmental);
        match result {
            Ok(value) if cacheable(warnings) => cache.put(key, &Cached::Compiled(value)),
            Err(d) if cacheable(d) => cache.put(key, &Cached::<T>::Failed(d.clone())),
            _ => {}
        }
    }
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

type Timed<T> = (Result<T, ToolError>, Duration);

/// A glslang job on its own thread with its own copy of the text, so that it
/// can finish after the caller has drawn with naga's SPIR-V.
struct Running<T>(Option<JoinHandle<Timed<T>>>);

impl<T: Send + 'static> Running<T> {
    fn start(wanted: bool, job: impl FnOnce() -> Result<T, ToolError> + Send + 'static) -> Self {
        Running(wanted.then(|| {
            std::thread::spawn(move || {
                let t = Instant::now();
                (job(), t.elapsed())
            })
        }))
    }

    fn join(self, took: &mut Duration) -> Option<Result<T, ToolError>> {
        self.0.map(|h| {
            let (result, elapsed) = h.join().unwrap_or_else(|_| {
                let how = "its runner thread panicked".into();
                let program = glslang::program();
                (Err(ToolError::Crashed { program, how }), Duration::ZERO)
            });
            *took = elapsed;
            result
        })
    }
}

/// glslang's check of the original files, as the preprocessor reads them:
/// one reading of `#if`, macros and line continuations for both opinions
/// (glslang's own preprocessor refuses what Mesa's takes: a continuation
/// before GLSL 4.20, `0x` in an `#if 0` block), lines kept. Not run for a
/// pair the preprocessor refuses: the adapter refuses it with the
/// preprocessor's messages, and glslang's preprocessor would expand a
/// hostile file without the preprocessor's bounds.
fn start_original_check(
    sources: &[&ShaderSource],
    opts: &CompileOptions,
) -> Running<OriginalVerdict> {
    let wanted = opts.glslang || opts.require_glslang;
    let stages: Option<Vec<(Stage, Vec<u8>)>> = wanted
        .then(|| {
            sources
                .iter()
                .map(|s| {
                    let text = std::str::from_utf8(&s.bytes).ok()?;
                    let p = preprocess::preprocess(text).ok()?;
                    Some((s.stage, p.text.into_bytes()))
                })
                .collect()
        })
        .flatten();
    Running::start(stages.is_some(), move || {
        let stages = stages.unwrap_or_default();
        let borrowed: Vec<(Stage, &[u8])> =
            stages.iter().map(|(s, b)| (*s, b.as_slice())).collect();
        glslang::check_original(&borrowed)
    })
}

/// glslang's compile of the adapted text.
fn start_adapted_compile(
    stages: &[adapt::AdaptedStage],
    opts: &CompileOptions,
) -> Running<AdaptedOutput> {
    let wanted = opts.glslang || opts.require_glslang || opts.force == Some(CompilerKind::Glslang);
    let texts: Vec<(Stage, String)> = stages.iter().map(|s| (s.stage, s.text.clone())).collect();
    Running::start(wanted, move || {
        let borrowed: Vec<(Stage, &str)> = texts.iter().map(|(s, t)| (*s, t.as_str())).collect();
        glslang::compile_adapted(&borrowed)
    })
}

/// The adapter's output in the shape the shared path needs: the adapted stages
/// in source order, what each declares, and its warnings.
struct Adapted {
    stages: Vec<adapt::AdaptedStage>,
    declared: Vec<reflect::DeclaredStage>,
    warnings: Vec<Diagnostic>,
}

/// A compile whose adapter and naga are done and whose glslang jobs may still
/// run; everything it needs is its own.
struct InFlight {
    sources: Vec<ShaderSource>,
    adapted: Adapted,
    naga: Vec<Result<Vec<u32>, NagaError>>,
    original: Option<Result<OriginalVerdict, ToolError>>,
    second: Running<AdaptedOutput>,
    timings: CompileTimings,
}

impl InFlight {
    /// Starts glslang's jobs, adapts and runs naga; the adapter's refusal
    /// (merged with glslang's verdict on the original) is an error at once.
    fn start(
        sources: &[&ShaderSource],
        opts: &CompileOptions,
        adapt: impl FnOnce() -> Result<Adapted, Vec<Diagnostic>>,
    ) -> Result<InFlight, Vec<Diagnostic>> {
        let mut timings = CompileTimings::default();
        let original = start_original_check(sources, opts);
        let t = Instant::now();
        let adapted = adapt();
        timings.adapt = t.elapsed();
        let adapted = match adapted {
            Ok(a) => a,
            Err(adapter_errors) => {
                let original = original.join(&mut timings.glslang_original);
                return Err(verdict::merge_with_original(
                    adapter_errors,
                    original,
                    sources,
                    opts,
                ));
            }
        };
        let second = start_adapted_compile(&adapted.stages, opts);
        let t = Instant::now();
        let naga = adapted
            .stages
            .iter()
            .map(|s| naga_path::compile_stage(&s.text, s.stage))
            .collect();
        timings.naga = t.elapsed();
        let original = original.join(&mut timings.glslang_original);
        Ok(InFlight {
            sources: sources.iter().map(|s| (*s).clone()).collect(),
            adapted,
            naga,
            original,
            second,
            timings,
        })
    }

    fn jobs(&self) -> Vec<verdict::StageJob<'_>> {
        self.sources
            .iter()
            .zip(&self.adapted.stages)
            .zip(&self.adapted.declared)
            .map(|((original, stage), declared)| verdict::StageJob {
                original,
                adapted: &stage.text,
                map: &stage.source_map,
                declared: declared.clone(),
            })
            .collect()
    }

    /// The verdict when it is known without glslang's compile of the adapted
    /// text: naga's SPIR-V to draw ([`verdict::provisional`]).
    fn provisional(&self, opts: &CompileOptions) -> Option<verdict::Verdict> {
        verdict::provisional(&self.jobs(), &self.naga, self.original.as_ref(), opts)
    }

    /// Waits for glslang and decides; the adapter's warnings first, the
    /// student's spellings put back.
    fn finish(
        mut self,
        opts: &CompileOptions,
    ) -> (Result<Judged, Vec<Diagnostic>>, CompileTimings) {
        // glslang's rejection of the original decides alone: no need to wait.
        let rejected = matches!(&self.original, Some(Ok(v)) if !v.accepted);
        let glslang = if rejected {
            None
        } else {
            Running(self.second.0.take()).join(&mut self.timings.glslang_adapted)
        };
        let outputs = verdict::Outputs {
            naga: std::mem::take(&mut self.naga),
            glslang,
            original: self.original.take(),
        };
        let mut timings = std::mem::take(&mut self.timings);
        let verdict = verdict::decide(&self.jobs(), &outputs, opts, &mut timings);
        let named: Vec<(&std::path::Path, &adapt::AdaptedStage)> = self
            .sources
            .iter()
            .map(|s| s.path.as_path())
            .zip(&self.adapted.stages)
            .collect();
        let result = match verdict {
            Err(mut d) => {
                rename_back(&mut d, &named);
                Err(d)
            }
            Ok(verdict) => {
                let mut warnings = self.adapted.warnings.clone();
                warnings.extend(verdict.warnings.iter().cloned());
                rename_back(&mut warnings, &named);
                Ok(Judged { verdict, warnings })
            }
        };
        (result, timings)
    }
}

/// The kept verdict with every warning, the adapter's first.
struct Judged {
    verdict: verdict::Verdict,
    warnings: Vec<Diagnostic>,
}

/// A pair's compile, drawable before it is complete. [`EarlyCompile::pair`] is
/// the SPIR-V and interface the finished compile keeps; [`EarlyCompile::finish`]
/// waits for the rest and gives exactly what [`compile_pair`] gives (and stores
/// it in the cache).
pub struct EarlyCompile {
    pub pair: CompiledPair,
    rest: Rest,
}

enum Rest {
    Done(Box<Compiled>),
    Pending {
        flight: Box<InFlight>,
        src: PairSources,
        opts: CompileOptions,
        declared: Box<adapt::DeclaredInterface>,
        slot: CacheSlot,
        started: Instant,
    },
}

impl EarlyCompile {
    /// Whether the pair came from the compile cache.
    pub fn from_cache(&self) -> bool {
        matches!(&self.rest, Rest::Done(c) if c.from_cache)
    }

    pub fn finish(self) -> Result<Compiled, CompileFailure> {
        match self.rest {
            Rest::Done(compiled) => Ok(*compiled),
            Rest::Pending {
                flight,
                src,
                opts,
                declared,
                slot,
                started,
            } => finish_pair(&src, &opts, *flight, &declared, &slot, started),
        }
    }
}

/// Compiles a vertex/fragment pair: glslang checks the original, the adapter
/// rewrites it to Vulkan GLSL 450, naga and glslang compile that, spirv-val
/// checks both, reflection builds the [`super::PairInterface`]. See `verdict`
/// for the verdicts and `docs/compiler.md` for the whole story.
pub fn compile_pair(src: &PairSources, opts: &CompileOptions) -> Result<Compiled, CompileFailure> {
    start_pair(src, opts, false)?.finish()
}

/// As [`compile_pair`], but returns as soon as the pair can be drawn: when
/// glslang accepted the original and naga's SPIR-V is valid, glslang's compile
/// of the adapted text (the slowest step on a cold cache) can only add
/// warnings, and it finishes while the caller draws.
pub fn compile_pair_early(
    src: &PairSources,
    opts: &CompileOptions,
) -> Result<EarlyCompile, CompileFailure> {
    start_pair(src, opts, true)
}

fn start_pair(
    src: &PairSources,
    opts: &CompileOptions,
    early: bool,
) -> Result<EarlyCompile, CompileFailure> {
    let started = Instant::now();
    let sources = [&src.vertex, &src.fragment];
    let failure = |d| CompileFailure::new(&src.name, &sources, d);
    let slot = CacheSlot::new(&sources, &src.name, opts);
    if let Some(hit) = slot.get::<(CompiledPair, Vec<Diagnostic>)>() {
        let (pair, warnings) = hit.map_err(failure)?;
        let compiled = Compiled {
            pair: pair.clone(),
            warnings,
            texts: verdict::source_texts(sources),
            from_cache: true,
            timings: CompileTimings {
                total: started.elapsed(),
                ..CompileTimings::default()
            },
        };
        return Ok(EarlyCompile {
            pair,
            rest: Rest::Done(Box::new(compiled)),
        });
    }
    let mut declared = None;
    let flight = InFlight::start(&sources, opts, || {
        let options = adapt::AdaptOptions {
            free_interface: opts.free_interface,
        };
        let a = adapt::adapt_pair(&src.vertex, &src.fragment, &options)?;
        let adapted = Adapted {
            declared: vec![
                pair_interface::declared_stage(&a.declared, Stage::Vertex),
                pair_interface::declared_stage(&a.declared, Stage::Fragment),
            ],
            stages: vec![a.vertex, a.fragment],
            warnings: a.warnings,
        };
        declared = Some(a.declared);
        Ok(adapted)
    });
    let flight = match flight {
        Ok(f) => f,
        Err(d) => {
            slot.put::<(CompiledPair, Vec<Diagnostic>)>(&Err(d.clone()), &[]);
            return Err(failure(d));
        }
    };
    let declared = declared.expect("the adapter ran and succeeded");
    if early {
        if let Some(verdict) = flight.provisional(opts) {
            if let Some(pair) = build_pair(src, &declared, verdict) {
                return Ok(EarlyCompile {
                    pair,
                    rest: Rest::Pending {
                        flight: Box::new(flight),
                        src: src.clone(),
                        opts: opts.clone(),
                        declared: Box::new(declared),
                        slot,
                        started,
                    },
                });
            }
        }
    }
    let compiled = finish_pair(src, opts, flight, &declared, &slot, started)?;
    Ok(EarlyCompile {
        pair: compiled.pair.clone(),
        rest: Rest::Done(Box::new(compiled)),
    })
}

fn build_pair(
    src: &PairSources,
    declared: &adapt::DeclaredInterface,
    verdict: verdict::Verdict,
) -> Option<CompiledPair> {
    let interface = pair_interface::pair_interface(declared, &verdict);
    let mut stages = verdict.stages.into_iter();
    let (v, f) = (stages.next()?, stages.next()?);
    Some(CompiledPair {
        name: src.name.clone(),
        vertex_spv: v.spv,
        fragment_spv: f.spv,
        interface,
    })
}

fn finish_pair(
    src: &PairSources,
    opts: &CompileOptions,
    flight: InFlight,
    declared: &adapt::DeclaredInterface,
    slot: &CacheSlot,
    started: Instant,
) -> Result<Compiled, CompileFailure> {
    let sources = [&src.vertex, &src.fragment];
    let (judged, mut timings) = flight.finish(opts);
    let result = judged.and_then(|j| match build_pair(src, declared, j.verdict) {
        Some(pair) => Ok((pair, j.warnings)),
        None => Err(vec![Diagnostic::error(
            diagnostic::Origin::Link,
            &src.vertex.path,
            "a stage produced no SPIR-V",
        )]),
    });
    let warnings: &[Diagnostic] = match &result {
        Ok((_, w)) => w,
        Err(_) => &[],
    };
    slot.put(&result, warnings);
    timings.total = started.elapsed();
    match result {
        Ok((pair, warnings)) => Ok(Compiled {
            pair,
            warnings,
            texts: verdict::source_texts(sources),
            from_cache: false,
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
    let failure = |d| CompileFailure::new(&name, &sources, d);
    let slot = CacheSlot::new(&sources, &name, opts);
    if let Some(hit) = slot.get::<CompiledStage>() {
        return hit
            .map(|stage| CompiledStage {
                from_cache: true,
                ..stage
            })
            .map_err(failure);
    }
    let result = InFlight::start(&sources, opts, || {
        let options = adapt::AdaptOptions {
            free_interface: opts.free_interface,
        };
        let (stage, iface, warnings) = adapt::adapt_stage(src, &options)?;
        Ok(Adapted {
            stages: vec![stage],
            declared: vec![pair_interface::declared_lone_stage(&iface)],
            warnings,
        })
    })
    .and_then(|flight| flight.finish(opts).0)
    .map(|judged| CompiledStage {
        stage: src.stage,
        spv: judged
            .verdict
            .stages
            .into_iter()
            .next()
            .map(|s| s.spv)
            .unwrap_or_default(),
        compiler: judged.verdict.compiler,
        fallback_reason: judged.verdict.fallback_reason,
        warnings: judged.warnings,
        from_cache: false,
    });
    let warnings: &[Diagnostic] = match &result {
        Ok(stage) => &stage.warnings,
        Err(_) => &[],
    };
    slot.put(&result, warnings);
    result.map_err(failure)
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
